//! Golden files: the paper's figures pinned with their tolerances (`file.rs`), compared with
//! a pipeline's results and rewritten on purpose (`check.rs`). `edem-pipe golden` is in
//! `cli/golden.rs`.

pub mod check;
pub mod file;
