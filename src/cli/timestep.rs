//! `edem-pipe timestep`: the stability bound of the paper's section-6 fault model (Table 6.1)
//! for a time step.

use std::fmt::Write as _;

use super::CliError;
use crate::kernel::{
    Integrator, LatticeSupports, Material, PoreSpringSet, SceneConfig, Simulation, square_lattice,
};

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
