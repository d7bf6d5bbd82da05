//! `edem-pipe gc PIPELINE...`: removes the objects that none of the given pipelines' stages
//! reference now, and the temporary leftovers of killed runs.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};

use super::{Exit, load};
use crate::pipeline::executor::{self, Status};

/// Collects garbage; with `dry_run` only says what it would remove.
pub fn gc(pipelines: &[PathBuf], cache: Option<&Path>, dry_run: bool) -> Exit {
    let mut keep = BTreeSet::new();
    let mut store = None;
    for path in pipelines {
        let loaded = match load(path, cache) {
            Ok(l) => l,
            Err(e) => {
                eprintln!("error: {e}");
                return Exit::BadInput;
            }
        };
        match executor::plan(&loaded.pipeline, &loaded.dag, &loaded.store, &[]) {
            Ok(reports) => keep.extend(
                reports
                    .into_iter()
                    .filter(|r| r.status == Status::Cached)
                    .map(|r| r.key),
            ),
            Err(e) => {
                eprintln!("error: {e}");
                return Exit::StageFailed;
            }
        }
        if let Some(s) = &store
            && loaded.store.root() != crate::pipeline::store::Store::root(s)
        {
            eprintln!("error: gc takes pipelines that share one cache; give --cache");
            return Exit::BadInput;
        }
        store = Some(loaded.store);
    }
    let Some(store) = store else {
        eprintln!("error: name at least one pipeline whose objects to keep");
        return Exit::BadInput;
    };
    let verb = if dry_run { "would remove" } else { "removed" };
    let (mut objects, mut temps) = (0, 0);
    let keys = match store.object_keys() {
        Ok(k) => k,
        Err(e) => {
            eprintln!("error: {e}");
            return Exit::StageFailed;
        }
    };
    for key in keys.iter().filter(|k| !keep.contains(*k)) {
        let dir = store.object_dir(key);
        if !dry_run {
            if let Err(e) = fs::remove_dir_all(&dir) {
                eprintln!("error: {}: {e}", dir.display());
                return Exit::StageFailed;
            }
            let _ = fs::remove_file(store.root().join("locks").join(format!("{key}.lock")));
        }
        println!("{verb} object {key}");
        objects += 1;
    }
    for temp in store.stale_temps().unwrap_or_default() {
        if !dry_run {
            let _ = fs::remove_dir_all(&temp);
        }
        println!("{verb} temporary {}", temp.display());
        temps += 1;
    }
    println!(
        "{verb} {objects} objects and {temps} temporaries; kept {} objects",
        keep.len()
    );
    Exit::Ok
}
