//! Kernel reference files (golden/kernel/*.yaml), in the style of LAMMPS's force-style tests:
//! one physics question each, a small system of 8-32 elements, its positions, velocities and
//! pair resultants after a few steps written with 17 significant digits and an epsilon. Every
//! file is checked on one thread, on two, and after a save and reload through the Parquet state
//! tables half-way; a guard fails if a file has no scene here or a scene no file.
//!
//! To rewrite the files on purpose: `EDEM_UPDATE_KERNEL_GOLDEN=1 cargo test --release --test it
//! kernel_golden`, then review the diff.

use std::path::{Path, PathBuf};

use crate::scenes::*;
use edem_pipe::kernel::*;
use edem_pipe::tables::state::{snapshot_from, snapshot_tables};
use edem_pipe::tables::{Table, read_parquet, write_parquet};

/// A scene: its question, the model, its configuration and how many steps.
struct Scene {
    question: &'static str,
    elements: ElementSet,
    pores: PoreSpringSet,
    materials: Vec<Material>,
    config: SceneConfig,
    steps: u64,
    epsilon: f64,
}

const SCENES: [&str; 8] = [
    "normal_contact",
    "friction_slip",
    "pore_tension_break",
    "pore_shear_break",
    "cracked_compression",
    "rotation",
    "neighbour_grid",
    "all_effects_off",
];

fn grid(
    rows: usize,
    columns: usize,
    spacing: f64,
    m: &Material,
    motion: impl Fn(usize, usize) -> Motion,
) -> ElementSet {
    let mut e = ElementSet::default();
    for r in 0..rows {
        for c in 0..columns {
            e.push(
                c as f64 * spacing,
                r as f64 * spacing,
                1.0,
                0,
                m,
                motion(r, c),
            );
        }
    }
    e
}

