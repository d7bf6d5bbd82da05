//! The pipeline: YAML spec -> DAG -> cache keys -> content-addressed store -> run stages.
//! It calls the stage kinds through their one registry (`stages::REGISTRY`); nothing below it
//! imports it.
//!
//! - `spec`: the pipeline file, typed and resolved; `spelling`, `locate`: the user's words and
//!   where they stand; `input_error`: bad input, with file, line and column.
//! - `dag`: the stage graph.
//! - `fingerprint`: what a cache key covers; `dirty`: why a stage reruns.
//! - `store`: the content-addressed store, `lease`: its locks; `executor`: running the stages,
//!   here or on a Slurm cluster.
//! - `golden`: the figures pinned by golden files; `figures`: a run's figures as one list;
//!   `history`: every run recorded, and two compared; `code_parts`: the code fingerprints.

pub mod accuracy;
pub mod budget;
pub mod code_parts;
pub mod dag;
pub mod dirty;
pub mod executor;
pub mod figures;
pub mod fingerprint;
pub mod golden;
pub mod history;
pub mod input_error;
pub mod lease;
pub mod locate;
pub mod report_page;
pub mod spec;
pub mod spelling;
pub mod store;
pub mod vtk;
