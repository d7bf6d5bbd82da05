//! `results/<pipeline>/<stage>` (a matrix's expansion under `<matrix>/<key>=<value>/...`,
//! `Stage::results_path`): a symbolic link to each stage's current object, replaced
//! atomically, and `results/<pipeline>/<name>.md` to each Markdown document a stage wrote (a
//! report's `summary.md`). The links are relative, so a project moved or copied with its
//! cache keeps working; `results/<pipeline>/.pipeline` names the pipeline file that owns the
//! folder, and another file with the same `pipeline:` name is refused ([`check_owner`]).

use std::collections::HashSet;
use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use super::object::Done;
use crate::pipeline::spec::Pipeline;

/// The file in `results/<pipeline>/` that names the pipeline file owning it.
const OWNER: &str = ".pipeline";

/// How the owner file names a pipeline file: its path from the results folder's parent (the
/// project), so that a moved project keeps its owner.
fn owner_name(results: &Path, file: &Path) -> String {
    let project = results.parent().unwrap_or(Path::new("."));
    match (fs::canonicalize(project), fs::canonicalize(file)) {
        (Ok(project), Ok(file)) => relative(&project, &file).display().to_string(),
        _ => file.display().to_string(),
    }
}

/// Refuses when `results/<pipeline>/` belongs to another pipeline file that still exists:
/// `Err` names it.
pub fn check_owner(results: &Path, p: &Pipeline, file: &Path) -> Result<(), String> {
    let recorded = match fs::read_to_string(results.join(&p.name).join(OWNER)) {
        Ok(t) => t.trim().to_string(),
        Err(_) => return Ok(()),
    };
    let project = results.parent().unwrap_or(Path::new("."));
    let mine = owner_name(results, file);
    if recorded == mine || !project.join(&recorded).is_file() {
        return Ok(());
    }
    Err(recorded)
}

/// Points the results folder at the objects of `done`; `file` is the pipeline file.
pub fn link_results(
    results: &Path,
    p: &Pipeline,
    file: &Path,
    done: &[Option<Done>],
) -> io::Result<()> {
    let base = results.join(&p.name);
    fs::create_dir_all(&base)?;
    fs::write(base.join(OWNER), format!("{}\n", owner_name(results, file)))?;
    let base_real = fs::canonicalize(&base)?;
    for (s, d) in done.iter().enumerate() {
        let Some(d) = d else { continue };
        if d.dir.as_os_str().is_empty() {
            continue;
        }
        let target = fs::canonicalize(&d.dir)?;
        let folder = p.stages[s].results_path();
        let link = base.join(&folder);
        // a matrix's folders, where an earlier run may have left a link of a stage of that name
        let mut parent = base.clone();
        for part in folder.parent().into_iter().flat_map(Path::components) {
            parent.push(part);
            if parent.is_symlink() {
                fs::remove_file(&parent)?;
            }
        }
        fs::create_dir_all(&parent)?;
        if link.is_dir() && !link.is_symlink() {
            fs::remove_dir_all(&link)?;
        }
        let relative_target = relative(&fs::canonicalize(&parent)?, &target);
        link_atomically(&relative_target, &link)?;
        let relative_target = relative(&base_real, &target);
        for entry in fs::read_dir(&target)? {
            let path = entry?.path();
            if path.extension().is_some_and(|e| e == "md")
                && let Some(name) = path.file_name()
            {
                link_atomically(&relative_target.join(name), &base.join(name))?;
            }
        }
    }
    prune(&base, p)
}