fn scene(name: &str) -> Scene {
    let dt = 1e-4;
    let m = material(1000.0, 1e8, 1e8);
    let all = Effects::default();
    match name {
        "normal_contact" => {
            // eight discs in a row, neighbours approaching at 2 m/s: normal springs only
            let mut e = grid(1, 8, 2.02, &m, |_, _| Motion::Free);
            for i in 0..8 {
                e.vx[i] = if i % 2 == 0 { 1.0 } else { -1.0 };
            }
            Scene {
                question: "normal element springs in total form: overlapping pairs push apart along the centre line (2.2.5)",
                elements: e,
                pores: PoreSpringSet::default(),
                materials: vec![m],
                config: config(dt, Integrator::Verlet, Effects::NONE),
                steps: 300,
                epsilon: 1e-12,
            }
        }
        "friction_slip" => {
            // four discs sliding at 2 m/s over a fixed row of eight, under gravity
            let mut mu = m;
            mu.friction = 0.3;
            let mut e = grid(1, 8, 2.0, &mu, |_, _| Motion::FIXED);
            for k in 0..4 {
                let i = e.push(2.0 + 2.0 * k as f64, 1.99, 1.0, 0, &mu, Motion::Free) as usize;
                e.vx[i] = 2.0;
            }
            let mut fx = all;
            fx.gravity = true;
            Scene {
                question: "tangential springs capped by Coulomb friction mu*f_n: sliding discs under gravity (2.2.9-2.2.11)",
                elements: e,
                pores: PoreSpringSet::default(),
                materials: vec![mu],
                config: config(dt, Integrator::Verlet, fx),
                steps: 400,
                epsilon: 1e-12,
            }
        }
        "pore_tension_break" => {
            // a 3 x 4 bonded grid, its right column pulled away until pore springs break
            let mut b = m;
            b.critical_strain = 1.01;
            let e = grid(3, 4, 2.0, &b, |_, c| match c {
                0 => Motion::FIXED,
                3 => Motion::Prescribed { vx: 2.0, vz: 0.0 },
                _ => Motion::Free,
            });
            let p = PoreSpringSet::bond(&e, &[b]);
            Scene {
                question: "an intact pore spring cracks in tension at R >= beta*L (2.4.4), the cause recorded",
                elements: e,
                pores: p,
                materials: vec![b],
                config: config(dt, Integrator::Verlet, all),
                steps: 600,
                epsilon: 1e-11,
            }
        }
        "pore_shear_break" => {
            // a 3 x 4 bonded grid, its top row moved sideways until pore springs break in shear
            let mut b = m;
            b.cohesion = 2e5;
            b.friction = 0.5;
            b.critical_strain = 1.5;
            let e = grid(3, 4, 1.98, &b, |r, _| match r {
                0 => Motion::FIXED,
                2 => Motion::Prescribed { vx: 0.5, vz: 0.0 },
                _ => Motion::Free,
            });
            let p = PoreSpringSet::bond(&e, &[b]);
            Scene {
                question: "an intact pore spring cracks in shear at |f_ps| > C + mu*f_pn (2.4.5, 2.5.6, 2.5.7)",
                elements: e,
                pores: p,
                materials: vec![b],
                config: config(dt, Integrator::Verlet, all),
                steps: 500,
                epsilon: 1e-11,
            }
        }
        "cracked_compression" => {
            // four bonded pairs, cracked at the start, pushed together: compression, no tension
            let mut e = ElementSet::default();
            for k in 0..4 {
                let z = 3.0 * k as f64;
                e.push(0.0, z, 1.0, 0, &m, Motion::Free);
                e.push(2.05, z, 1.0, 0, &m, Motion::Free);
                let i = e.len() - 2;
                e.vx[i] = 0.5 + 0.25 * k as f64;
                e.vx[i + 1] = -0.5;
            }
            let mut p = PoreSpringSet::bond(&e, &[m]);
            for k in 0..p.len() {
                p.crack(k, BreakCause::Incited, 0);
            }
            Scene {
                question: "a cracked pore spring carries compression while R < L and never tension (2.4.2)",
                elements: e,
                pores: p,
                materials: vec![m],
                config: config(dt, Integrator::Verlet, pore_springs_only()),
                steps: 600,
                epsilon: 1e-12,
            }
        }
        "rotation" => {
            // a 3 x 3 grid of touching discs, spun at different rates: friction and rolling
            let mut e = grid(3, 3, 1.99, &m, |_, _| Motion::Free);
            for i in 0..9 {
                e.omega[i] = (i as f64 - 4.0) * 0.5;
            }
            Scene {
                question: "rotation enters the tangential increments and is integrated (2.2.4b, 2.3.1c, 2.5.3)",
                elements: e,
                pores: PoreSpringSet::default(),
                materials: vec![m],
                config: config(dt, Integrator::Verlet, all),
                steps: 400,
                epsilon: 1e-11,
            }
        }
        "neighbour_grid" => {
            // 32 random discs falling together: the cell list must find every touching pair
            let mut e = random_discs(32, 14.0, 5, Motion::Free, &m);
            for i in 0..e.len() {
                e.vx[i] = -(e.x[i] - 7.0);
                e.vz[i] = -(e.z[i] - 7.0);
            }
            Scene {
                question: "the sorted cell list finds the same contacts as a brute-force search",
                elements: e,
                pores: PoreSpringSet::default(),
                materials: vec![m],
                config: config(dt, Integrator::Verlet, all),
                steps: 500,
                epsilon: 1e-10,
            }
        }
        "all_effects_off" => {
            // a bonded, damped, gravity-laden scene with every effect off: normal springs only
            let mut b = m;
            b.element_normal_damping = 1e4;
            b.pore_normal_damping = 1e4;
            let mut e = grid(2, 4, 1.99, &b, |_, _| Motion::Free);
            e.vx[0] = 1.0;
            e.vz[7] = -1.0;
            let p = PoreSpringSet::bond(&e, &[b]);
            Scene {
                question: "with every effect off only the normal element springs act, pore springs and dashpots unread",
                elements: e,
                pores: p,
                materials: vec![b],
                config: config(dt, Integrator::Verlet, Effects::NONE),
                steps: 300,
                epsilon: 1e-12,
            }
        }
        other => panic!("no scene '{other}'"),
    }
}

