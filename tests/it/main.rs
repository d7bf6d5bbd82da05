//! The integration tests, in one binary (one link instead of one per file): each module is
//! a capability, each test a statement of what would break if it broke. `support` makes
//! temporary projects and runs the binary; `scenes` builds small physics scenes.

mod scenes;
mod support;

mod accuracy_study;
mod bad_input;
mod calibration;
mod cli_json;
mod cli_output;
mod code_fingerprint;
mod contact_physics;
mod crust_experiments;
mod determinism;
mod effects_equivalence;
mod energy_ledger;
mod exec_stage;
mod figures_and_report;
mod fuzz_inputs;
mod golden;
mod guards_in_pipelines;
mod integrators;
mod invariants;
mod kernel_golden;
mod layers;
mod pair_forces;
mod pipeline_incremental;
mod pipeline_robustness;
mod pore_shear_law;
mod pore_spring_physics;
mod rerun_reasons;
mod rupture_experiments;
mod rupture_outcomes;
mod shared_cache;
mod slurm;
mod stability;
mod state_continuation;
mod supports;
mod sweeps;
mod table_contract;
mod tables_in_polars;
mod time_step;
mod vtk_export;
mod wave_speed;
