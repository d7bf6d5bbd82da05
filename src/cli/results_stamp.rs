//! Whether `results/<pipeline>/` already holds what a fully cached run would write there: the
//! report page and `figures.parquet` are remade from every stage's tables (most of a cached
//! run's time), so a run that finds the stamp of the same inputs beside them writes nothing.
//!
//! The stamp is a sha256 of everything those files are made of: the code, the pipeline file's
//! bytes, the golden files, and each stage's name, key and status in this run. It is written
//! after the files, so a run killed before it rewrites them next time.

use std::fs;
use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

use crate::pipeline::executor::{StageReport, Status};
use crate::pipeline::fingerprint::CODE_FINGERPRINT;
use crate::tables::hex;

/// The files the stamp vouches for, in `results/<pipeline>/`.
const WRITTEN: [&str; 3] = ["report.html", "report.md", "figures.parquet"];

/// The stamp's file.
const STAMP: &str = ".results-stamp";

/// The stamp of a run's results, or None where they must be written anyway: a run that made,
/// skipped or failed a stage, or did not settle every stage of the pipeline (`--only`: the page
/// shows the others as the cache has them, which another run may change).
pub fn stamp(
    file: &Path,
    stages: usize,
    reports: &[StageReport],
    golden: Option<&Path>,
) -> Option<String> {
    if reports.len() != stages || reports.iter().any(|r| r.status != Status::Cached) {
        return None;
    }
    let mut h = Sha256::new();
    h.update(CODE_FINGERPRINT.as_bytes());
    h.update(fs::read(file).ok()?);
    for r in reports {
        for part in [r.stage.as_bytes(), b"\0", r.key.as_bytes(), b"\n"] {
            h.update(part);
        }
    }
    let mut golden_files = Vec::new();
    if let Some(dir) = golden {
        files_under(dir, &mut golden_files);
    }
    golden_files.sort();
    for path in golden_files {
        h.update(path.to_string_lossy().as_bytes());
        h.update(fs::read(&path).ok()?);
    }
    Some(hex(&h.finalize()))
}

fn files_under(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).into_iter().flatten().flatten() {
        let path = entry.path();
        if path.is_dir() {
            files_under(&path, out);
        } else {
            out.push(path);
        }
    }
}

/// Whether `dir` holds the files of this stamp.
pub fn holds(dir: &Path, stamp: &str) -> bool {
    fs::read_to_string(dir.join(STAMP)).is_ok_and(|s| s == stamp)
        && WRITTEN.iter().all(|f| dir.join(f).is_file())
}

/// Records that `dir` now holds the files of this stamp (after they are written).
pub fn record(dir: &Path, stamp: &str) -> std::io::Result<()> {
    let temp = dir.join(format!("{STAMP}.tmp{}", std::process::id()));
    fs::write(&temp, stamp)?;
    fs::rename(&temp, dir.join(STAMP))
}

/// Forgets the stamp before the files are rewritten, so that a run killed in between leaves
/// no stamp beside files of other inputs.
pub fn forget(dir: &Path) {
    let _ = fs::remove_file(dir.join(STAMP));
}