/// x, z, phi, vx, vz, omega, fx, fz, m of every element.
fn state(sim: &Simulation) -> Vec<[f64; 9]> {
    let e = &sim.elements;
    (0..e.len())
        .map(|i| {
            let f = sim.force[i];
            [
                e.x[i], e.z[i], e.phi[i], e.vx[i], e.vz[i], e.omega[i], f[0], f[1], f[2],
            ]
        })
        .collect()
}

fn build(s: &Scene) -> Simulation {
    Simulation::new(
        s.elements.clone(),
        s.pores.clone(),
        s.materials.clone(),
        s.config,
    )
    .unwrap()
}

fn brute_force_matches_the_list(sim: &Simulation) {
    let e = &sim.elements;
    let listed: std::collections::BTreeSet<(u32, u32)> = sim
        .neighbours
        .contacts
        .i
        .iter()
        .zip(&sim.neighbours.contacts.j)
        .map(|(&i, &j)| (i, j))
        .collect();
    for i in 0..e.len() {
        for j in i + 1..e.len() {
            let d = (e.x[j] - e.x[i]).hypot(e.z[j] - e.z[i]);
            if d < e.radius[i] + e.radius[j] {
                assert!(
                    listed.contains(&(i as u32, j as u32)),
                    "pair ({i}, {j}) touches but is not listed"
                );
            }
        }
    }
}

/// Runs a scene on `threads` threads, optionally through a save and reload half-way.
fn run(name: &str, threads: usize, reload: bool) -> (Vec<[f64; 9]>, usize) {
    let s = scene(name);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut sim = build(&s);
        let half = s.steps / 2;
        for _ in 0..half {
            sim.step();
            if name == "neighbour_grid" {
                brute_force_matches_the_list(&sim);
            }
        }
        if reload {
            let dir = std::env::temp_dir()
                .join(format!("edem-kernel-golden-{name}-{}", std::process::id()));
            std::fs::create_dir_all(&dir).unwrap();
            let groups = vec!["g"; sim.elements.len()];
            let tables: Vec<Table> = snapshot_tables(&sim.snapshot(), &groups)
                .into_iter()
                .map(|t| {
                    let path = dir.join(format!("{}.parquet", t.name));
                    write_parquet(&path, &t, &[]).unwrap();
                    Table::new(&t.name, read_parquet(&path).unwrap())
                })
                .collect();
            let _ = std::fs::remove_dir_all(&dir);
            let (snapshot, _) = snapshot_from(&tables).unwrap();
            sim = Simulation::resume(snapshot, s.config).unwrap();
        }
        for _ in half..s.steps {
            sim.step();
        }
        let cracked = sim.pore_springs.len() - sim.pore_springs.intact_count();
        (state(&sim), cracked)
    })
}

fn path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("golden/kernel/{name}.yaml"))
}

fn write(name: &str, values: &[[f64; 9]], cracked: usize) {
    let s = scene(name);
    let mut text = format!(
        "# Kernel reference: {}\n# Rewritten by EDEM_UPDATE_KERNEL_GOLDEN=1 cargo test --release --test it kernel_golden.\n\
         scene: {name}\nsteps: {}\ndt: {:e}\nepsilon: {:e}\ncracked_pore_springs: {cracked}\n\
         columns: [x, z, phi, vx, vz, omega, fx, fz, m]\nelements:\n",
        s.question, s.steps, s.config.dt, s.epsilon
    );
    for row in values {
        let cells: Vec<String> = row.iter().map(|v| format!("{v:.16e}")).collect();
        text.push_str(&format!("  - [{}]\n", cells.join(", ")));
    }
    std::fs::create_dir_all(path(name).parent().unwrap()).unwrap();
    std::fs::write(path(name), text).unwrap();
}

#[derive(serde::Deserialize)]
struct Reference {
    scene: String,
    steps: u64,
    epsilon: f64,
    cracked_pore_springs: usize,
    elements: Vec<[f64; 9]>,
}

