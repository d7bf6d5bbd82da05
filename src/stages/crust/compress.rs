//! `compress`: conventional DEM compression of a packing (paper 4.2: "the model is pressed
//! from all sides and the computation is done by the conventional DEM"). The wall ring
//! (groups `wall_*`) shrinks about its centre at a constant rate, positions and radii alike,
//! until the inner box is `width` x `height`; then the walls are put on restoring springs at
//! their places ("allowed to deflect under a displacement-proportional restoring force") and
//! the model is damped to rest. The packing has no pore springs: contacts only.
//!
//! The compression is displacement-controlled (to the paper's box), not force-controlled; the
//! confining stress it reaches is reported, with the packing fraction, the coordination number
//! and the force on each side.

use serde::{Deserialize, Serialize};

use crate::kernel::{Anchor, Motion};
use crate::stages::params::{StageParams, parse_dynamic, positive};
use crate::stages::plan::{Plan, PlanInput, check_speed, dynamic_base, num};
use crate::stages::shared::rest::{RestParams, damp_to_rest};
use crate::stages::shared::scene::Scene;
use crate::stages::{ParamError, ProgressFn, StageError, StageInput, StageKind, StageOutput, Tick};
use crate::tables::events::ForceSeries;
use crate::tables::summary::Figures;

/// The wall groups a packing makes, in the order forces are reported.
pub const WALLS: [&str; 4] = ["wall_bottom", "wall_top", "wall_left", "wall_right"];

/// Parameters of a `compress` stage.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CompressParams {
    /// Width of the inner box at the end, m (the paper: 400).
    pub width: f64,
    /// Height of the inner box at the end, m (the paper: 200).
    pub height: f64,
    /// Speed of the fastest wall element, m/s.
    pub rate: f64,
    /// Restoring spring of each wall element afterwards, N/m.
    pub wall_stiffness: f64,
    /// Restoring dashpot of each wall element, N s/m.
    pub wall_damping: f64,
    /// How the model is brought to rest.
    #[serde(default)]
    pub rest: RestParams,
}

impl StageParams for CompressParams {
    fn check(&self) -> Result<(), ParamError> {
        positive("width", self.width)?;
        positive("height", self.height)?;
        positive("rate", self.rate)?;
        positive("wall_stiffness", self.wall_stiffness)?;
        if !(self.wall_damping.is_finite() && self.wall_damping >= 0.0) {
            return Err(ParamError::new("wall_damping", "must be finite and >= 0"));
        }
        self.rest.check("rest")
    }
}

/// The `compress` kind.
pub const KIND: StageKind = StageKind {
    name: "compress",
    version: 1,
    uses_seed: false,
    names_upstream: false,
    reads: &["elements", "divisions"],
    writes: crate::stages::shared::scene::state_tables_and!("forces", "rest_decay", "summary"),
    figures: &["forces", "rest_decay", "model_displacement"],
    fields: &[
        "width",
        "height",
        "rate",
        "wall_stiffness",
        "wall_damping",
        "rest",
    ],
    dynamic: true,
    parse: parse_dynamic::<CompressParams>,
    plan,
    run,
};

/// The inner box inside a wall ring: (left, right, bottom, top) of the walls' inner faces, m.
pub fn inner_box(scene: &Scene) -> (f64, f64, f64, f64) {
    let e = &scene.sim.elements;
    let face = |group: &str, pick: fn(f64, f64) -> f64, sign: f64| {
        let members = scene.group(group);
        let sum: f64 = members
            .iter()
            .map(|&m| {
                let m = m as usize;
                pick(e.x[m], e.z[m]) + sign * e.radius[m]
            })
            .sum();
        sum / members.len().max(1) as f64
    };
    (
        face("wall_left", |x, _| x, 1.0),
        face("wall_right", |x, _| x, -1.0),
        face("wall_bottom", |_, z| z, 1.0),
        face("wall_top", |_, z| z, -1.0),
    )
}

