//! Every table a stage writes reads in polars as it is: the same rows, the same columns with
//! the same types as written through arrow.

mod support;

use polars::prelude::*;
use support::{DEMO, Project};

#[test]
fn every_stage_table_reads_in_polars_with_its_schema() {
    let p = Project::new("polars");
    p.write("pipelines/demo.yaml", DEMO);
    p.ok(&["run", "pipelines/demo.yaml"]);
    let mut read = 0;
    for stage in ["fault", "crust", "bonds"] {
        let dir = p.dir.join("results/demo").join(stage);
        for entry in std::fs::read_dir(&dir).unwrap().flatten() {
            let path = entry.path();
            if path.extension().is_none_or(|x| x != "parquet") {
                continue;
            }
            let arrow = edem_pipe::pipeline::tables::read_parquet(&path).unwrap();
            let frame = ParquetReader::new(std::fs::File::open(&path).unwrap())
                .finish()
                .unwrap();
            assert_eq!(frame.height(), arrow.num_rows(), "{}", path.display());
            assert_eq!(frame.width(), arrow.num_columns(), "{}", path.display());
            for (column, field) in frame.columns().iter().zip(arrow.schema().fields()) {
                assert_eq!(column.name().as_str(), field.name());
                let expected = match field.data_type() {
                    arrow_schema::DataType::Float64 => DataType::Float64,
                    arrow_schema::DataType::Int64 => DataType::Int64,
                    arrow_schema::DataType::UInt32 => DataType::UInt32,
                    arrow_schema::DataType::UInt64 => DataType::UInt64,
                    arrow_schema::DataType::Boolean => DataType::Boolean,
                    arrow_schema::DataType::Utf8 => DataType::String,
                    other => panic!("unexpected column type {other}"),
                };
                assert_eq!(
                    column.dtype(),
                    &expected,
                    "{}: {}",
                    path.display(),
                    field.name()
                );
            }
            read += 1;
        }
    }
    assert_eq!(
        read,
        3 + 3 + 4,
        "elements, divisions, summary x2 and pore_springs"
    );
    // A value, not only a shape: the fault lattice's summary as polars sees it.
    let summary = p.dir.join("results/demo/fault/summary.parquet");
    let frame = ParquetReader::new(std::fs::File::open(summary).unwrap())
        .finish()
        .unwrap();
    let elements = frame.column("elements").unwrap().i64().unwrap().get(0);
    assert_eq!(elements, Some(200));
}
