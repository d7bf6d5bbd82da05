//! `collect`: the summaries of the stages it needs (a whole matrix, `needs: barrier`, or any
//! list) as one table, `collected`: a row per stage, in `needs` order, with its name
//! (`collected_stage`; `stage`, as in every table, names the collect stage), each
//! matrix parameter as a column (`factor`, `scale`, the values as the stage's name spells
//! them: numbers where every value is one), then each figure as a column with its unit. A
//! figure a stage did not report is null in its row; a figure named like a matrix parameter
//! is left out (the parameter's column says it). The report and the accuracy study read it;
//! so can polars or DuckDB, one row per run.

use std::collections::HashMap;

use arrow_array::RecordBatch;
use serde::{Deserialize, Serialize};

use super::params::{StageParams, parse};
use super::plan::{Plan, PlanInput};
use super::{ParamError, StageError, StageInput, StageKind, StageOutput};
use crate::tables::summary::{Figures, Value, value};
use crate::tables::{Table, TableBuilder, unit_of};

/// Parameters of a `collect` stage.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CollectParams {
    /// The figures to keep, in this order (default: every figure of every stage).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub figures: Option<Vec<String>>,
}

impl StageParams for CollectParams {
    fn check(&self) -> Result<(), ParamError> {
        if self.figures.as_ref().is_some_and(Vec::is_empty) {
            return Err(ParamError::new(
                "figures",
                "name at least one figure, or leave 'figures' out for all",
            ));
        }
        Ok(())
    }
}

/// The `collect` kind.
pub const KIND: StageKind = StageKind {
    name: "collect",
    version: 1,
    uses_seed: false,
    names_upstream: true,
    reads: &["summary"],
    writes: &["collected", "summary"],
    figures: &["fronts"],
    fields: &["figures"],
    dynamic: false,
    parse: parse::<CollectParams>,
    plan,
    run,
};

fn plan(_input: &PlanInput) -> Result<Plan, ParamError> {
    Ok(Plan::default())
}

