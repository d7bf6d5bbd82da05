//! Hard cases: each either runs correctly (bounded energy, no NaN, within a stated tolerance of
//! an analytic answer) or is refused or stopped by a guard with the right diagnosis. The 1e6-step
//! cases are `#[ignore]`d; each has a reduced counterpart that runs in CI
//! (`cargo test --release -- --ignored` runs them).

use crate::scenes::*;
use edem_pipe::kernel::*;

const MASS: f64 = 1000.0;
const K: f64 = 1e8;

/// A small Table 6.1 lattice (rows x columns) bonded, bottom row fixed, top row driven.
fn lattice(
    rows: usize,
    columns: usize,
    m: Material,
    top_speed: f64,
) -> (ElementSet, PoreSpringSet) {
    spaced_lattice(rows, columns, 5.0, m, top_speed)
}

/// The same at a centre spacing of `spacing` m (5 m: touching neighbours).
fn spaced_lattice(
    rows: usize,
    columns: usize,
    spacing: f64,
    m: Material,
    top_speed: f64,
) -> (ElementSet, PoreSpringSet) {
    let supports = LatticeSupports {
        bottom_row: true,
        top_row: true,
        end_columns: false,
    };
    let mut l = square_lattice(rows, columns, 2.5, spacing, supports, 0, &m);
    for &t in &l.top {
        l.elements.set_velocity(t as usize, top_speed, 0.0);
    }
    let pores = PoreSpringSet::bond(&l.elements, &[m]);
    (l.elements, pores)
}

fn undamped_table_6_1() -> Material {
    let mut m = Material::paper_table_6_1();
    m.element_normal_damping = 0.0;
    m.element_shear_damping = 0.0;
    m
}

/// The largest stable dt of a scene, from a probe simulation.
fn bound(e: &ElementSet, p: &PoreSpringSet, m: &[Material], c: SceneConfig) -> StabilityBound {
    let mut probe = c;
    probe.dt = 1e-9;
    Simulation::new(e.clone(), p.clone(), m.to_vec(), probe)
        .unwrap()
        .stability()
}

/// Runs `steps` with the default guards; returns the worst relative balance error.
fn run_guarded(sim: &mut Simulation, steps: u64) -> Result<f64, GuardTrip> {
    run_with(sim, steps, GuardLimits::default()).map(|(worst, _)| worst)
}

/// Runs `steps` with these guards; returns the worst relative balance error and the largest
/// stored energy over the initial one.
fn run_with(
    sim: &mut Simulation,
    steps: u64,
    limits: GuardLimits,
) -> Result<(f64, f64), GuardTrip> {
    let mut guard = Guard::new(limits);
    guard.check(sim)?;
    let (mut worst, mut peak) = (0.0f64, 0.0f64);
    for _ in 0..steps {
        sim.step();
        guard.after_step(sim)?;
        if let Some(l) = sim.energy() {
            worst = worst.max(l.relative_balance_error().abs());
            peak = peak.max(l.stored() / l.initial);
        }
    }
    guard.check(sim)?;
    Ok((worst, peak))
}

/// An undamped, frictionless Table 6.1 lattice with rough initial velocities at `fraction`
/// of its stability bound, at centre spacing `spacing`: its worst balance error and the peak of
/// its stored energy over the start, or the guard that stopped it.
fn lattice_at(
    fraction: f64,
    spacing: f64,
    steps: u64,
    rows: usize,
    columns: usize,
) -> Result<(f64, f64), GuardTrip> {
    let m = undamped_table_6_1();
    let (mut e, p) = spaced_lattice(rows, columns, spacing, m, 0.0);
    for i in 0..e.len() {
        if !e.motion[i].is_support() {
            e.vx[i] = 1e-3 * ((i * 7919) % 13) as f64 - 6e-3;
            e.vz[i] = 1e-3 * ((i * 104_729) % 11) as f64 - 5e-3;
        }
    }
    let mut c = SceneConfig::new(1.0, 0.25);
    c.effects.contact_dashpots = false;
    c.effects.pore_dashpots = false;
    c.effects.friction = false; // nothing dissipates
    c.energy_ledger = true;
    c.dt = fraction * bound(&e, &p, &[m], c).limit();
    let mut sim = Simulation::new(e, p, vec![m], c).unwrap();
    let r = run_with(&mut sim, steps, GuardLimits::default());
    if let Ok((worst, peak)) = r {
        eprintln!(
            "lattice at {fraction} of the bound, spacing {spacing} m, {steps} steps: peak \
             {peak:.4}x, worst balance error {worst:.3e}"
        );
        assert_eq!(sim.pore_springs.intact_count(), sim.pore_springs.len());
    }
    r
}

