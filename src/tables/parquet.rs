//! Parquet files of tables. Files are written deterministically (fixed writer settings, fixed
//! `created_by`, metadata in a fixed order), so the same table gives the same bytes, and
//! pandas, polars and DuckDB read them as they are.

use std::fs::File;
use std::io::{self, Write};
use std::path::Path;
use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, Int64Array, RecordBatch, StringArray};
use arrow_schema::{DataType, Schema};
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use sha2::{Digest, Sha256};

use super::{Table, hex};

/// Writes `table` to `path` as Parquet (zstd level 3) with `metadata` as key-value metadata,
/// and returns the sha256 of the file's bytes (hex).
pub fn write_parquet(
    path: &Path,
    table: &Table,
    metadata: &[(&str, String)],
) -> io::Result<String> {
    let bytes = parquet_bytes(table, metadata, true)?;
    let mut file = File::create(path)?;
    file.write_all(&bytes)?;
    file.sync_all()?;
    Ok(hex(&Sha256::digest(&bytes)))
}

/// The sha256 (hex) of a table's content: its columns, their names, types and field metadata
/// (units), without key-value metadata or compression. Two tables that hold the same values in
/// the same schema have the same content hash whoever made them; what the cache's downstream
/// keys cover (the provenance in a file names its key and the code, which a rerun changes).
pub fn content_hash(table: &Table) -> io::Result<String> {
    let fields = table.batch.schema().fields().clone();
    let bare = RecordBatch::try_new(
        Arc::new(Schema::new(fields)),
        table.batch.columns().to_vec(),
    )
    .map_err(io::Error::other)?;
    let bare = Table::new(&table.name, bare);
    Ok(hex(&Sha256::digest(parquet_bytes(&bare, &[], false)?)))
}

fn parquet_bytes(
    table: &Table,
    metadata: &[(&str, String)],
    compress: bool,
) -> io::Result<Vec<u8>> {
    let key_value = metadata
        .iter()
        .map(|(k, v)| KeyValue::new(k.to_string(), v.clone()))
        .collect();
    let compression = if compress {
        Compression::ZSTD(ZstdLevel::try_new(3).map_err(io::Error::other)?)
    } else {
        Compression::UNCOMPRESSED
    };
    let properties = WriterProperties::builder()
        .set_compression(compression)
        .set_created_by(format!("edem-pipe {}", env!("CARGO_PKG_VERSION")))
        .set_key_value_metadata(Some(key_value))
        .build();
    let mut bytes = Vec::new();
    {
        let mut writer = ArrowWriter::try_new(&mut bytes, table.batch.schema(), Some(properties))
            .map_err(io::Error::other)?;
        writer.write(&table.batch).map_err(io::Error::other)?;
        writer.close().map_err(io::Error::other)?;
    }
    Ok(bytes)
}

/// The key-value metadata of a Parquet file, read from its footer only (no data pages).
pub fn file_metadata(path: &Path) -> io::Result<Vec<(String, String)>> {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    quiet_panics::guarded(|| {
        let reader = SerializedFileReader::new(File::open(path)?)
            .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e))?;
        let kv = reader.metadata().file_metadata().key_value_metadata();
        Ok(kv
            .map(|list| {
                list.iter()
                    .map(|k| (k.key.clone(), k.value.clone().unwrap_or_default()))
                    .collect()
            })
            .unwrap_or_default())
    })
    .unwrap_or_else(|what| Err(io::Error::new(io::ErrorKind::InvalidData, what)))
}

/// Reads a Parquet file into one batch. A corrupt file is an error, never a panic: the parquet
/// crate (60.2) panics on some corrupt pages (tests/it/fuzz_inputs.rs found them), so the read runs
/// under `catch_unwind`, with the panic message kept out of the user's terminal.
pub fn read_parquet(path: &Path) -> io::Result<RecordBatch> {
    quiet_panics::guarded(|| read_parquet_unguarded(path)).unwrap_or_else(|what| {
        Err(io::Error::new(
            io::ErrorKind::InvalidData,
            format!("{}: corrupt Parquet file ({what})", path.display()),
        ))
    })
}

/// Panics caught on purpose, without the default hook's message.
mod quiet_panics {
    use std::cell::Cell;
    use std::panic::{AssertUnwindSafe, catch_unwind};
    use std::sync::Once;

    thread_local! {
        static QUIET: Cell<bool> = const { Cell::new(false) };
    }

    /// Runs `f`; a panic inside it becomes `Err` with its message.
    pub fn guarded<T>(f: impl FnOnce() -> T) -> Result<T, String> {
        static HOOK: Once = Once::new();
        HOOK.call_once(|| {
            let previous = std::panic::take_hook();
            std::panic::set_hook(Box::new(move |info| {
                if !QUIET.with(Cell::get) {
                    previous(info);
                }
            }));
        });
        let was = QUIET.with(|q| q.replace(true));
        let outcome = catch_unwind(AssertUnwindSafe(f));
        QUIET.with(|q| q.set(was));
        outcome.map_err(|payload| {
            payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "the reader failed".to_string())
        })
    }
}

