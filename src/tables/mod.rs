//! Tables: the Arrow schema of every table a stage writes, their writers and readers, and
//! their Parquet files. Stages and the pipeline use it; it knows nothing of either.
//!
//! - [`parquet`]: deterministic Parquet files (the same table gives the same bytes).
//! - [`elements`], [`state`]: the state tables that carry a model from one stage to the next.
//! - [`events`]: cracks and reaction-force series.
//! - [`series`]: the stage-specific output tables (rest decay, rupture front, trials, ...).
//! - [`summary`]: a stage's figures, declared once with their units and meanings.
//! - [`materials`]: the material record as tables and pipeline files name its fields.
//! - [`provenance`]: who made a table, from what, in what units, on its schema and file.

pub mod elements;
pub mod events;
pub mod materials;
pub mod parquet;
pub mod provenance;
pub mod series;
pub mod state;
pub mod summary;
pub mod waves;

use std::sync::Arc;

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int64Type, UInt32Type, UInt64Type};
use arrow_array::{
    Array, ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray, UInt32Array,
    UInt64Array,
};
use arrow_schema::{DataType, Field, Schema};

pub use parquet::{content_hash, file_metadata, read_parquet, write_parquet};

/// A named table.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// The name (`elements`, `summary`, ...), also the file's stem.
    pub name: String,
    /// Its rows.
    pub batch: RecordBatch,
}

impl Table {
    /// A table from a batch.
    pub fn new(name: &str, batch: RecordBatch) -> Table {
        Table {
            name: name.to_string(),
            batch,
        }
    }

    /// The table called `name` among `tables`.
    pub fn find<'a>(tables: &'a [Table], name: &str) -> Option<&'a Table> {
        tables.iter().find(|t| t.name == name)
    }
}

/// A table that does not have the columns its reader expects.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TableError {
    /// A column is not there.
    #[error("column '{0}' is missing")]
    Missing(String),
    /// A column has another type.
    #[error("column '{column}' is {found} where {expected} is expected")]
    WrongType {
        /// The column.
        column: String,
        /// Its type.
        found: String,
        /// The type the reader needs.
        expected: String,
    },
    /// A value the reader does not know.
    #[error("{0}")]
    Invalid(String),
    /// A table that is not there.
    #[error("no '{0}' table")]
    NoTable(String),
}

/// Typed access to the columns of a batch, for the readers.
pub struct Columns<'a>(pub &'a RecordBatch);

impl<'a> Columns<'a> {
    fn column(&self, name: &str, expected: &DataType) -> Result<&'a ArrayRef, TableError> {
        let c = self
            .0
            .column_by_name(name)
            .ok_or_else(|| TableError::Missing(name.to_string()))?;
        if c.data_type() != expected {
            return Err(TableError::WrongType {
                column: name.to_string(),
                found: c.data_type().to_string(),
                expected: expected.to_string(),
            });
        }
        Ok(c)
    }

    fn complete(&self, name: &str, c: &'a ArrayRef) -> Result<&'a ArrayRef, TableError> {
        match c.null_count() {
            0 => Ok(c),
            n => Err(TableError::Invalid(format!(
                "column '{name}' has {n} missing values where every row needs one"
            ))),
        }
    }

    /// A Float64 column's values (every row must have one).
    pub fn f64s(&self, name: &str) -> Result<Vec<f64>, TableError> {
        let c = self.complete(name, self.column(name, &DataType::Float64)?)?;
        Ok(c.as_primitive::<Float64Type>().values().to_vec())
    }

    /// A Float64 column's values, None where missing.
    pub fn opt_f64s(&self, name: &str) -> Result<Vec<Option<f64>>, TableError> {
        let c = self.column(name, &DataType::Float64)?;
        Ok(c.as_primitive::<Float64Type>().iter().collect())
    }

    /// A UInt64 column's values, None where missing.
    pub fn opt_u64s(&self, name: &str) -> Result<Vec<Option<u64>>, TableError> {
        let c = self.column(name, &DataType::UInt64)?;
        Ok(c.as_primitive::<UInt64Type>().iter().collect())
    }

    /// A Utf8 column's words, None where missing.
    pub fn opt_strings(&self, name: &str) -> Result<Vec<Option<String>>, TableError> {
        let c = self.column(name, &DataType::Utf8)?;
        Ok(c.as_string::<i32>()
            .iter()
            .map(|s| s.map(str::to_string))
            .collect())
    }

    /// A UInt32 column's values.
    pub fn u32s(&self, name: &str) -> Result<Vec<u32>, TableError> {
        let c = self.complete(name, self.column(name, &DataType::UInt32)?)?;
        Ok(c.as_primitive::<UInt32Type>().values().to_vec())
    }

    /// A UInt64 column's values.
    pub fn u64s(&self, name: &str) -> Result<Vec<u64>, TableError> {
        let c = self.complete(name, self.column(name, &DataType::UInt64)?)?;
        Ok(c.as_primitive::<UInt64Type>().values().to_vec())
    }

    /// An Int64 column's values.
    pub fn i64s(&self, name: &str) -> Result<Vec<i64>, TableError> {
        let c = self.complete(name, self.column(name, &DataType::Int64)?)?;
        Ok(c.as_primitive::<Int64Type>().values().to_vec())
    }

    /// A Boolean column's values.
    pub fn bools(&self, name: &str) -> Result<Vec<bool>, TableError> {
        let c = self.column(name, &DataType::Boolean)?;
        Ok(c.as_boolean().iter().map(|b| b.unwrap_or(false)).collect())
    }

    /// A Utf8 column's values (a null reads as "").
    pub fn strings(&self, name: &str) -> Result<Vec<String>, TableError> {
        let c = self.column(name, &DataType::Utf8)?;
        Ok(c.as_string::<i32>()
            .iter()
            .map(|s| s.unwrap_or("").to_string())
            .collect())
    }
}

