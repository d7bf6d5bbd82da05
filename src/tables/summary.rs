//! A stage's figures, each declared once: its name (the summary table's column), value, unit
//! and what it means. The one-row `summary` table, the run table's key figure, the manifest's
//! list of figures (which `show` prints and the golden check reads for units) all come from
//! the same [`Figures`].
//!
//! Units: SI, written as in the golden files: `m/s`, `N`, `s`, `m`, `J`, `kg`, `m^2`, `Pa m`
//! (a 2D stress: force per unit length); `1` for ratios and counts; `` (empty) for words.

use arrow_array::RecordBatch;
use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int64Type};
use arrow_schema::DataType;
use serde::Serialize;

use super::{Table, TableBuilder};

/// One value of a summary row.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A number.
    Number(f64),
    /// A count.
    Count(i64),
    /// A word.
    Text(String),
    /// A yes/no answer (a Boolean column; `yes`/`no` for people and golden files).
    Bool(bool),
    /// A number that was not measured (null in the table), as a reader finds it.
    Missing,
}

/// One figure of a stage.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// The column of the summary table (`rupture_velocity_m_per_s`).
    pub name: String,
    /// Its value.
    pub value: Value,
    /// Its unit (`m/s`; `1` for ratios and counts; empty for words).
    pub unit: &'static str,
    /// What it is, in a sentence.
    pub meaning: &'static str,
    /// How the run table shows it, if it is a key figure: a template whose `{}` is the value
    /// with its unit (`Vr {}` gives `Vr 2830 m/s`).
    pub key: Option<&'static str>,
    /// Significant digits in the run table (default 4).
    pub digits: usize,
}

impl Figure {
    /// Shows the figure in the run table with `template` (`{}` is the value and unit).
    pub fn key(&mut self, template: &'static str) -> &mut Figure {
        self.key = Some(template);
        self
    }

    /// Sets its unit (a count of something other than items: `elements` spacings).
    pub fn unit(&mut self, unit: &'static str) -> &mut Figure {
        self.unit = unit;
        self
    }

    /// Shows it with this many significant digits.
    pub fn digits(&mut self, digits: usize) -> &mut Figure {
        self.digits = digits.max(1);
        self
    }

    /// The value with its unit, for people (`2830 m/s`, `583`, `no`).
    pub fn shown(&self) -> String {
        let with_unit = |v: String| match self.unit {
            "" | "1" => v,
            unit => format!("{v} {unit}"),
        };
        match &self.value {
            Value::Number(v) if !v.is_finite() => "n/a".to_string(),
            Value::Number(v) => with_unit(significant(*v, self.digits)),
            Value::Count(c) => with_unit(c.to_string()),
            Value::Text(t) => t.clone(),
            Value::Bool(b) => yes_no(*b).to_string(),
            Value::Missing => "n/a".to_string(),
        }
    }
}

/// A figure's declaration without its value, as the manifest lists it.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Declaration {
    /// The column of the summary table.
    pub name: String,
    /// Its unit.
    pub unit: String,
    /// What it is.
    pub meaning: String,
}

/// The figures of one stage, in the order of the summary table's columns.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Figures {
    list: Vec<Figure>,
}

impl Figures {
    /// No figures yet.
    pub fn new() -> Figures {
        Figures::default()
    }

    fn add(
        &mut self,
        name: &str,
        value: Value,
        unit: &'static str,
        meaning: &'static str,
    ) -> &mut Figure {
        debug_assert!(self.get(name).is_none(), "figure '{name}' declared twice");
        self.list.push(Figure {
            name: name.to_string(),
            value,
            unit,
            meaning,
            key: None,
            digits: 4,
        });
        self.list.last_mut().expect("just pushed")
    }

    /// A number in `unit`.
    pub fn number(
        &mut self,
        name: &str,
        value: f64,
        unit: &'static str,
        meaning: &'static str,
    ) -> &mut Figure {
        self.add(name, Value::Number(value), unit, meaning)
    }

