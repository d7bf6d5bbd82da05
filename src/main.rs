//! The `edem-pipe` command line. The pipeline runner (`edem-pipe run PIPELINE`) comes with the
//! pipeline; this binary now offers the kernel's time-step check on the paper's fault model.

use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use edem_pipe::kernel::{
    Integrator, LatticeSupports, Material, PoreSpringSet, SceneConfig, Simulation, square_lattice,
};

#[derive(Parser)]
#[command(
    name = "edem-pipe",
    version,
    about = "EDEM fracture and rupture experiments"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Stability bound of the paper's section-6 fault model (Table 6.1) for a time step.
    Timestep {
        /// Rows of the square lattice.
        #[arg(long, default_value_t = 5)]
        rows: usize,
        /// Columns of the square lattice.
        #[arg(long, default_value_t = 300)]
        columns: usize,
        /// The time step to check, s.
        #[arg(long, default_value_t = 1e-4)]
        dt: f64,
        /// The integrator.
        #[arg(long, value_enum, default_value_t = IntegratorArg::Verlet)]
        integrator: IntegratorArg,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum IntegratorArg {
    Verlet,
    Paper,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Timestep {
            rows,
            columns,
            dt,
            integrator,
        } => timestep(rows, columns, dt, integrator),
    }
}

fn timestep(rows: usize, columns: usize, dt: f64, integrator: IntegratorArg) -> ExitCode {
    if rows == 0 || columns == 0 || rows.saturating_mul(columns) > 10_000_000 {
        eprintln!("error: --rows and --columns must be >= 1 with at most 1e7 elements");
        return ExitCode::from(2);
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
    config.integrator = match integrator {
        IntegratorArg::Verlet => Integrator::Verlet,
        IntegratorArg::Paper => Integrator::Paper,
    };
    config.allow_unstable_dt = true;
    let sim = match Simulation::new(lattice.elements, pores, vec![material], config) {
        Ok(sim) => sim,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let bound = sim.stability();
    println!("Table 6.1 fault model, {rows} x {columns} discs of radius 2.5 m");
    println!(
        "  density rho = {:.2} kg/m^2 (from Vp = 3.05 km/s)",
        material.density
    );
    println!("  element mass = {:.1} kg", material.disc_mass(2.5));
    println!("  pore springs = {}", sim.pore_springs.len());
    println!(
        "  paper's rule D_min/V (3.3.1) = {:.4e} s",
        bound.dt_paper_rule
    );
    println!(
        "  stability bound ({}) = {:.4e} s (omega_max {:.1} rad/s, damping ratio {:.3})",
        bound.integrator.name(),
        bound.dt_max,
        bound.omega,
        bound.damping_ratio
    );
    match bound.refusal(dt) {
        None => {
            println!("  dt = {dt:.4e} s: accepted");
            ExitCode::SUCCESS
        }
        Some(message) => {
            eprintln!("error: {message}");
            ExitCode::from(2)
        }
    }
}