fn read(name: &str) -> Reference {
    let text = std::fs::read_to_string(path(name)).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (write it with EDEM_UPDATE_KERNEL_GOLDEN=1)",
            path(name).display()
        )
    });
    serde_yaml::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path(name).display()))
}

/// Compares decoded values: |now - golden| <= epsilon*max(|golden|, 1e-3*column scale).
fn compare(name: &str, how: &str, now: &[[f64; 9]], cracked: usize, r: &Reference) {
    assert_eq!(now.len(), r.elements.len(), "{name} ({how}): element count");
    assert_eq!(
        cracked, r.cracked_pore_springs,
        "{name} ({how}): cracked pore springs"
    );
    for c in 0..9 {
        let scale = r
            .elements
            .iter()
            .map(|row| row[c].abs())
            .fold(0.0, f64::max);
        for (i, (a, b)) in now.iter().zip(&r.elements).enumerate() {
            let tol = r.epsilon * b[c].abs().max(1e-3 * scale).max(1e-300);
            assert!(
                (a[c] - b[c]).abs() <= tol,
                "{name} ({how}): element {i} column {c}: {} against {} (tolerance {tol:e})",
                a[c],
                b[c]
            );
        }
    }
}

#[test]
fn every_kernel_reference_holds_serially_on_two_threads_and_after_a_reload() {
    let update = std::env::var_os("EDEM_UPDATE_KERNEL_GOLDEN").is_some();
    for name in SCENES {
        let (serial, cracked) = run(name, 1, false);
        if update {
            write(name, &serial, cracked);
        }
        let r = read(name);
        assert_eq!(r.scene, name);
        assert_eq!(r.steps, scene(name).steps, "{name}: steps");
        compare(name, "1 thread", &serial, cracked, &r);
        let (two, c2) = run(name, 2, false);
        compare(name, "2 threads", &two, c2, &r);
        let (reloaded, c3) = run(name, 1, true);
        compare(name, "saved and reloaded", &reloaded, c3, &r);
    }
}

#[test]
fn every_file_in_golden_kernel_is_checked_and_every_scene_has_a_file() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("golden/kernel");
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    let mut expected: Vec<String> = SCENES.iter().map(|s| format!("{s}.yaml")).collect();
    expected.sort();
    assert_eq!(
        files, expected,
        "golden/kernel/ and the scenes of this test differ"
    );
}

#[test]
fn the_scenes_ask_what_they_say() {
    // the break scenes break, the others do not, and every scene has 8-32 elements
    for name in SCENES {
        let s = scene(name);
        assert!(
            (8..=32).contains(&s.elements.len()),
            "{name}: {} elements",
            s.elements.len()
        );
        let r = read(name);
        let breaks = name.ends_with("_break");
        assert_eq!(
            r.cracked_pore_springs > 0,
            breaks || name == "cracked_compression",
            "{name}"
        );
    }
    // and they break by the cause they are about
    for (name, cause) in [
        ("pore_tension_break", BreakCause::Tension),
        ("pore_shear_break", BreakCause::Shear),
    ] {
        let s = scene(name);
        let mut sim = build(&s);
        sim.run(s.steps);
        let events = sim.take_break_events();
        assert!(
            !events.is_empty() && events.iter().all(|e| e.cause == cause),
            "{name}: {events:?}"
        );
    }
    // a cracked spring never pulls: the pairs only ever pushed apart or not at all
    let (rows, _) = run("cracked_compression", 1, false);
    for pair in rows.chunks(2) {
        assert!(pair[0][6] <= 0.0 && pair[1][6] >= 0.0, "{pair:?}");
    }
}

#[test]
fn a_five_percent_stiffer_contact_fails_its_reference() {
    let mut s = scene("normal_contact");
    s.materials[0].element_normal_stiffness *= 1.05;
    let mut sim = build(&s);
    sim.run(s.steps);
    let now = state(&sim);
    let r = read("normal_contact");
    let failed = std::panic::catch_unwind(|| compare("normal_contact", "stiffer", &now, 0, &r));
    assert!(
        failed.is_err(),
        "k_en x 1.05 passed the normal-contact reference"
    );
}
