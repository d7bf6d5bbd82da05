//! `edem-pipe gc PIPELINE...`: removes the objects that none of the given pipelines' stages
//! reference now, and the temporary leftovers of killed runs.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use super::{CliError, load};
use crate::pipeline::executor::{self, RunError, Status};

/// Collects garbage; with `dry_run` only says what it would remove. Returns what it did.
pub fn gc(pipelines: &[PathBuf], cache: Option<&Path>, dry_run: bool) -> Result<String, CliError> {
    let mut keep = BTreeSet::new();
    let mut store = None;
    for path in pipelines {
        let loaded = load(path, cache)?;
        let reports = executor::plan(&loaded.pipeline, &loaded.dag, &loaded.store, &[])?;
        keep.extend(
            reports
                .into_iter()
                .filter(|r| r.status == Status::Cached)
                .map(|r| r.key),
        );
        if let Some(s) = &store
            && loaded.store.root() != crate::pipeline::store::Store::root(s)
        {
            return Err(CliError::Usage(
                "gc takes pipelines that share one cache; give --cache".into(),
            ));
        }
        store = Some(loaded.store);
    }
    let Some(store) = store else {
        return Err(CliError::Usage(
            "name at least one pipeline whose objects to keep".into(),
        ));
    };
    let verb = if dry_run { "would remove" } else { "removed" };
    let (mut objects, mut temps) = (0, 0);
    let mut out = String::new();
    // what runs in progress use, and whatever was made since the oldest of them started
    let live = store.live_use().map_err(RunError::Io)?;
    let kept_before = keep.len();
    keep.extend(live.keys.iter().cloned());
    let keys = store.object_keys().map_err(RunError::Io)?;
    if let Some(start) = live.oldest_start {
        keep.extend(
            keys.iter()
                .filter(|k| store.made_at(k).is_none_or(|t| t >= start))
                .cloned(),
        );
    }
    let for_live = keep.len() - kept_before;
    for key in keys.iter().filter(|k| !keep.contains(*k)) {
        let dir = store.object_dir(key);
        if !dry_run {
            fs::remove_dir_all(&dir).map_err(|error| CliError::Io {
                path: dir.display().to_string(),
                error,
            })?;
            if !store.locked(key) {
                let _ = fs::remove_file(store.root().join("locks").join(format!("{key}.lock")));
            }
        }
        let _ = writeln!(out, "{verb} object {key}");
        objects += 1;
    }
    for temp in store.stale_temps().unwrap_or_default() {
        if !dry_run {
            let _ = fs::remove_dir_all(&temp);
        }
        let _ = writeln!(out, "{verb} temporary {}", temp.display());
        temps += 1;
    }
    if !dry_run {
        // what cluster jobs needed to make objects that exist now
        let _ = executor::task::remove_finished_records(&store);
    }
    let _ = writeln!(
        out,
        "{verb} {objects} objects and {temps} temporaries; kept {} objects ({for_live} of them \
         for runs in progress)",
        keep.len()
    );
    Ok(out)
}
