//! The pipeline: YAML spec -> DAG -> cache keys -> content-addressed store -> run stages.

pub mod dag;
pub mod element_table;
pub mod event_tables;
pub mod executor;
pub mod fingerprint;
pub mod input_error;
pub mod locate;
pub mod materials;
pub mod spec;
pub mod state_tables;
pub mod store;
pub mod tables;
