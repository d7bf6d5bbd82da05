//! Provenance on every table a stage writes: who made it, from what, in what units, visible to
//! every reader. The same keys go on the Arrow schema (pyarrow's `schema.metadata`, polars'
//! `read_parquet_schema` / `read_parquet_metadata`) and in the Parquet file's key-value
//! metadata (DuckDB's `parquet_kv_metadata`), each column's unit on its field (`unit`).
//!
//! Event and output tables also get a first column `stage`, so that rows globbed from many
//! stages' files keep where they came from; the state tables (which carry a model to the next
//! stage) do not.

use std::sync::Arc;

use arrow_array::{ArrayRef, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema};

use super::{Table, UNIT_KEY};

/// The version of the metadata's shape (the keys below).
pub const FORMAT: &str = "1";

/// The names of the state tables, then the given ones (a stage kind's `writes`).
macro_rules! state_tables_and {
    ($($name:literal),* $(,)?) => {
        &[
            "elements",
            "divisions",
            "pore_springs",
            "contacts",
            "clock",
            "neighbour_reference",
            $($name),*
        ]
    };
}
pub(crate) use state_tables_and;

/// The tables that carry a model from stage to stage (elements, divisions, pore springs,
/// contacts, clock, neighbour reference): no `stage` column.
pub const STATE_TABLES: &[&str] = state_tables_and!();

/// Who made a table and from what.
#[derive(Clone, Debug, PartialEq)]
pub struct Provenance {
    /// The pipeline whose run made it.
    pub pipeline: String,
    /// The stage that made it.
    pub stage: String,
    /// The stage's kind.
    pub kind: String,
    /// The stage's cache key.
    pub key: String,
    /// The seed it drew random numbers from (None: it draws none).
    pub seed: Option<u64>,
    /// The code fingerprint its key covers.
    pub code: String,
    /// Its resolved parameters, canonical JSON.
    pub params: String,
}

impl Provenance {
    /// The metadata of table `table` with these fields made by this stage: every key, then
    /// the table's name and the units of its columns as JSON (for readers that see only the
    /// file's metadata).
    fn metadata(&self, table: &str, fields: &[Arc<Field>]) -> Vec<(String, String)> {
        let units: serde_json::Map<String, serde_json::Value> = fields
            .iter()
            .filter_map(|f| {
                let unit = f.metadata().get(UNIT_KEY)?;
                Some((f.name().clone(), serde_json::Value::String(unit.clone())))
            })
            .collect();
        let seed = self
            .seed
            .map_or_else(|| "none".to_string(), |s| s.to_string());
        [
            ("edem_pipe.format", FORMAT.to_string()),
            ("edem_pipe.pipeline", self.pipeline.clone()),
            ("edem_pipe.stage", self.stage.clone()),
            ("edem_pipe.kind", self.kind.clone()),
            ("edem_pipe.key", self.key.clone()),
            ("edem_pipe.seed", seed),
            ("edem_pipe.code_fingerprint", self.code.clone()),
            ("edem_pipe.params", self.params.clone()),
            ("edem_pipe.table", table.to_string()),
            (
                "edem_pipe.units",
                serde_json::Value::Object(units).to_string(),
            ),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect()
    }

    /// `table` as written: a `stage` column first (not for state tables) and the metadata on
    /// its schema.
    pub fn apply(&self, table: &Table) -> Table {
        let batch = &table.batch;
        let mut fields: Vec<Arc<Field>> = batch.schema().fields().iter().cloned().collect();
        let mut columns: Vec<ArrayRef> = batch.columns().to_vec();
        // A table handed on from upstream names the stage that writes it now.
        if let Ok(at) = batch.schema().index_of("stage") {
            fields.remove(at);
            columns.remove(at);
        }
        if !STATE_TABLES.contains(&table.name.as_str()) {
            let stage = StringArray::from_iter_values(std::iter::repeat_n(
                self.stage.as_str(),
                batch.num_rows(),
            ));
            fields.insert(0, Arc::new(Field::new("stage", DataType::Utf8, false)));
            columns.insert(0, Arc::new(stage));
        }
        let metadata: std::collections::HashMap<String, String> =
            self.metadata(&table.name, &fields).into_iter().collect();
        let schema = Schema::new(fields).with_metadata(metadata);
        let batch = RecordBatch::try_new(Arc::new(schema), columns)
            .expect("the same columns, and a stage column of their length");
        Table::new(&table.name, batch)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tables::TableBuilder;

    fn provenance() -> Provenance {
        Provenance {
            pipeline: "paper".into(),
            stage: "standard".into(),
            kind: "rupture".into(),
            key: "ab".repeat(32),
            seed: None,
            code: "c0de".into(),
            params: "{}".into(),
        }
    }

    #[test]
    fn event_tables_get_a_stage_column_and_every_table_the_metadata() {
        let t = TableBuilder::new("cracks")
            .f64s("time_s", [0.5, 0.6])
            .unit("s")
            .build();
        let out = provenance().apply(&t);
        let schema = out.batch.schema();
        assert_eq!(schema.field(0).name(), "stage");
        assert_eq!(schema.metadata()["edem_pipe.stage"], "standard");
        assert_eq!(schema.metadata()["edem_pipe.seed"], "none");
        assert_eq!(schema.metadata()["edem_pipe.units"], r#"{"time_s":"s"}"#);
        assert_eq!(schema.field(1).metadata()[UNIT_KEY], "s");
        let state = TableBuilder::new("elements").u32s("id", [0]).build();
        let out = provenance().apply(&state);
        assert_eq!(
            out.batch.num_columns(),
            1,
            "state tables keep their columns"
        );
        assert_eq!(out.batch.schema().metadata()["edem_pipe.table"], "elements");
    }
}
