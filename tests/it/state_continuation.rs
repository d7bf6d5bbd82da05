//! Loading a saved state and continuing is bit-identical to not having stopped: the state
//! travels through the Parquet tables (elements, divisions, pore_springs, contacts, clock,
//! neighbour_reference) exactly as stages hand it on.

use crate::scenes::*;
use edem_pipe::kernel::*;
use edem_pipe::tables::state::{snapshot_from, snapshot_tables};
use edem_pipe::tables::{Table, read_parquet, write_parquet};

fn scene() -> (Simulation, SceneConfig) {
    let mut m = Material::paper_table_6_1();
    m.element_normal_damping = 2.0e6;
    m.critical_strain = 1.002;
    m.cohesion = 1.0e6;
    let (e, pores) = sheared_lattice(m, 2.0);
    let mut c = SceneConfig::new(5e-5, 0.25);
    c.effects.global_damping = true;
    c.global_damping = 0.5;
    (Simulation::new(e, pores, vec![m], c).unwrap(), c)
}

#[test]
fn continuing_from_parquet_state_is_bit_identical_to_not_stopping() {
    let (mut straight, _) = scene();
    straight.run(1_400);
    let (mut first, config) = scene();
    first.run(700);
    let groups = vec!["g"; first.elements.len()];
    let dir = std::env::temp_dir().join(format!("edem-continue-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut back = Vec::new();
    for t in snapshot_tables(&first.snapshot(), &groups) {
        let path = dir.join(format!("{}.parquet", t.name));
        write_parquet(&path, &t, &[]).unwrap();
        let batch = read_parquet(&path).unwrap();
        assert_eq!(
            batch.schema(),
            t.batch.schema(),
            "{} keeps its schema",
            t.name
        );
        back.push(Table::new(&t.name, batch));
    }
    std::fs::remove_dir_all(&dir).unwrap();
    let (snapshot, _) = snapshot_from(&back).unwrap();
    assert_eq!(snapshot, first.snapshot());
    let mut continued = Simulation::resume(snapshot, config).unwrap();
    continued.run(700);
    assert!(
        straight.pore_springs.intact_count() < straight.pore_springs.len(),
        "it cracked"
    );
    assert!(straight.neighbours.builds > 1, "it rebuilt its lists");
    assert_eq!(continued.step, straight.step);
    assert_eq!(continued.elements, straight.elements);
    assert_eq!(continued.pore_springs, straight.pore_springs);
    assert_eq!(continued.neighbours.contacts, straight.neighbours.contacts);
}

#[test]
fn continuing_a_granular_scene_keeps_contact_history_bit_identical() {
    let make = || {
        let mut m = material(1000.0, 1e8, 0.0);
        m.element_normal_damping = 2e5;
        m.element_shear_damping = 1e5;
        let e = random_discs(2_000, 90.0, 21, Motion::Free, &m);
        let mut c = SceneConfig::new(2e-5, 0.1);
        c.skin_max = 0.4; // the discs fly apart: the list's skin grows
        c.effects.gravity = true;
        c.allow_unstable_dt = true;
        (
            Simulation::new(e, PoreSpringSet::default(), vec![m], c).unwrap(),
            c,
        )
    };
    let (mut straight, _) = make();
    straight.run(600);
    let (mut first, config) = make();
    first.run(300);
    let groups = vec!["inner"; first.elements.len()];
    let tables = snapshot_tables(&first.snapshot(), &groups);
    let (snapshot, _) = snapshot_from(&tables).unwrap();
    assert!(
        snapshot.contacts.shear_force.iter().any(|&f| f != 0.0),
        "contacts carry history"
    );
    assert!(
        snapshot.skin.is_some_and(|s| s > 0.1),
        "the skin had grown: {:?}",
        snapshot.skin
    );
    let mut continued = Simulation::resume(snapshot, config).unwrap();
    continued.run(300);
    assert_eq!(continued.elements, straight.elements);
    assert_eq!(continued.neighbours.contacts, straight.neighbours.contacts);
    assert_eq!(continued.neighbours.skin, straight.neighbours.skin);
    assert_eq!(continued.neighbours.builds, straight.neighbours.builds);
}