fn read_parquet_unguarded(path: &Path) -> io::Result<RecordBatch> {
    // one read of the whole file: the tables are small, and parsing from memory spares the
    // reader a duplicated descriptor, a seek and a close per column chunk
    let data = bytes::Bytes::from(std::fs::read(path)?);
    let builder = ParquetRecordBatchReaderBuilder::try_new(data).map_err(|e| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("{}: {e}", path.display()),
        )
    })?;
    // The file's schema with its metadata (the provenance): the batches carry the fields only.
    let schema = builder.schema().clone();
    let reader = builder
        .build()
        .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e))?;
    let batches: Vec<RecordBatch> = reader
        .collect::<Result<_, _>>()
        .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e))?;
    arrow_select_concat(schema, &batches)
}

fn arrow_select_concat(schema: Arc<Schema>, batches: &[RecordBatch]) -> io::Result<RecordBatch> {
    match batches {
        [] => Ok(RecordBatch::new_empty(schema)),
        [one] => RecordBatch::try_new(schema, one.columns().to_vec()).map_err(io::Error::other),
        many => {
            // Column by column: concatenate through the arrays' own builders.
            let columns = (0..schema.fields().len())
                .map(|c| {
                    let parts: Vec<&dyn arrow_array::Array> =
                        many.iter().map(|b| b.column(c).as_ref()).collect();
                    concat(&parts)
                })
                .collect::<io::Result<Vec<_>>>()?;
            RecordBatch::try_new(schema, columns).map_err(io::Error::other)
        }
    }
}

fn concat(parts: &[&dyn arrow_array::Array]) -> io::Result<ArrayRef> {
    use arrow_array::cast::AsArray;
    use arrow_array::types::{Float64Type, Int64Type, UInt32Type, UInt64Type};
    let first = parts.first().ok_or_else(|| io::Error::other("no parts"))?;
    Ok(match first.data_type() {
        DataType::Float64 => Arc::new(Float64Array::from_iter(
            parts
                .iter()
                .flat_map(|p| p.as_primitive::<Float64Type>().iter()),
        )),
        DataType::Int64 => Arc::new(Int64Array::from_iter(
            parts
                .iter()
                .flat_map(|p| p.as_primitive::<Int64Type>().iter()),
        )),
        DataType::UInt32 => Arc::new(arrow_array::UInt32Array::from_iter(
            parts
                .iter()
                .flat_map(|p| p.as_primitive::<UInt32Type>().iter()),
        )),
        DataType::UInt64 => Arc::new(arrow_array::UInt64Array::from_iter(
            parts
                .iter()
                .flat_map(|p| p.as_primitive::<UInt64Type>().iter()),
        )),
        DataType::Utf8 => Arc::new(StringArray::from_iter(
            parts.iter().flat_map(|p| p.as_string::<i32>().iter()),
        )),
        DataType::Boolean => Arc::new(arrow_array::BooleanArray::from_iter(
            parts.iter().flat_map(|p| p.as_boolean().iter()),
        )),
        other => {
            return Err(io::Error::other(format!(
                "cannot concatenate {other} columns"
            )));
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parquet_round_trip_keeps_values_nulls_units_and_metadata_and_bytes_are_deterministic() {
        let dir = std::env::temp_dir().join(format!("edem-tables-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // More rows than one batch of the reader, with every column type and nulls.
        let n = 3000;
        let t = crate::tables::TableBuilder::new("summary")
            .i64s("elements", (0..n).map(|k| k as i64))
            .unit("1")
            .f64s(
                "vr_over_vp",
                (0..n).map(|k| if k % 7 == 0 { f64::NAN } else { 0.9 }),
            )
            .unit("1")
            .opt_strings("case", (0..n).map(|k| (k % 5 != 0).then_some("standard")))
            .bools("arrested", (0..n).map(|k| k % 2 == 0))
            .opt_u64s("step", (0..n).map(|k| (k % 3 != 0).then_some(k as u64)))
            .build();
        let a = write_parquet(&dir.join("a.parquet"), &t, &[("stage", "x".into())]).unwrap();
        let b = write_parquet(&dir.join("b.parquet"), &t, &[("stage", "x".into())]).unwrap();
        assert_eq!(a, b, "same table, same bytes");
        assert_eq!(content_hash(&t).unwrap(), content_hash(&t).unwrap());
        let back = read_parquet(&dir.join("a.parquet")).unwrap();
        assert_eq!(back.columns(), t.batch.columns());
        assert_eq!(
            back.schema().fields(),
            t.batch.schema().fields(),
            "types, nulls, units"
        );
        assert_eq!(back.schema().metadata()["stage"], "x");
        assert!(back.column(1).is_null(0), "a NaN is written as null");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
