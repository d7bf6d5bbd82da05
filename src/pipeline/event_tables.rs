//! The tables of what happens during a stage: `cracks` (one row per pore spring that broke:
//! time, step, i, j, x, z, cause, f_n, f_s) and `forces` (time series of named reaction sums:
//! time, step, then FX and FZ of each named group).

use std::sync::Arc;

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, UInt32Type, UInt64Type};
use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array};
use arrow_schema::{DataType, Field, Schema};

use super::tables::Table;
use crate::kernel::{BreakCause, BreakEvent};

/// The `cracks` table of break events (SI units; forces of the intact spring at the break,
/// compression positive).
pub fn cracks_table(events: &[BreakEvent]) -> Table {
    let schema = Schema::new(vec![
        Field::new("time", DataType::Float64, false),
        Field::new("step", DataType::UInt64, false),
        Field::new("pore_spring", DataType::UInt32, false),
        Field::new("i", DataType::UInt32, false),
        Field::new("j", DataType::UInt32, false),
        Field::new("x", DataType::Float64, false),
        Field::new("z", DataType::Float64, false),
        Field::new("cause", DataType::Utf8, false),
        Field::new("f_n", DataType::Float64, false),
        Field::new("f_s", DataType::Float64, false),
    ]);
    let f = |g: fn(&BreakEvent) -> f64| {
        Arc::new(Float64Array::from_iter_values(events.iter().map(g))) as ArrayRef
    };
    let columns: Vec<ArrayRef> = vec![
        f(|e| e.time),
        Arc::new(UInt64Array::from_iter_values(events.iter().map(|e| e.step))),
        Arc::new(UInt32Array::from_iter_values(
            events.iter().map(|e| e.pore_spring),
        )),
        Arc::new(UInt32Array::from_iter_values(events.iter().map(|e| e.i))),
        Arc::new(UInt32Array::from_iter_values(events.iter().map(|e| e.j))),
        f(|e| e.x),
        f(|e| e.z),
        Arc::new(StringArray::from_iter_values(
            events.iter().map(|e| e.cause.as_str()),
        )),
        f(|e| e.normal_force),
        f(|e| e.shear_force),
    ];
    Table::new(
        "cracks",
        RecordBatch::try_new(Arc::new(schema), columns).expect("schema"),
    )
}

/// Break events back from a `cracks` table.
pub fn cracks_from(batch: &RecordBatch) -> Result<Vec<BreakEvent>, String> {
    let col = |name: &str, t: DataType| {
        let c = batch
            .column_by_name(name)
            .ok_or_else(|| format!("column '{name}' is missing"))?;
        if c.data_type() != &t {
            return Err(format!(
                "column '{name}' is {} where {t} is expected",
                c.data_type()
            ));
        }
        Ok(c.clone())
    };
    let f = |name: &str| -> Result<Vec<f64>, String> {
        Ok(col(name, DataType::Float64)?
            .as_primitive::<Float64Type>()
            .values()
            .to_vec())
    };
    let u = |name: &str| -> Result<Vec<u32>, String> {
        Ok(col(name, DataType::UInt32)?
            .as_primitive::<UInt32Type>()
            .values()
            .to_vec())
    };
    let (time, x, z, fnorm, fshear) = (f("time")?, f("x")?, f("z")?, f("f_n")?, f("f_s")?);
    let (spring, i, j) = (u("pore_spring")?, u("i")?, u("j")?);
    let step = col("step", DataType::UInt64)?
        .as_primitive::<UInt64Type>()
        .values()
        .to_vec();
    let causes = col("cause", DataType::Utf8)?;
    let causes = causes.as_string::<i32>();
    (0..batch.num_rows())
        .map(|r| {
            let cause = match causes.value(r) {
                "tension" => BreakCause::Tension,
                "shear" => BreakCause::Shear,
                "incited" => BreakCause::Incited,
                other => return Err(format!("row {r}: unknown cause '{other}'")),
            };
            Ok(BreakEvent {
                time: time[r],
                step: step[r],
                pore_spring: spring[r],
                i: i[r],
                j: j[r],
                x: x[r],
                z: z[r],
                cause,
                normal_force: fnorm[r],
                shear_force: fshear[r],
            })
        })
        .collect()
}

/// A time series of reaction sums: at each recorded step, FX and FZ of each named group.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ForceSeries {
    /// The groups, in column order.
    pub groups: Vec<String>,
    /// Simulated time of each row, s.
    pub time: Vec<f64>,
    /// Step of each row.
    pub step: Vec<u64>,
    /// `fx[g][row]`, N.
    pub fx: Vec<Vec<f64>>,
    /// `fz[g][row]`, N.
    pub fz: Vec<Vec<f64>>,
}

impl ForceSeries {
    /// An empty series for these groups.
    pub fn new(groups: &[&str]) -> ForceSeries {
        ForceSeries {
            groups: groups.iter().map(|g| g.to_string()).collect(),
            fx: vec![Vec::new(); groups.len()],
            fz: vec![Vec::new(); groups.len()],
            ..ForceSeries::default()
        }
    }

    /// Appends a row: (FX, FZ) of each group in order.
    pub fn push(&mut self, time: f64, step: u64, sums: &[(f64, f64)]) {
        self.time.push(time);
        self.step.push(step);
        for (g, &(x, z)) in sums.iter().enumerate() {
            self.fx[g].push(x);
            self.fz[g].push(z);
        }
    }

    /// The `forces` table: time, step, then `<group>_fx`, `<group>_fz` for each group, N.
    pub fn to_table(&self) -> Table {
        let mut fields = vec![
            Field::new("time", DataType::Float64, false),
            Field::new("step", DataType::UInt64, false),
        ];
        let mut columns: Vec<ArrayRef> = vec![
            Arc::new(Float64Array::from(self.time.clone())),
            Arc::new(UInt64Array::from(self.step.clone())),
        ];
        for (g, name) in self.groups.iter().enumerate() {
            fields.push(Field::new(format!("{name}_fx"), DataType::Float64, false));
            fields.push(Field::new(format!("{name}_fz"), DataType::Float64, false));
            columns.push(Arc::new(Float64Array::from(self.fx[g].clone())));
            columns.push(Arc::new(Float64Array::from(self.fz[g].clone())));
        }
        Table::new(
            "forces",
            RecordBatch::try_new(Arc::new(Schema::new(fields)), columns).expect("schema"),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cracks_round_trip_and_forces_have_a_column_per_group_and_axis() {
        let e = BreakEvent {
            time: 0.25,
            step: 2500,
            pore_spring: 7,
            i: 3,
            j: 4,
            x: 12.5,
            z: -1.0,
            cause: BreakCause::Shear,
            normal_force: 1e6,
            shear_force: -2e6,
        };
        assert_eq!(
            cracks_from(&cracks_table(&[e, e]).batch).unwrap(),
            vec![e, e]
        );
        let mut f = ForceSeries::new(&["bottom", "top"]);
        f.push(0.0, 0, &[(1.0, 2.0), (3.0, 4.0)]);
        f.push(0.1, 1000, &[(5.0, 6.0), (7.0, 8.0)]);
        let t = f.to_table();
        let names: Vec<String> = t
            .batch
            .schema()
            .fields()
            .iter()
            .map(|f| f.name().clone())
            .collect();
        assert_eq!(
            names,
            ["time", "step", "bottom_fx", "bottom_fz", "top_fx", "top_fz"]
        );
        assert_eq!(t.batch.num_rows(), 2);
    }
}