    /// A count (unit `1`).
    pub fn count(&mut self, name: &str, value: usize, meaning: &'static str) -> &mut Figure {
        let value = i64::try_from(value).unwrap_or(i64::MAX);
        self.add(name, Value::Count(value), "1", meaning)
    }

    /// A signed count (unit `1`).
    pub fn count_i64(&mut self, name: &str, value: i64, meaning: &'static str) -> &mut Figure {
        self.add(name, Value::Count(value), "1", meaning)
    }

    /// A word (no unit).
    pub fn text(
        &mut self,
        name: &str,
        value: impl Into<String>,
        meaning: &'static str,
    ) -> &mut Figure {
        self.add(name, Value::Text(value.into()), "", meaning)
    }

    /// A yes/no answer: a Boolean column, shown as `yes` or `no`.
    pub fn yes_no(&mut self, name: &str, value: bool, meaning: &'static str) -> &mut Figure {
        self.add(name, Value::Bool(value), "", meaning)
    }

    /// A number that may not have been measured (None: null in the table, `n/a` for people).
    pub fn maybe(
        &mut self,
        name: &str,
        value: Option<f64>,
        unit: &'static str,
        meaning: &'static str,
    ) -> &mut Figure {
        let value = value
            .filter(|v| v.is_finite())
            .map_or(Value::Missing, Value::Number);
        self.add(name, value, unit, meaning)
    }

    /// Appends `other`'s figures.
    pub fn extend(&mut self, other: Figures) {
        for f in other.list {
            debug_assert!(self.get(&f.name).is_none(), "figure '{}' twice", f.name);
            self.list.push(f);
        }
    }

    /// The figure called `name`.
    pub fn get(&self, name: &str) -> Option<&Figure> {
        self.list.iter().find(|f| f.name == name)
    }

    /// Shows the figure called `name` in the run table with `template` (a figure declared
    /// by a helper, made a key figure by the stage).
    pub fn key_of(&mut self, name: &str, template: &'static str) {
        if let Some(f) = self.list.iter_mut().find(|f| f.name == name) {
            f.key = Some(template);
        }
    }

    /// Every figure, in order.
    pub fn iter(&self) -> impl Iterator<Item = &Figure> {
        self.list.iter()
    }

    /// The one-row `summary` table: one column per figure, in order, each with its unit and
    /// meaning in the field metadata; a number not measured (or not finite) is null.
    pub fn table(&self) -> Table {
        let mut b = TableBuilder::new("summary");
        for f in &self.list {
            b = match &f.value {
                Value::Number(v) => b.f64s(&f.name, [*v]).unit(f.unit),
                Value::Missing => b.opt_f64s(&f.name, [None]).unit(f.unit),
                Value::Count(v) => b.i64s(&f.name, [*v]).unit(f.unit),
                Value::Text(v) => b.strings(&f.name, [v.as_str()]),
                Value::Bool(v) => b.bools(&f.name, [*v]),
            }
            .meta("meaning", f.meaning);
        }
        b.build()
    }