fn verlet_at_0_9_of_the_bound(steps: u64, rows: usize, columns: usize) {
    // Neighbours 5 cm apart: bonded, never touching, so the model is linear but for its
    // geometry (the pair directions turn by u/L ~ 1e-5 m / 5 m), and leapfrog keeps its energy
    // at any dt below the bound to that order; 1e-4 leaves a factor 50.
    let (worst, peak) = lattice_at(0.9, 5.05, steps, rows, columns).expect("no guard trips");
    assert!(
        worst < 1e-4 && peak < 1.0 + 1e-4,
        "peak {peak}, balance error {worst:e}"
    );
}

#[test]
fn verlet_at_0_9_of_the_bound_keeps_its_energy_for_1e5_steps() {
    verlet_at_0_9_of_the_bound(100_000, 5, 20);
}

#[test]
#[ignore = "1e6 steps of the 1,500-element lattice: about a minute; run with --ignored"]
fn verlet_at_0_9_of_the_bound_keeps_its_energy_for_1e6_steps() {
    verlet_at_0_9_of_the_bound(1_000_000, 5, 300);
}

#[test]
fn touching_neighbours_need_a_smaller_dt_and_the_energy_guard_says_so() {
    // Touching neighbours part and touch within a step: the contact spring switches on and
    // off, a non-linearity the linear bound does not see. Measured on this lattice (1e5
    // steps): the energy peaks at 5,900x the start at 0.9 of the bound, 1.47x at 0.5 and
    // 1.023x at 0.3. The energy guard stops the 0.9 run and names 30% of the bound.
    let trip = lattice_at(0.9, 5.0, 100_000, 5, 20).expect_err("the energy guard stops it");
    assert_eq!(trip.quantity, "energy balance", "{trip}");
    assert!(
        trip.diagnosis.contains("contacts that open and close"),
        "{trip}"
    );
    assert!(trip.diagnosis.contains("(30% of the bound)"), "{trip}");
    let (worst, peak) = lattice_at(0.3, 5.0, 100_000, 5, 20).expect("at 0.3 of the bound it runs");
    assert!(
        peak < 1.05 && worst < 0.05,
        "peak {peak}, balance error {worst:e}"
    );
}

/// A free disc bonded to a fixed one (pore spring only) oscillating along x at omega*dt = h.
fn oscillator(integrator: Integrator, h: f64, damping_ratio: f64) -> Simulation {
    let mut m = material(MASS, K, K);
    m.pore_normal_damping = 2.0 * damping_ratio * (MASS * K).sqrt();
    let mut e = two_discs(0.0, 2.1, Motion::FIXED, Motion::Free, &m);
    e.set_velocity(1, 0.01, 0.0);
    let p = PoreSpringSet::bond(&e, &[m]);
    let effects = Effects {
        pore_dashpots: damping_ratio > 0.0,
        ..pore_springs_only()
    };
    let mut c = config(h / (K / MASS).sqrt(), integrator, effects);
    c.allow_unstable_dt = true;
    Simulation::new(e, p, vec![m], c).unwrap()
}

