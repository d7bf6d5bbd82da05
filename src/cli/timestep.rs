//! `edem-pipe timestep`: the stability bound of a pipeline's stage on the model it starts
//! from, or of the paper's section-6 fault model (Table 6.1) for a time step.

use std::fmt::Write as _;
use std::path::Path;

use super::{CliError, load, stage_names};
use crate::kernel::{
    Integrator, LatticeSupports, Material, PoreSpringSet, SceneConfig, Simulation, square_lattice,
};
use crate::pipeline::executor::{self, Status, load_tables};
use crate::stages::shared::scene::Scene;

/// The bound and whether `dt` is accepted, as text; a `dt` above it is refused.
pub fn timestep(rows: usize, columns: usize, dt: f64, paper: bool) -> Result<String, CliError> {
    if rows == 0 || columns == 0 || rows.saturating_mul(columns) > 10_000_000 {
        return Err(CliError::Usage(
            "--rows and --columns must be >= 1 with at most 1e7 elements".into(),
        ));
    }
    let material = Material::paper_table_6_1();
    let lattice = square_lattice(
        rows,
        columns,
        2.5,
        5.0,
        LatticeSupports::PAPER,
        0,
        &material,
    );
    let pores = PoreSpringSet::bond(&lattice.elements, &[material]);
    let mut config = SceneConfig::new(dt, 0.25);
    config.integrator = if paper {
        Integrator::Paper
    } else {
        Integrator::Verlet
    };
    config.allow_unstable_dt = true;
    let sim = Simulation::new(lattice.elements, pores, vec![material], config)
        .map_err(|e| CliError::Usage(e.to_string()))?;
    let bound = sim.stability();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Table 6.1 fault model, {rows} x {columns} discs of radius 2.5 m"
    );
    let _ = writeln!(
        out,
        "  density rho = {:.2} kg/m^2 (from Vp = 3.05 km/s)",
        material.density
    );
    let _ = writeln!(out, "  element mass = {:.1} kg", material.disc_mass(2.5));
    let _ = writeln!(out, "  pore springs = {}", sim.pore_springs.len());
    bound_lines(&mut out, &bound);
    match bound.refusal(dt) {
        None => {
            let _ = writeln!(out, "  dt = {dt:.4e} s: accepted");
            Ok(out)
        }
        Some(message) => {
            super::print(&out)?;
            Err(CliError::Usage(message))
        }
    }
}

/// The stability bound of stage `stage` of a pipeline, on the model the stages it needs hand
/// on (which must be in the cache), with the stage's own dt and integrator.
pub fn of_stage(pipeline: &Path, stage: &str, cache: Option<&Path>) -> Result<String, CliError> {
    let loaded = load(pipeline, cache)?;
    let named = stage_names(&loaded, &[stage.to_string()], "timestep")?;
    if named.len() > 1 || named[0] != stage {
        return Err(CliError::Usage(format!(
            "{stage} is a matrix of {} stages: name one ({}, ...)",
            named.len(),
            named[0]
        )));
    }
    let p = &loaded.pipeline;
    let s = p.stages.iter().position(|x| x.name == stage).unwrap_or(0);
    let spec = &p.stages[s];
    if !spec.kind.dynamic {
        return Err(CliError::Usage(format!(
            "stage '{stage}' ({}) steps no model: it has no time step",
            spec.kind.name
        )));
    }
    let reports = executor::plan(p, &loaded.dag, &loaded.store, &[stage.to_string()])?;
    let mut upstream = Vec::new();
    for &u in &loaded.dag.upstream[s] {
        let name = &p.stages[u].name;
        let report = reports.iter().find(|r| &r.stage == name);
        match report.map(|r| &r.status) {
            Some(Status::Cached) => {}
            Some(Status::WouldRun(reason)) => {
                return Err(CliError::NotCached {
                    stage: name.clone(),
                    reason: reason.to_string(),
                });
            }
            _ => return Err(CliError::Usage(format!("stage '{name}' has no object"))),
        }
        let dir = loaded
            .store
            .object_dir(&report.map(|r| r.key.clone()).unwrap_or_default());
        let tables = load_tables(&dir).map_err(|error| CliError::Io {
            path: dir.display().to_string(),
            error,
        })?;
        upstream.push((name.clone(), tables));
    }
    let views: Vec<(&str, &[crate::tables::Table])> = upstream
        .iter()
        .map(|(n, t)| (n.as_str(), t.as_slice()))
        .collect();
    let (bound, dt) =
        Scene::stability_of(&spec.canonical, views).map_err(|e| CliError::Usage(e.message))?;
    // The model is the first needed stage's that has elements (as the stage itself loads it).
    let model = upstream
        .iter()
        .find(|(_, t)| t.iter().any(|t| t.name == "elements"))
        .map_or("", |(n, _)| n.as_str());
    let mut out = String::new();
    let _ = writeln!(
        out,
        "stage {stage} ({}), on the model of stage {model}",
        spec.kind.name
    );
    bound_lines(&mut out, &bound);
    let _ = writeln!(
        out,
        "  the bound is set by element {} of radius {} m",
        bound.element, bound.radius
    );
    match bound.refusal(dt) {
        None => {
            let _ = writeln!(
                out,
                "  dt = {dt:.4e} s: accepted ({:.3} of the bound)",
                dt / bound.dt_max
            );
            Ok(out)
        }
        Some(message) => {
            super::print(&out)?;
            Err(CliError::Usage(message))
        }
    }
}

/// The paper's rule and the stability bound, one line each.
fn bound_lines(out: &mut String, bound: &crate::kernel::StabilityBound) {
    let _ = writeln!(
        out,
        "  paper's rule D_min/V (3.3.1) = {:.4e} s",
        bound.dt_paper_rule
    );
    let _ = writeln!(
        out,
        "  stability bound ({}) = {:.4e} s (omega_max {:.1} rad/s, damping ratio {:.3})",
        bound.integrator.name(),
        bound.dt_max,
        bound.omega,
        bound.damping_ratio
    );
}