    /// The run table's key figure: the key figures, shown with their templates, joined; a
    /// number that is not finite (a velocity never measured) is left out.
    pub fn key_line(&self) -> String {
        self.list
            .iter()
            .filter(|f| !matches!(f.value, Value::Missing))
            .filter(|f| !matches!(f.value, Value::Number(v) if !v.is_finite()))
            .filter_map(|f| f.key.map(|template| template.replace("{}", &f.shown())))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The declarations (name, unit, meaning) for the manifest.
    pub fn declarations(&self) -> Vec<Declaration> {
        self.list
            .iter()
            .map(|f| Declaration {
                name: f.name.clone(),
                unit: f.unit.to_string(),
                meaning: f.meaning.to_string(),
            })
            .collect()
    }
}

/// The value of column `name` in the first row of a summary table (a null is
/// [`Value::Missing`]; None when there is no such column).
pub fn value(batch: &RecordBatch, name: &str) -> Option<Value> {
    let c = batch.column_by_name(name)?;
    if c.is_empty() {
        return None;
    }
    if c.is_null(0) {
        return Some(Value::Missing);
    }
    match c.data_type() {
        DataType::Float64 => Some(Value::Number(c.as_primitive::<Float64Type>().value(0))),
        DataType::Int64 => Some(Value::Count(c.as_primitive::<Int64Type>().value(0))),
        DataType::Utf8 => Some(Value::Text(c.as_string::<i32>().value(0).to_string())),
        DataType::Boolean => Some(Value::Bool(c.as_boolean().value(0))),
        _ => None,
    }
}

/// A number from a summary table, None when absent or not measured (counts as numbers).
pub fn maybe_number(t: &Table, name: &str) -> Option<f64> {
    match value(&t.batch, name) {
        Some(Value::Number(v)) => Some(v),
        Some(Value::Count(c)) => Some(c as f64),
        _ => None,
    }
}

/// A number from a summary table for arithmetic that carries a missing value through: NaN when
/// absent or not measured (a table never holds it: [`Figures::table`] writes it as null).
pub fn number(t: &Table, name: &str) -> f64 {
    maybe_number(t, name).unwrap_or(f64::NAN)
}

/// A word from a summary table, an answer as `yes`/`no` ("" when absent).
pub fn text(t: &Table, name: &str) -> String {
    match value(&t.batch, name) {
        Some(Value::Text(t)) => t,
        Some(Value::Bool(b)) => yes_no(b).to_string(),
        _ => String::new(),
    }
}

/// An answer from a summary table (None when absent).
pub fn answer(t: &Table, name: &str) -> Option<bool> {
    match value(&t.batch, name) {
        Some(Value::Bool(b)) => Some(b),
        _ => None,
    }
}

/// `yes` or `no`.
pub fn yes_no(b: bool) -> &'static str {
    if b { "yes" } else { "no" }
}

/// `v` with `digits` significant digits: fixed notation from 1e-3 to 1e6, else scientific.
pub fn significant(v: f64, digits: usize) -> String {
    if v == 0.0 {
        return "0".to_string();
    }
    let magnitude = v.abs().log10().floor() as i64;
    if (-3..6).contains(&magnitude) {
        let decimals = (digits as i64 - 1 - magnitude).max(0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{v:.prec$e}", prec = digits.saturating_sub(1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_digits_in_fixed_and_scientific_notation() {
        assert_eq!(significant(2830.300877, 4), "2830");
        assert_eq!(significant(0.92796, 4), "0.9280");
        assert_eq!(significant(1.0426712, 6), "1.04267");
        assert_eq!(significant(5.861077e8, 4), "5.861e8");
        assert_eq!(significant(-1.5e-5, 2), "-1.5e-5");
        assert_eq!(significant(0.0, 4), "0");
    }

    #[test]
    fn the_summary_table_and_the_key_line_come_from_one_declaration() {
        let mut f = Figures::new();
        f.number("rupture_velocity_m_per_s", 2830.3, "m/s", "Vr")
            .key("Vr {}");
        f.count("cracks", 583, "pore springs that broke")
            .key("{} cracks");
        f.yes_no("arrested", false, "whether the front stopped")
            .key("arrested: {}");
        f.number("unseen", f64::NAN, "m", "not shown")
            .key("never {}");
        assert_eq!(f.key_line(), "Vr 2830 m/s, 583 cracks, arrested: no");
        let t = f.table();
        assert_eq!(t.name, "summary");
        assert_eq!(t.batch.num_rows(), 1);
        let names: Vec<String> = t
            .batch
            .schema()
            .fields()
            .iter()
            .map(|c| c.name().clone())
            .collect();
        assert_eq!(
            names,
            ["rupture_velocity_m_per_s", "cracks", "arrested", "unseen"]
        );
        assert_eq!(f.declarations()[0].unit, "m/s");
        assert_eq!(f.get("cracks").map(|c| c.unit), Some("1"));
    }
}