/// Contacts (overlapping pairs) per inner element, counting each pair for both its elements.
pub fn coordination(scene: &Scene) -> f64 {
    let e = &scene.sim.elements;
    let c = &scene.sim.neighbours.contacts;
    let mut touches = vec![0u32; e.len()];
    let pairs = c.i.iter().zip(&c.j).map(|(&i, &j)| (i, j)).chain(
        scene
            .sim
            .pore_springs
            .i
            .iter()
            .zip(&scene.sim.pore_springs.j)
            .map(|(&i, &j)| (i, j)),
    );
    for (i, j) in pairs {
        let (i, j) = (i as usize, j as usize);
        let d = (e.x[j] - e.x[i]).hypot(e.z[j] - e.z[i]);
        if d < e.radius[i] + e.radius[j] {
            touches[i] += 1;
            touches[j] += 1;
        }
    }
    let inner: Vec<usize> = (0..e.len())
        .filter(|&i| !e.motion[i].is_support())
        .collect();
    inner.iter().map(|&i| touches[i] as f64).sum::<f64>() / inner.len().max(1) as f64
}

/// The wall ring shrinking about (xc, zc) from `start` (x, z, r of each wall element) at
/// `shrink_rate` (ds/dt) for `steps` steps, the walls' reactions recorded into `forces`.
#[allow(clippy::too_many_arguments)]
fn shrink(
    scene: &mut Scene,
    all: &[u32],
    start: &[(f64, f64, f64)],
    (xc, zc): (f64, f64),
    (shrink_rate, steps): (f64, u64),
    walls: &[Vec<u32>],
    forces: &mut ForceSeries,
    progress: ProgressFn,
) -> Result<(), StageError> {
    let dt = scene.sim.config().dt;
    let every = ((1e-3 / dt).round() as u64).max(1);
    for k in 0..steps {
        let s = 1.0 - shrink_rate * (k as f64 * dt);
        for (n, &m) in all.iter().enumerate() {
            let (x0, z0, r0) = start[n];
            let m = m as usize;
            scene.sim.elements.radius[m] = r0 * s;
            scene.sim.elements.motion.set(
                m,
                Motion::Prescribed {
                    vx: -(x0 - xc) * shrink_rate,
                    vz: -(z0 - zc) * shrink_rate,
                },
            );
        }
        scene.step()?;
        if k % every == 0 {
            let sums: Vec<(f64, f64)> = walls.iter().map(|g| scene.sim.reaction(g)).collect();
            forces.push(scene.sim.time, scene.sim.step, &sums);
            progress(Tick::units(k, 2 * steps).at(
                "shrinking the walls in",
                k as f64 * dt,
                steps as f64 * dt,
            ));
        }
    }
    Ok(())
}

/// The walls at their places on restoring springs, with the mass of their final size.
fn anchor_walls(scene: &mut Scene, all: &[u32], radii: impl Fn(usize) -> f64, p: &CompressParams) {
    let material = scene.sim.materials()[0];
    for (n, &m) in all.iter().enumerate() {
        let m = m as usize;
        let e = &mut scene.sim.elements;
        e.radius[m] = radii(n);
        e.mass[m] = material.disc_mass(e.radius[m]);
        e.inertia[m] = material.disc_inertia(e.radius[m]);
        e.vx[m] = 0.0;
        e.vz[m] = 0.0;
        e.motion.set(
            m,
            Motion::Anchored(Anchor {
                x: e.x[m],
                z: e.z[m],
                vx: 0.0,
                vz: 0.0,
                stiffness: p.wall_stiffness,
                damping: p.wall_damping,
            }),
        );
    }
}

/// The densest cover of a plane by discs (hexagonal, pi/(2 sqrt 3)).
const MAX_COVER: f64 = 0.9069;

