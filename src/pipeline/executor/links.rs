//! `results/<pipeline>/<stage>`: a symbolic link to each stage's current object, replaced
//! atomically, and `results/<pipeline>/<name>.md` to each Markdown document a stage wrote (a
//! report's `summary.md`).

use std::fs;
use std::io;
use std::path::Path;

use super::object::Done;
use crate::pipeline::spec::Pipeline;

/// Points the results folder at the objects of `done`.
pub fn link_results(results: &Path, p: &Pipeline, done: &[Option<Done>]) -> io::Result<()> {
    let base = results.join(&p.name);
    fs::create_dir_all(&base)?;
    for (s, d) in done.iter().enumerate() {
        let Some(d) = d else { continue };
        if d.dir.as_os_str().is_empty() {
            continue;
        }
        let target = fs::canonicalize(&d.dir)?;
        let link = base.join(&p.stages[s].name);
        if link.is_dir() && !link.is_symlink() {
            fs::remove_dir_all(&link)?;
        }
        link_atomically(&target, &link)?;
        for entry in fs::read_dir(&target)? {
            let path = entry?.path();
            if path.extension().is_some_and(|e| e == "md")
                && let Some(name) = path.file_name()
            {
                link_atomically(&path, &base.join(name))?;
            }
        }
    }
    Ok(())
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
