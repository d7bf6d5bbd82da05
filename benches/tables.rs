//! Table benchmark (`cargo bench --bench tables`): what writing and reading a model's state
//! tables costs, against the simulation it follows. The state of case S of the kernel
//! benchmark (250 x 400 = 100,000 bonded discs): every state table to Parquet and back into a
//! model, as each stage boundary does.

use divan::{Bencher, black_box};
use edem_pipe::kernel::*;
use edem_pipe::tables::state::{snapshot_from, snapshot_tables};
use edem_pipe::tables::{Table, read_parquet, write_parquet};

fn main() {
    divan::main();
}

fn state(rows: usize, columns: usize) -> (Snapshot, Vec<String>) {
    let m = Material::paper_table_6_1();
    let lattice = square_lattice(rows, columns, 2.5, 5.0, LatticeSupports::PAPER, 0, &m);
    let pores = PoreSpringSet::bond(&lattice.elements, &[m]);
    let config = SceneConfig::new(1e-4, 0.25);
    let sim = Simulation::new(lattice.elements, pores, vec![m], config).expect("a valid scene");
    let groups = vec!["inner".to_string(); sim.elements.len()];
    (sim.snapshot(), groups)
}

#[divan::bench(sample_count = 5)]
fn write_and_read_the_state_of_100k_elements(bencher: Bencher) {
    let (snapshot, groups) = state(250, 400);
    let names: Vec<&str> = groups.iter().map(String::as_str).collect();
    let dir = std::env::temp_dir().join(format!("edem-bench-tables-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    bencher.bench_local(|| {
        let tables = snapshot_tables(&snapshot, &names);
        for t in &tables {
            write_parquet(&dir.join(format!("{}.parquet", t.name)), t, &[]).unwrap();
        }
        let back: Vec<Table> = tables
            .iter()
            .map(|t| {
                let batch = read_parquet(&dir.join(format!("{}.parquet", t.name))).unwrap();
                Table::new(&t.name, batch)
            })
            .collect();
        black_box(snapshot_from(&back).unwrap());
    });
    let _ = std::fs::remove_dir_all(&dir);
}