/// The walls checked; the shrinking at most the box's half diagonal over `rate`, then at
/// most `rest.max_time`; the model handed on fills `width` x `height`.
fn plan(input: &PlanInput) -> Result<Plan, ParamError> {
    let (integration, p) = input.dynamic::<CompressParams>()?;
    let (model, mut work) = dynamic_base(input, integration)?;
    for wall in WALLS {
        model.has_group("needs", wall)?;
    }
    check_speed("rate", p.rate, model, integration)?;
    let covered = model.disc_area / (p.width * p.height);
    if !(covered.is_finite() && covered < MAX_COVER) {
        return Err(ParamError::new(
            "width",
            format!(
                "the discs ({:.4e} m^2) would cover {covered:.3e} of a {} x {} m box; discs \
                 cannot cover more than {MAX_COVER} of it",
                model.disc_area, p.width, p.height
            ),
        ));
    }
    if p.width >= model.x.1 - model.x.0 || p.height >= model.z.1 - model.z.0 {
        return Err(ParamError::new(
            "width",
            format!(
                "{} x {} m is not smaller than the packing's box ({:.4e} x {:.4e} m): nothing \
                 to compress",
                p.width,
                p.height,
                model.x.1 - model.x.0,
                model.z.1 - model.z.0
            ),
        ));
    }
    let dt = integration.dt();
    let half_diagonal = 0.5 * (model.x.1 - model.x.0).hypot(model.z.1 - model.z.0);
    let what = format!(
        "half the box's diagonal {half_diagonal:.4e} m / rate {} m/s =",
        num(p.rate)
    );
    work.phase("rate", &what, half_diagonal / p.rate, dt);
    work.phase("rest.max_time", "rest.max_time", p.rest.max_time, dt);
    let mut shape = model.clone();
    shape.x = (0.0, p.width);
    shape.z = (0.0, p.height);
    Ok(Plan {
        model: Some(shape),
        work,
    })
}

fn run(input: &StageInput) -> Result<StageOutput, StageError> {
    let (integration, p) = input.dynamic::<CompressParams>()?;
    let mut scene = Scene::load(input, integration, "compress")?;
    let dt = integration.dt();
    let walls: Vec<Vec<u32>> = WALLS.iter().map(|g| scene.group(g)).collect();
    if walls.iter().any(Vec::is_empty) {
        return Err(StageError::new(format!(
            "compress: the model needs the wall groups {WALLS:?} (a packing makes them)"
        )));
    }
    let all: Vec<u32> = walls.iter().flatten().copied().collect();
    let (left, right, bottom, top) = inner_box(&scene);
    let (xc, zc) = (0.5 * (left + right), 0.5 * (bottom + top));
    // one scale for the ring: the packing enlarged the box isotropically
    let scale_end = (p.width / (right - left)).max(p.height / (top - bottom));
    if !(scale_end > 0.0 && scale_end < 1.0) {
        return Err(StageError::new(format!(
            "compress: the inner box {:.1} x {:.1} m is not larger than the target {} x {} m",
            right - left,
            top - bottom,
            p.width,
            p.height
        )));
    }
    let e = &scene.sim.elements;
    let start: Vec<(f64, f64, f64)> = all
        .iter()
        .map(|&m| (e.x[m as usize], e.z[m as usize], e.radius[m as usize]))
        .collect();
    let farthest = start
        .iter()
        .map(|&(x, z, _)| (x - xc).hypot(z - zc))
        .fold(0.0, f64::max);
    let duration = farthest * (1.0 - scale_end) / p.rate;
    let steps = (duration / dt).ceil().max(1.0) as u64;
    let shrink_rate = (1.0 - scale_end) / (steps as f64 * dt); // ds/dt
    let names: Vec<&str> = WALLS.to_vec();
    let mut forces = ForceSeries::new(&names);
    // Resizing the walls every step changes stored energy without a force doing it: the ledger
    // is off while they shrink and starts again once they stand on their springs.
    scene.sim.set_energy_ledger(false);
    let rate = (shrink_rate, steps);
    shrink(
        &mut scene,
        &all,
        &start,
        (xc, zc),
        rate,
        &walls,
        &mut forces,
        input.progress,
    )?;
    anchor_walls(&mut scene, &all, |n| start[n].2 * scale_end, p);
    scene.restart_ledger();
    let (damp_step, damp_time) = (scene.sim.step, scene.sim.time);
    let decay = damp_to_rest(&mut scene, &p.rest, &walls, &|tick: Tick| {
        (input.progress)(tick.within(steps, steps, 2 * steps))
    })?;
    for (k, row) in decay.reactions.iter().enumerate() {
        let t = decay.time[k];
        forces.push(damp_time + t, damp_step + (t / dt).round() as u64, row);
    }
    let mut f = Figures::new();
    packing_figures(&mut f, &scene, &walls);
    f.number(
        "compression_time_s",
        steps as f64 * dt,
        "s",
        "how long the ring shrank",
    );
    f.number(
        "rest_time_s",
        decay.rest_time,
        "s",
        "damping time until the model was at rest",
    );
    scene.numerics(&mut f);
    let mut tables = scene.tables();
    tables.push(forces.to_table());
    tables.push(decay.table(&names));
    Ok(StageOutput::new(tables, f))
}