/// Removes the links of stages the pipeline no longer has (a renamed stage, a matrix value
/// taken out of its list), and the folders they leave empty: what `results/` shows is the
/// pipeline as it is. Only links to folders go; documents, the owner file and tables stay, and
/// so do another run's temporary links (`.name.PID`) and the folders of current stages, which a
/// run beside this one may be filling. A removal that another run got to first is no error.
fn prune(base: &Path, p: &Pipeline) -> io::Result<()> {
    let current: HashSet<PathBuf> = p.stages.iter().map(|s| s.results_path()).collect();
    let folders: HashSet<PathBuf> = current
        .iter()
        .flat_map(|c| c.ancestors().skip(1).map(Path::to_path_buf))
        .collect();
    fn walk(
        dir: &Path,
        rel: &Path,
        current: &HashSet<PathBuf>,
        folders: &HashSet<PathBuf>,
    ) -> io::Result<bool> {
        let mut empty = true;
        let Ok(entries) = fs::read_dir(dir) else {
            return Ok(false);
        };
        for entry in entries.flatten() {
            let path = entry.path();
            let here = rel.join(entry.file_name());
            if entry.file_name().to_string_lossy().starts_with('.') {
                empty = false;
                continue;
            }
            if path.is_symlink() {
                if path.is_dir() && !current.contains(&here) {
                    let _ = fs::remove_file(&path);
                    continue;
                }
            } else if path.is_dir()
                && walk(&path, &here, current, folders)?
                && !folders.contains(&here)
            {
                let _ = fs::remove_dir(&path);
                continue;
            }
            empty = false;
        }
        Ok(empty)
    }
    walk(base, Path::new(""), &current, &folders).map(|_| ())
}

/// The path from directory `from` to `to`, both absolute and canonical.
fn relative(from: &Path, to: &Path) -> PathBuf {
    let (a, b): (Vec<_>, Vec<_>) = (from.components().collect(), to.components().collect());
    let common = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
    let mut out = PathBuf::new();
    for _ in common..a.len() {
        out.push("..");
    }
    for c in &b[common..] {
        out.push(c);
    }
    out
}

/// Makes `link` point at `target`, replacing what was there in one rename.
fn link_atomically(target: &Path, link: &Path) -> io::Result<()> {
    let name = link.file_name().unwrap_or_default().to_string_lossy();
    let temp = link.with_file_name(format!(".{name}.{}", std::process::id()));
    let _ = fs::remove_file(&temp);
    #[cfg(unix)]
    std::os::unix::fs::symlink(target, &temp)?;
    #[cfg(not(unix))]
    fs::write(&temp, target.to_string_lossy().as_bytes())?;
    fs::rename(&temp, link)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prune_removes_stale_stage_links_and_keeps_another_runs_temporaries() {
        let dir = std::env::temp_dir().join(format!("edem-prune-{}", std::process::id()));
        let base = dir.join("results/p");
        let object = dir.join("object");
        fs::create_dir_all(&object).unwrap();
        fs::create_dir_all(base.join("m/x=1")).unwrap();
        fs::create_dir_all(base.join("gone/x=9")).unwrap();
        let link = |name: &str| std::os::unix::fs::symlink(&object, base.join(name)).unwrap();
        for name in ["a", "old", ".a.4242", "m/x=2", "gone/x=9/y=1"] {
            link(name);
        }
        fs::write(base.join("figures.parquet"), b"").unwrap();
        let text = "pipeline: p\nseed: 1\nmaterials:\n  r: {preset: paper-table-6-1}\nstages:\n  a: {kind: lattice, material: r, rows: 5, columns: 20, radius: 2.5}\n  m:\n    kind: lattice\n    material: r\n    rows: 5\n    radius: 2.5\n    matrix: {columns: [20, 30]}\n";
        let p = crate::pipeline::spec::parse("p.yaml", text).unwrap();
        let names: Vec<PathBuf> = p.stages.iter().map(|s| s.results_path()).collect();
        assert_eq!(
            names,
            ["a", "m/columns=20", "m/columns=30"].map(PathBuf::from)
        );
        prune(&base, &p).unwrap();
        assert!(base.join("a").is_symlink(), "a current stage stays");
        assert!(
            !base.join("old").exists(),
            "a stage no longer in the pipeline goes"
        );
        assert!(!base.join("m/x=2").exists() && !base.join("m/x=1").exists());
        assert!(
            base.join("m").is_dir(),
            "a current matrix's folder stays, empty or not"
        );
        assert!(!base.join("gone").exists(), "a folder left empty goes");
        assert!(
            base.join(".a.4242").is_symlink(),
            "another run's temporary stays"
        );
        assert!(base.join("figures.parquet").is_file());
        fs::remove_dir_all(&dir).unwrap();
    }
}