/// Builds a table column by column; all columns have one length. A float that is not finite
/// (a speed never measured, an arrest that did not happen) is written as null, never NaN: a
/// column with a null is declared nullable, the others not. `unit` gives the column just added
/// its SI unit, in the field metadata under [`UNIT_KEY`] (`m/s`; `1` for counts and ratios).
pub struct TableBuilder {
    name: String,
    fields: Vec<Field>,
    columns: Vec<ArrayRef>,
}

/// The field-metadata key of a column's unit.
pub const UNIT_KEY: &str = "unit";

impl TableBuilder {
    /// An empty table called `name`.
    pub fn new(name: &str) -> TableBuilder {
        TableBuilder {
            name: name.to_string(),
            fields: Vec::new(),
            columns: Vec::new(),
        }
    }

    fn push(mut self, name: &str, column: ArrayRef) -> TableBuilder {
        let nullable = column.null_count() > 0;
        self.fields
            .push(Field::new(name, column.data_type().clone(), nullable));
        self.columns.push(column);
        self
    }

    /// Gives the column just added its unit.
    pub fn unit(self, unit: &str) -> TableBuilder {
        self.meta(UNIT_KEY, unit)
    }

    /// Adds `key: value` to the field metadata of the column just added (`symbol: beta`).
    pub fn meta(mut self, key: &str, value: &str) -> TableBuilder {
        if let Some(last) = self.fields.pop() {
            let mut metadata = last.metadata().clone();
            metadata.insert(key.to_string(), value.to_string());
            self.fields.push(last.with_metadata(metadata));
        }
        self
    }

    /// A Float64 column; a value that is not finite is null.
    pub fn f64s(self, name: &str, values: impl IntoIterator<Item = f64>) -> TableBuilder {
        self.opt_f64s(name, values.into_iter().map(|v| v.is_finite().then_some(v)))
    }

    /// A Float64 column of values that may be missing (null); one that is not finite is null.
    pub fn opt_f64s(
        self,
        name: &str,
        values: impl IntoIterator<Item = Option<f64>>,
    ) -> TableBuilder {
        let values = values.into_iter().map(|v| v.filter(|x| x.is_finite()));
        self.push(name, Arc::new(Float64Array::from_iter(values)))
    }

    /// A Float64 column of values that may be missing, with its unit.
    pub fn f64s_of(
        self,
        name: &str,
        unit: &str,
        values: impl IntoIterator<Item = Option<f64>>,
    ) -> TableBuilder {
        self.opt_f64s(name, values).unit(unit)
    }

    /// A UInt32 column.
    pub fn u32s(self, name: &str, values: impl IntoIterator<Item = u32>) -> TableBuilder {
        self.push(name, Arc::new(UInt32Array::from_iter_values(values)))
    }

    /// A UInt64 column.
    pub fn u64s(self, name: &str, values: impl IntoIterator<Item = u64>) -> TableBuilder {
        self.push(name, Arc::new(UInt64Array::from_iter_values(values)))
    }

    /// A UInt64 column of values that may be missing (null).
    pub fn opt_u64s(
        self,
        name: &str,
        values: impl IntoIterator<Item = Option<u64>>,
    ) -> TableBuilder {
        self.push(name, Arc::new(UInt64Array::from_iter(values)))
    }

    /// An Int64 column.
    pub fn i64s(self, name: &str, values: impl IntoIterator<Item = i64>) -> TableBuilder {
        self.push(name, Arc::new(Int64Array::from_iter_values(values)))
    }

    /// An Int64 column of values that may be missing (null).
    pub fn opt_i64s(
        self,
        name: &str,
        values: impl IntoIterator<Item = Option<i64>>,
    ) -> TableBuilder {
        self.push(name, Arc::new(Int64Array::from_iter(values)))
    }

    /// A Boolean column.
    pub fn bools(self, name: &str, values: impl IntoIterator<Item = bool>) -> TableBuilder {
        let values: Vec<bool> = values.into_iter().collect();
        self.push(name, Arc::new(BooleanArray::from(values)))
    }

    /// A Boolean column of answers that may be missing (null).
    pub fn opt_bools(
        self,
        name: &str,
        values: impl IntoIterator<Item = Option<bool>>,
    ) -> TableBuilder {
        let values: Vec<Option<bool>> = values.into_iter().collect();
        self.push(name, Arc::new(BooleanArray::from(values)))
    }

    /// A Utf8 column.
    pub fn strings<S: AsRef<str>>(
        self,
        name: &str,
        values: impl IntoIterator<Item = S>,
    ) -> TableBuilder {
        self.push(name, Arc::new(StringArray::from_iter_values(values)))
    }

    /// A Utf8 column of words that may be missing (null).
    pub fn opt_strings<S: AsRef<str>>(
        self,
        name: &str,
        values: impl IntoIterator<Item = Option<S>>,
    ) -> TableBuilder {
        self.push(name, Arc::new(StringArray::from_iter(values)))
    }

    /// The table. Columns of different lengths are a bug of the caller.
    pub fn build(self) -> Table {
        let batch = RecordBatch::try_new(Arc::new(Schema::new(self.fields)), self.columns)
            .expect("every column of a table has one length");
        Table::new(&self.name, batch)
    }
}

/// The unit a table's column declares (None for words, answers and undeclared columns).
pub fn unit_of(batch: &RecordBatch, column: &str) -> Option<String> {
    let schema = batch.schema();
    let field = schema.field_with_name(column).ok()?;
    field.metadata().get(UNIT_KEY).cloned()
}

/// Lower-case hex of bytes.
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}