/// The compressed assembly: its box, packing fraction, coordination and confining stress.
fn packing_figures(f: &mut Figures, scene: &Scene, walls: &[Vec<u32>]) {
    let (left, right, bottom, top) = inner_box(scene);
    let e = &scene.sim.elements;
    let disc_area: f64 = (0..e.len())
        .filter(|&i| !e.motion[i].is_support())
        .map(|i| std::f64::consts::PI * e.radius[i] * e.radius[i])
        .sum();
    let box_area = (right - left) * (top - bottom);
    let fraction = disc_area / box_area;
    let z_number = coordination(scene);
    let side = |g: usize| scene.sim.reaction(&walls[g]);
    let (fb, ft, fl, fr) = (side(0), side(1), side(2), side(3));
    // mean confining stress from the wall forces, N/m (2D): the pushes over the sides' lengths
    let sigma_x = 0.5 * (fl.0.abs() + fr.0.abs()) / (top - bottom);
    let sigma_z = 0.5 * (fb.1.abs() + ft.1.abs()) / (right - left);
    let wall_elements: usize = walls.iter().map(Vec::len).sum();
    let wall_radius = walls[0].first().map_or(f64::NAN, |&m| e.radius[m as usize]);
    f.number(
        "inner_width_m",
        right - left,
        "m",
        "width between the walls' inner faces",
    )
    .key("{}");
    f.number(
        "inner_height_m",
        top - bottom,
        "m",
        "height between the walls' inner faces",
    )
    .key("x {}");
    f.number(
        "packing_fraction",
        fraction,
        "1",
        "area of the inner discs over the inner box's area",
    )
    .key("packing fraction {}")
    .digits(3);
    f.number(
        "coordination_number",
        z_number,
        "1",
        "touching neighbours per inner element",
    )
    .key("coordination {}")
    .digits(3);
    f.count("wall_elements", wall_elements, "elements of the wall ring");
    f.number(
        "wall_radius_m",
        wall_radius,
        "m",
        "radius of the wall elements at the end",
    );
    f.number(
        "confining_stress_x_n_per_m",
        sigma_x,
        "N/m",
        "mean push of the left and right walls over the box's height (a 2D stress)",
    )
    .key("confining {}");
    f.number(
        "confining_stress_z_n_per_m",
        sigma_z,
        "N/m",
        "mean push of the bottom and top walls over the box's width",
    )
    .key("/ {}");
    f.number("wall_bottom_fz_n", fb.1, "N", "FZ of the bottom wall");
    f.number("wall_top_fz_n", ft.1, "N", "FZ of the top wall");
    f.number("wall_left_fx_n", fl.0, "N", "FX of the left wall");
    f.number("wall_right_fx_n", fr.0, "N", "FX of the right wall");
}
