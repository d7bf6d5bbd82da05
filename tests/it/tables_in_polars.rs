//! Every table a stage writes reads in polars as it is: the same rows, the same columns with
//! the same types as written through arrow.

use crate::support::{DEMO, Project};
use polars::prelude::*;

/// Reads every Parquet table of `stages` in polars and checks it against arrow's reading;
/// returns the number of tables read.
fn check_tables(p: &Project, pipeline: &str, stages: &[&str]) -> usize {
    let mut read = 0;
    for stage in stages {
        let dir = p.dir.join("results").join(pipeline).join(stage);
        for entry in std::fs::read_dir(&dir).unwrap().flatten() {
            let path = entry.path();
            if path.extension().is_none_or(|x| x != "parquet") {
                continue;
            }
            let arrow = edem_pipe::tables::read_parquet(&path).unwrap();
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
    read
}

#[test]
fn every_stage_table_reads_in_polars_with_its_schema() {
    let p = Project::new("polars");
    p.write("pipelines/demo.yaml", DEMO);
    p.ok(&["run", "pipelines/demo.yaml"]);
    let read = check_tables(&p, "demo", &["fault", "crust", "bonds"]);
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

/// Every dynamic stage kind on a short fault, for its tables.
const DYNAMIC: &str = "\
pipeline: dynamic
seed: 3
defaults: {dt: 1.0e-4}
materials:
  rock: {preset: paper-table-6-1, c_en: 2.0e6}
  grain: {preset: paper-table-4-2-2}
stages:
  fault: {kind: lattice, material: rock, rows: 5, columns: 40, radius: 2.5}
  bonds: {kind: bond, needs: fault}
  press: {kind: press, needs: bonds, displacement: -0.1, rate: 0.5, end_columns: follow}
  shear: {kind: preshear, needs: press, displacement: -3.0, rate: 5.0, end_columns: follow}
  critical: {kind: critical, needs: shear, apply: [beta], cohesion_otherwise: 5.0e9}
  cut:
    kind: rupture
    needs: critical
    incite: {x: 0, z: 0, count: 3}
    limits: {duration: 0.2, quiet_time: 0.05}
    barrier: {start: 100, random: [1.0, 1.5], scale: [cohesion, strain]}
  pair:
    kind: second-crack
    needs: critical
    first: {x: 100, z: 2.5, count: 1}
    settle_time: 0.02
    offsets: [10, 3]
    limits: {duration: 0.1, quiet_time: 0.05}
  swarm:
    kind: crack-swarm
    needs: critical
    z: 2.5
    pairs: [[20, 180]]
    settle_time: 0.02
    trigger: [80, 120]
    limits: {duration: 0.1, quiet_time: 0.05}
    watch: [50, 150]
  grains: {kind: packing, material: grain, count: 150, width: 60, height: 30}
  pressed:
    kind: compress
    dt: 5.0e-5
    needs: grains
    width: 60
    height: 30
    rate: 5.0
    wall_stiffness: 9.0e8
    wall_damping: 2.0e6
  grain-bonds: {kind: bond, needs: pressed}
  box:
    kind: shear-box
    dt: 5.0e-5
    needs: grain-bonds
    displacement: 2.0
    rate: 10.0
    stations: [0.1]
    bin: 0.05
    event_window: 0.005
  base:
    kind: preshear
    needs: grain-bonds
    dt: 5.0e-5
    driven: wall_bottom
    opposite: wall_top
    displacement: 1.0
    rate: 2.5
    end_columns: follow
    ends: [wall_left, wall_right]
    beta: 1.2
  base-critical: {kind: critical, needs: base, apply: [beta], dt: 5.0e-5}
  fracture:
    kind: fracture-by-beta
    dt: 5.0e-5
    needs: base-critical
    beta_rate: 0.1
    duration: 0.2
    lines: [10, 30, 50]
    line_height: 15
  report:
    kind: report
    needs: [cut, pair, swarm]
    title: tables
    cases:
      - {stage: cut, label: cut}
      - {stage: pair, label: pair}
      - {stage: swarm, label: swarm}
";

#[test]
fn the_dynamic_stages_tables_read_in_polars_with_their_schemas() {
    let p = Project::new("polars-dynamic");
    p.write("pipelines/dynamic.yaml", DYNAMIC);
    p.ok(&["run", "pipelines/dynamic.yaml", "--quiet"]);
    let stages = [
        "press", "shear", "critical", "cut", "pair", "swarm", "report",
    ];
    let read = check_tables(&p, "dynamic", &stages);
    // press and preshear: 6 state tables, forces, rest_decay, summary; critical: 6 + cracks +
    // summary; rupture: 6 + cracks, rupture_front, rupture_fits, forces, summary; second-crack: trials,
    // cracks, rest_decay, summary; crack-swarm: cracks, forces, summary; report: cases, summary
    assert_eq!(read, 9 + 9 + 8 + 11 + 4 + 3 + 2);
    assert!(p.dir.join("results/dynamic/summary.md").exists());
}