/// Spectral radius of the paper scheme's step map on x'' = -x - 2 xi x' (omega = 1), by power
/// iteration on the map written out independently of the kernel (2.3.3-2.3.5, the dashpot on
/// the last step's increment).
fn paper_spectral_radius(h: f64, xi: f64) -> f64 {
    let step = |s: [f64; 3]| {
        let [x, v, dx] = s;
        let a = -x - 2.0 * xi * dx / h;
        let v_new = v + a * h;
        let dx_new = 0.5 * (v + v_new) * h;
        [x + dx_new, v_new, dx_new]
    };
    let norm = |s: [f64; 3]| (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
    let mut s = [1.0, 0.3, 0.1];
    let n = 20_000;
    let mut log_growth = 0.0;
    for k in 0..n {
        s = step(s);
        let g = norm(s);
        if k >= n / 2 {
            log_growth += g.ln();
        }
        s = [s[0] / g, s[1] / g, s[2] / g];
    }
    (log_growth / (n / 2) as f64).exp()
}

/// Measured per-step factor of the oscillation amplitude: the energy averaged over one period
/// early and one period late (the average removes the scheme's wobble within a period).
fn measured_growth(sim: &mut Simulation, steps: u64, period: u64) -> f64 {
    let energy = |s: &Simulation| {
        let u = s.elements.x[1] - 2.1;
        0.5 * K * u * u + 0.5 * MASS * s.elements.vx[1].powi(2)
    };
    let mean = |sim: &mut Simulation| {
        (0..period)
            .map(|_| {
                sim.step();
                energy(sim)
            })
            .sum::<f64>()
            / period as f64
    };
    let early = mean(sim);
    sim.run(steps - 2 * period);
    let late = mean(sim);
    (late / early).powf(0.5 / (steps - period) as f64)
}

#[test]
fn paper_integrator_grows_or_decays_as_its_amplification_factor_predicts() {
    // Undamped: sqrt(1 + h^2/2) per step (integrators.rs). Damped: the spectral radius of its
    // 3x3 step map. Both measured over whole periods so the phase drops out.
    for (h, xi) in [(0.05, 0.0), (0.1, 0.0), (0.05, 0.05), (0.1, 0.2)] {
        let mut sim = oscillator(Integrator::Paper, h, xi);
        let period = (2.0 * std::f64::consts::PI / h).round() as u64;
        let predicted = if xi == 0.0 {
            (1.0 + 0.5 * h * h).sqrt()
        } else {
            paper_spectral_radius(h, xi)
        };
        // At most 40 periods, and no more than the energy falling by e^-20 (below that the
        // 30-um oscillation drowns in the rounding of a position near 2.1 m).
        let steps = (40 * period).min((10.0 / predicted.ln().abs()) as u64 + 2 * period);
        let measured = measured_growth(&mut sim, steps, period);
        eprintln!("paper h {h} xi {xi}: per step {measured:.8} predicted {predicted:.8}");
        assert!(
            (measured.ln() / predicted.ln() - 1.0).abs() < 0.02,
            "h {h} xi {xi}: {measured} vs {predicted}"
        );
    }
}

#[test]
fn the_guards_stop_the_undamped_paper_integrator_when_it_runs_away() {
    // With the ledger: 0.5% more energy every step, so the balance is 10% off long before the
    // first check, which stops it.
    let mut sim = oscillator(Integrator::Paper, 0.1, 0.0);
    sim.set_energy_ledger(true);
    let trip = run_guarded(&mut sim, 50_000).expect_err("it runs away");
    assert_eq!((trip.quantity.as_str(), trip.step), ("energy balance", 256));
    assert!(
        trip.diagnosis.contains("'paper' integrator gains energy"),
        "{trip}"
    );
    // Without it, in a lattice of many modes: the kinetic energy's peak grows window after
    // window (its stiffest modes gain (omega dt)^2/2 per step).
    let m = undamped_table_6_1();
    let (mut e, p) = spaced_lattice(5, 20, 5.05, m, 0.0);
    for i in 0..e.len() {
        if !e.motion[i].is_support() {
            e.vx[i] = 1e-6 * ((i * 7919) % 13) as f64;
        }
    }
    let mut c = SceneConfig::new(1.0, 0.25);
    c.integrator = Integrator::Paper;
    c.effects.contact_dashpots = false;
    c.effects.pore_dashpots = false;
    c.effects.friction = false;
    c.dt = 0.06 * bound(&e, &p, &[m], c).limit();
    let mut sim = Simulation::new(e, p, vec![m], c).unwrap();
    let trip = run_guarded(&mut sim, 50_000).expect_err("it runs away");
    eprintln!("{trip}");
    assert_eq!(trip.quantity, "kinetic energy growth", "{trip}");
    assert!(
        trip.diagnosis.contains("'paper' integrator gains energy"),
        "{trip}"
    );
    // The same scenes with leapfrog run the whole way.
    let mut sim = oscillator(Integrator::Verlet, 0.1, 0.0);
    sim.set_energy_ledger(true);
    run_guarded(&mut sim, 50_000).expect("leapfrog is stable at h = 0.1");
}

#[test]
fn dt_ten_percent_above_the_bound_is_refused_and_with_an_override_stopped_by_a_guard() {
    // The lattice: refused at start.
    let m = Material::paper_table_6_1();
    let (e, p) = lattice(5, 30, m, 0.0);
    let c = SceneConfig::new(1.0, 0.25);
    let mut over = c;
    over.dt = 1.1 * bound(&e, &p, &[m], c).limit();
    let refused = Simulation::new(e, p, vec![m], over).unwrap_err();
    assert!(
        matches!(refused, KernelError::UnstableTimeStep(_)),
        "{refused}"
    );
    // A pair, where the bound is exact (2/omega): 10% above it with the override, the
    // oscillation grows by 2.4x per step and a guard stops it at its first check.
    let mut m = material(MASS, 1.0, K); // no contact stiffness to speak of: omega^2 = k_pn/m
    m.pore_shear_stiffness = 0.0;
    let mut e = two_discs(0.0, 2.1, Motion::FIXED, Motion::Free, &m);
    e.set_velocity(1, 0.01, 0.0);
    let p = PoreSpringSet::bond(&e, &[m]);
    let mut c = config(1.0, Integrator::Verlet, pore_springs_only());
    let b = bound(&e, &p, &[m], c);
    let limit = b.limit(); // here the paper's rule D_min/V, below the leapfrog bound
    assert!(
        (b.dt_max * (K / MASS).sqrt() / 2.0 - 1.0).abs() < 1e-6,
        "exact bound"
    );
    c.dt = 1.1 * b.dt_max;
    c.allow_unstable_dt = true;
    let mut sim = Simulation::new(e, p, vec![m], c).unwrap();
    let trip = run_guarded(&mut sim, 100_000).expect_err("the guard stops it");
    eprintln!("{trip}");
    assert_eq!(trip.step, 256, "at the first check");
    assert!(
        trip.diagnosis.contains("above the stability bound"),
        "{trip}"
    );
    assert!(
        trip.diagnosis.contains(&format!("use dt <= {limit:.4e} s")),
        "names the stable dt: {trip}"
    );
}

#[test]
fn two_divisions_whose_stiffnesses_differ_by_1e4_stay_stable_at_the_stiff_bound() {
    let soft = Material::paper_table_6_1();
    let mut stiff = soft;
    for k in [
        &mut stiff.element_normal_stiffness,
        &mut stiff.element_shear_stiffness,
        &mut stiff.pore_normal_stiffness,
        &mut stiff.pore_shear_stiffness,
    ] {
        *k *= 1e4;
    }
    let (mut e, _) = lattice(5, 40, soft, 0.05);
    for i in 0..e.len() {
        if e.x[i] > 100.0 {
            e.division[i] = 1;
        }
    }
    let p = PoreSpringSet::bond(&e, &[soft, stiff]);
    let mut c = SceneConfig::new(1.0, 0.25);
    c.energy_ledger = true;
    let b = bound(&e, &p, &[soft, stiff], c);
    assert_eq!(b.division, 1, "the stiff division sets the bound");
    c.dt = 0.9 * b.limit();
    let mut sim = Simulation::new(e, p, vec![soft, stiff], c).unwrap();
    let worst = run_guarded(&mut sim, 40_000).expect("stable");
    let l = sim.energy().unwrap();
    eprintln!(
        "stiffness contrast 1e4: worst balance error {worst:.3e}, work in {:.4e} J",
        l.flows.work_in()
    );
    assert!(l.flows.work_in() > 0.0 && l.stored() > 0.0);
    assert!(worst < 0.01, "balance error {worst:e}");
}

#[test]
fn radii_that_differ_by_20_to_1_in_one_packing_find_every_contact_and_settle() {
    // A disc of radius 5 m ringed by 60 discs of radius 0.25 m, all pressed in by 1%: the grid
    // (cells sized by the largest radius) must find every contact the brute force finds.
    let mut m = material(MASS, K, 0.0);
    m.element_normal_damping = 2.0 * 0.3 * (MASS * K).sqrt();
    let mut e = ElementSet::default();
    e.push(0.0, 0.0, 5.0, 0, &m, Motion::Free);
    let ring = 5.0 + 0.25 - 0.01 * 0.25;
    for k in 0..60 {
        let a = 2.0 * std::f64::consts::PI * k as f64 / 60.0;
        e.push(ring * a.cos(), ring * a.sin(), 0.25, 0, &m, Motion::FIXED);
    }
    let mut c = config(
        1.0,
        Integrator::Verlet,
        Effects {
            contact_dashpots: true,
            ..Effects::NONE
        },
    );
    c.energy_ledger = true;
    c.skin = 0.025;
    c.dt = 0.5 * bound(&e, &PoreSpringSet::default(), &[m], c).limit();
    e.vx[0] = 0.1;
    let mut sim = Simulation::new(e, PoreSpringSet::default(), vec![m], c).unwrap();
    let brute: Vec<(u32, u32)> = (0..sim.elements.len() as u32)
        .flat_map(|i| (i + 1..sim.elements.len() as u32).map(move |j| (i, j)))
        .filter(|&(i, j)| {
            let el = &sim.elements;
            let (a, b) = (i as usize, j as usize);
            (el.x[b] - el.x[a]).hypot(el.z[b] - el.z[a]) < el.radius[a] + el.radius[b] + c.skin
        })
        .collect();
    let grid: Vec<(u32, u32)> = sim
        .neighbours
        .contacts
        .i
        .iter()
        .copied()
        .zip(sim.neighbours.contacts.j.iter().copied())
        .collect();
    assert_eq!(grid, brute);
    let worst = run_guarded(&mut sim, 20_000).expect("stable");
    assert!(
        sim.elements.vx[0].abs() < 1e-6,
        "settled: {}",
        sim.elements.vx[0]
    );
    assert!(worst < 0.01, "balance error {worst:e}");
}

#[test]
fn initial_overlaps_of_30_percent_are_refused_with_a_clear_message() {
    let m = material(MASS, K, 0.0);
    let e = two_discs(0.0, 2.0 - 0.3, Motion::Free, Motion::Free, &m);
    let sim = Simulation::new(
        e,
        PoreSpringSet::default(),
        vec![m],
        config(1e-5, Integrator::Verlet, Effects::NONE),
    )
    .unwrap();
    let trip = Guard::new(GuardLimits::default())
        .check(&sim)
        .expect_err("refused");
    assert_eq!(
        (trip.quantity.as_str(), trip.elements.as_slice()),
        ("overlap", &[0u32, 1][..])
    );
    assert!(
        trip.diagnosis
            .contains("overlap by 30.0% of the smaller radius"),
        "{trip}"
    );
    assert!(
        trip.diagnosis.contains("initial placement overlaps"),
        "{trip}"
    );
}

#[test]
fn every_pore_spring_broken_at_once_collapses_granularly_and_stays_finite() {
    // A lattice stretched by 1% with beta = 1.005: every pore spring cracks in the first step;
    // then gravity collapses the unbonded discs onto the bottom row.
    let mut m = Material::paper_table_6_1();
    m.critical_strain = 1.005;
    let (mut e, p) = lattice(5, 40, m, 0.0);
    for i in 0..e.len() {
        e.x[i] *= 1.01;
        e.z[i] *= 1.01;
    }
    let mut c = SceneConfig::new(5e-5, 0.25);
    c.effects.gravity = true;
    c.energy_ledger = true;
    let mut sim = Simulation::new(e, p, vec![m], c).unwrap();
    let first = sim.step();
    assert_eq!(first.breaks as usize, sim.pore_springs.len(), "all at once");
    let worst = run_guarded(&mut sim, 20_000).expect("a finite collapse");
    let l = sim.energy().unwrap();
    eprintln!(
        "collapse: gravity work {:.4e} J, stored {:.4e}, dissipated {:.4e}, worst balance {worst:.3e}",
        l.flows.gravity_work,
        l.stored(),
        l.flows.dissipated()
    );
    assert!(l.flows.gravity_work > 0.0, "the discs fell");
    assert!(worst < 0.01, "balance error {worst:e}");
}

#[test]
fn an_element_ejected_at_high_speed_is_stopped_by_the_guard_or_reported_without_harm() {
    let m = Material::paper_table_6_1();
    let (mut e, p) = lattice(5, 20, m, 0.0);
    // the left end of the middle row, shot outwards: 0.5 m per step at dt 5e-5, 20% of its
    // radius
    let shot = 2 * 20;
    e.vx[shot] = -1e4;
    let c = SceneConfig::new(5e-5, 0.25);
    let mut sim = Simulation::new(e.clone(), p.clone(), vec![m], c).unwrap();
    let trip = run_guarded(&mut sim, 1_000).expect_err("the default guard stops it");
    assert_eq!(trip.quantity, "step displacement");
    assert_eq!(trip.elements, vec![shot as u32]);
    assert!(trip.diagnosis.contains("ejected at high speed"), "{trip}");
    // With the step guard off the run goes on: no panic, the contact list stays bounded, and
    // the element is reported outside the domain.
    let mut sim = Simulation::new(e, p, vec![m], c).unwrap();
    let mut guard = Guard::new(GuardLimits {
        step_fraction: f64::INFINITY,
        ..GuardLimits::default()
    });
    guard.check(&sim).unwrap();
    let contacts = sim.neighbours.contacts.len();
    for _ in 0..5_000 {
        sim.step();
        guard.after_step(&sim).unwrap();
    }
    guard.check(&sim).unwrap();
    assert!(sim.neighbours.contacts.len() <= contacts + 8);
    assert_eq!(guard.outside(), &[shot as u32]);
    assert!(sim.elements.x[shot] < -2_000.0);
}

#[test]
fn two_elements_at_the_same_centre_push_apart_without_a_division_by_zero() {
    let m = material(MASS, K, K);
    for bonded in [false, true] {
        let e = two_discs(0.0, 0.0, Motion::Free, Motion::Free, &m);
        let p = if bonded {
            PoreSpringSet::bond(&e, &[m])
        } else {
            PoreSpringSet::default()
        };
        assert_eq!(p.len(), bonded as usize);
        let mut c = config(1e-5, Integrator::Verlet, pore_springs_only());
        c.allow_unstable_dt = true;
        let mut sim = Simulation::new(e, p, vec![m], c).unwrap();
        sim.run(10);
        let el = &sim.elements;
        assert!(
            el.x.iter()
                .chain(&el.z)
                .chain(&el.vx)
                .all(|v| v.is_finite())
        );
        assert!(el.x[1] > el.x[0], "pushed apart along +x: {:?}", el.x);
        assert_eq!(el.z, vec![0.0, 0.0]);
    }
}

fn normal_force_stays_total(steps: u64) {
    // A free disc between two fixed ones, overlapping both, oscillating undamped: after every
    // one of `steps` steps its force is k_en times its overlaps, to 1e-9 relative. The kernel
    // uses the total form (contact_law.rs); the paper's increments (2.2.5a, 2.2.6a) would drift.
    let m = material(MASS, K, 0.0);
    let mut e = ElementSet::default();
    e.push(0.0, 0.0, 1.0, 0, &m, Motion::FIXED);
    e.push(1.99, 0.0, 1.0, 0, &m, Motion::Free);
    e.push(3.97, 0.0, 1.0, 0, &m, Motion::FIXED);
    let mut sim = Simulation::new(
        e,
        PoreSpringSet::default(),
        vec![m],
        config(1e-5, Integrator::Verlet, Effects::NONE),
    )
    .unwrap();
    let mut worst = 0.0f64;
    for n in 0..steps {
        let x = sim.elements.x[1];
        sim.step();
        let expected = K * (2.0 - x).max(0.0) - K * (2.0 - (3.97 - x)).max(0.0);
        let got = sim.force[1][0];
        if n % 997 == 0 || n + 1 == steps {
            worst = worst.max((got - expected).abs() / K / 0.02);
        }
    }
    eprintln!("total-form normal force after {steps} steps: worst relative error {worst:.3e}");
    assert!(worst < 1e-9, "{worst:e}");
}

#[test]
fn normal_forces_equal_k_times_overlap_after_1e4_steps() {
    normal_force_stays_total(10_000);
}

#[test]
#[ignore = "1e6 steps; run with --ignored"]
fn normal_forces_equal_k_times_overlap_after_1e6_steps() {
    normal_force_stays_total(1_000_000);
}

#[test]
fn many_pore_springs_cracking_in_one_step_crack_the_same_set_on_any_thread_count() {
    // 120 x 120 discs (about 28,000 pore springs, so 2 and 4 threads split the pass) stretched
    // by 1%, with strain factors that let about half of them crack in the first step.
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut m = Material::paper_table_6_1();
            m.critical_strain = 1.01;
            let supports = LatticeSupports {
                bottom_row: false,
                top_row: false,
                end_columns: false,
            };
            let mut l = square_lattice(120, 120, 2.5, 5.0, supports, 0, &m);
            let mut p = PoreSpringSet::bond(&l.elements, &[m]);
            let mut u = Uniform::new(11);
            for k in 0..p.len() {
                let strain = 0.5 + u.next(); // cracks at (1 + strain*0.01) L: below 1.01 L half the time
                p.set_strength(
                    k,
                    StrengthScale {
                        cohesion: 1.0,
                        friction: 1.0,
                        strain,
                    },
                );
            }
            let e = &mut l.elements;
            for i in 0..e.len() {
                e.x[i] *= 1.01;
                e.z[i] *= 1.01;
            }
            let total = p.len();
            let mut sim =
                Simulation::new(l.elements, p, vec![m], SceneConfig::new(5e-5, 0.25)).unwrap();
            let report = sim.step();
            (report.breaks, sim.take_break_events(), total)
        })
    };
    let (n1, e1, total) = run(1);
    assert!(total > 3 * 8192, "enough pore springs to split: {total}");
    assert!(
        (n1 as usize) > total / 3 && (n1 as usize) < 2 * total / 3,
        "{n1} of {total} cracked"
    );
    assert_eq!(n1 as usize, e1.len());
    for threads in [2, 4] {
        let (n, e, _) = run(threads);
        assert_eq!(n, n1, "{threads} threads");
        assert_eq!(
            e, e1,
            "{threads} threads: the same cracks, in the same order, same forces"
        );
    }
}