/// A stage's matrix values from its name: `barrier[scale=beta,factor=1.1]` gives
/// `[("scale", "beta"), ("factor", "1.1")]` (`spec/matrix.rs` makes such names; a label
/// holds no ',', '=' or ']').
pub fn matrix_values(stage: &str) -> Vec<(String, String)> {
    let Some(inner) = stage
        .split_once('[')
        .and_then(|(_, rest)| rest.strip_suffix(']'))
    else {
        return Vec::new();
    };
    inner
        .split(',')
        .filter_map(|kv| kv.split_once('='))
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

/// One column of figures across the rows.
struct Column {
    name: String,
    unit: Option<String>,
    meaning: Option<String>,
    values: Vec<Option<Value>>,
}

fn run(input: &StageInput) -> Result<StageOutput, StageError> {
    let p: &CollectParams = input.params()?;
    let mut summaries: Vec<(&str, &RecordBatch)> = Vec::new();
    for (stage, tables) in &input.upstream {
        let s = Table::find(tables, "summary")
            .ok_or_else(|| StageError::new(format!("collect: '{stage}' wrote no summary")))?;
        summaries.push((stage, &s.batch));
    }
    let rows = summaries.len();
    // the matrix parameters, in the order first met
    let mut parameters: Vec<String> = Vec::new();
    let points: Vec<HashMap<String, String>> = summaries
        .iter()
        .map(|(stage, _)| {
            let values = matrix_values(stage);
            for (k, _) in &values {
                if !parameters.contains(k) {
                    parameters.push(k.clone());
                }
            }
            values.into_iter().collect()
        })
        .collect();
    let names: Vec<String> = match &p.figures {
        Some(list) => list.clone(),
        None => {
            let mut all: Vec<String> = Vec::new();
            for (_, batch) in &summaries {
                for f in batch.schema().fields() {
                    if !all.contains(f.name()) {
                        all.push(f.name().clone());
                    }
                }
            }
            all
        }
    };
    let mut columns = Vec::new();
    // a figure named like a matrix parameter (`dt_fraction`) is left to the parameter's column
    for name in names.iter().filter(|n| !parameters.contains(n)) {
        let mut column = Column {
            name: name.clone(),
            unit: None,
            meaning: None,
            values: Vec::with_capacity(rows),
        };
        for (_, batch) in &summaries {
            let v = value(batch, name);
            if v.is_some() && column.unit.is_none() {
                column.unit = unit_of(batch, name);
                let schema = batch.schema();
                column.meaning = schema
                    .field_with_name(name)
                    .ok()
                    .and_then(|f| f.metadata().get("meaning").cloned());
            }
            column.values.push(v);
        }
        if column.values.iter().all(Option::is_none) {
            let known: Vec<String> = summaries
                .iter()
                .flat_map(|(_, b)| {
                    let schema = b.schema();
                    schema
                        .fields()
                        .iter()
                        .map(|f| f.name().clone())
                        .collect::<Vec<_>>()
                })
                .collect();
            let hint = crate::words::suggestion(name, known.iter().map(String::as_str));
            return Err(StageError::new(format!(
                "collect: no stage it needs reports a figure '{name}'{hint}"
            )));
        }
        columns.push(column);
    }
    let stages: Vec<&str> = summaries.iter().map(|(s, _)| *s).collect();
    let mut b = TableBuilder::new("collected").strings("collected_stage", &stages);
    for k in &parameters {
        let labels: Vec<Option<&str>> = points
            .iter()
            .map(|m| m.get(k).map(String::as_str))
            .collect();
        let numbers: Option<Vec<Option<f64>>> = labels
            .iter()
            .map(|l| match l {
                Some(t) => t.parse::<f64>().ok().map(Some),
                None => Some(None),
            })
            .collect();
        b = match numbers {
            Some(n) => b.opt_f64s(k, n),
            None => b.opt_strings(k, labels),
        }
        .meta("matrix_parameter", "true");
    }
    for c in &columns {
        b = push_column(b, c);
    }
    let mut f = Figures::new();
    f.count("stages", rows, "stages collected").key("{} stages");
    f.count(
        "matrix_parameters",
        parameters.len(),
        "matrix parameters among them (a column each)",
    );
    Ok(StageOutput::new(vec![b.build()], f))
}

/// A figure's column, typed as its first reported value (a value of another type is null).
fn push_column(b: TableBuilder, c: &Column) -> TableBuilder {
    let first = c
        .values
        .iter()
        .flatten()
        .find(|v| !matches!(v, Value::Missing));
    let b = match first {
        Some(Value::Count(_)) => b.opt_i64s(
            &c.name,
            c.values.iter().map(|v| match v {
                Some(Value::Count(n)) => Some(*n),
                _ => None,
            }),
        ),
        Some(Value::Text(_)) => b.opt_strings(
            &c.name,
            c.values.iter().map(|v| match v {
                Some(Value::Text(t)) => Some(t.as_str()),
                _ => None,
            }),
        ),
        Some(Value::Bool(_)) => b.opt_bools(
            &c.name,
            c.values.iter().map(|v| match v {
                Some(Value::Bool(x)) => Some(*x),
                _ => None,
            }),
        ),
        _ => b.opt_f64s(
            &c.name,
            c.values.iter().map(|v| match v {
                Some(Value::Number(x)) => Some(*x),
                Some(Value::Count(n)) => Some(*n as f64),
                _ => None,
            }),
        ),
    };
    let b = match &c.unit {
        Some(u) => b.unit(u),
        None => b,
    };
    match &c.meaning {
        Some(m) => b.meta("meaning", m),
        None => b,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matrix_values_read_back_from_an_expansion_name() {
        assert_eq!(
            matrix_values("barrier[scale=beta,factor=1.1]"),
            [
                ("scale".to_string(), "beta".to_string()),
                ("factor".to_string(), "1.1".to_string())
            ]
        );
        assert!(matrix_values("standard").is_empty());
    }

    #[test]
    fn rows_follow_needs_and_a_missing_figure_is_null() {
        let mut a = Figures::new();
        a.number("vr_m_per_s", 2800.0, "m/s", "speed");
        a.count("cracks", 5, "cracks");
        let mut b = Figures::new();
        b.count("cracks", 7, "cracks");
        b.yes_no("arrested", true, "stopped");
        let (ta, tb) = (vec![a.table()], vec![b.table()]);
        let input = StageInput {
            params: &CollectParams::default(),
            seed: 0,
            upstream: vec![("m[dt=0.1]", &ta), ("m[dt=0.2]", &tb)],
            progress: &|_| {},
            pool_share: Default::default(),
        };
        let out = run(&input).unwrap();
        let t = &out.tables[0];
        let c = crate::tables::Columns(&t.batch);
        assert_eq!(
            c.strings("collected_stage").unwrap(),
            ["m[dt=0.1]", "m[dt=0.2]"]
        );
        assert_eq!(c.f64s("dt").unwrap(), [0.1, 0.2]);
        assert_eq!(c.opt_f64s("vr_m_per_s").unwrap(), [Some(2800.0), None]);
        assert_eq!(c.i64s("cracks").unwrap(), [5, 7]);
        assert_eq!(unit_of(&t.batch, "vr_m_per_s").as_deref(), Some("m/s"));
        let arrested = t.batch.column_by_name("arrested").unwrap();
        assert_eq!((arrested.null_count(), arrested.len()), (1, 2));
        let wanted = CollectParams {
            figures: Some(vec!["crack".into()]),
        };
        let input = StageInput {
            params: &wanted,
            ..input
        };
        let e = run(&input).err().unwrap().message;
        assert!(
            e.contains("no stage it needs reports a figure 'crack'"),
            "{e}"
        );
        assert!(e.contains("cracks"), "{e}");
    }
}
