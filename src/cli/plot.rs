//! `edem-pipe plot PIPELINE STAGE [--what NAME] [--out FILE]`: redraws a stage's figures from
//! its cached tables, running nothing (`pipeline/executor/pictures.rs`).

use std::path::{Path, PathBuf};

use super::{CliError, cached_dirs, load, stage_names};
use crate::pipeline::executor::pictures;
use crate::words::suggestion;

/// Redraws; returns what it wrote, a line per file.
pub fn plot(
    pipeline: &Path,
    stage: &str,
    what: Option<&str>,
    out: Option<&Path>,
    cache: Option<&Path>,
) -> Result<String, CliError> {
    let loaded = load(pipeline, cache)?;
    let names = stage_names(&loaded, &[stage.to_string()], "plot")?;
    let p = &loaded.pipeline;
    if out.is_some() && names.len() > 1 {
        return Err(CliError::Usage(format!(
            "plot {stage} --out: '{stage}' is {} stages; --out takes one (name one of them in quotes: '{}')",
            names.len(),
            names[0]
        )));
    }
    if let Some(out) = out
        && !matches!(
            out.extension().and_then(|e| e.to_str()),
            Some("png" | "svg")
        )
    {
        return Err(CliError::Usage(format!(
            "--out {}: a figure is written as .png or .svg",
            out.display()
        )));
    }
    let dirs = cached_dirs(&loaded)?;
    let mut lines = Vec::new();
    for name in &names {
        let s = p
            .stages
            .iter()
            .position(|x| &x.name == name)
            .expect("named");
        let kind = p.stages[s].kind;
        if dirs[s].is_none() {
            return Err(CliError::Usage(format!(
                "plot {name}: the stage is not in the cache; run it first: edem-pipe run {} --only '{name}'",
                pipeline.display()
            )));
        }
        if kind.figures.is_empty() {
            return Err(CliError::Usage(format!(
                "plot {name}: a {} stage draws no figures",
                kind.name
            )));
        }
        if let Some(w) = what
            && !kind.figures.contains(&w)
        {
            return Err(CliError::Usage(format!(
                "--what {w}: a {} stage draws {}{}",
                kind.name,
                kind.figures.join(", "),
                suggestion(w, kind.figures.iter().copied())
            )));
        }
        let io = |e: std::io::Error| CliError::Io {
            path: dirs[s]
                .as_ref()
                .map(|d| d.display().to_string())
                .unwrap_or_default(),
            error: e,
        };
        match (what, out) {
            (_, Some(out)) => {
                let w = match (what, kind.figures) {
                    (Some(w), _) => w,
                    (None, [only]) => only,
                    (None, all) => {
                        return Err(CliError::Usage(format!(
                            "plot {name} --out: the stage draws {}; say which with --what",
                            all.join(", ")
                        )));
                    }
                };
                match pictures::figure_of(p, &loaded.dag, s, &dirs, w).map_err(io)? {
                    Some(f) => {
                        pictures::write_figure(&f, out).map_err(|e| CliError::Io {
                            path: out.display().to_string(),
                            error: e,
                        })?;
                        lines.push(format!("wrote {}", out.display()));
                    }
                    None => lines.push(format!(
                        "{name}: {w} has nothing to show (its tables are empty)"
                    )),
                }
            }
            (_, None) => {
                let drawn = pictures::redraw(p, &loaded.dag, s, &dirs).map_err(io)?;
                let folder = results_folder(pipeline, &loaded, s);
                for (f, _) in &drawn.figures {
                    if what.is_none_or(|w| w == f) {
                        lines.push(format!(
                            "wrote {}",
                            folder.join(format!("{f}.png")).display()
                        ));
                    }
                }
                for (f, why) in &drawn.failed {
                    lines.push(format!("{name}: {f} could not be drawn: {why}"));
                }
            }
        }
    }
    lines.push(String::new());
    Ok(lines.join("\n"))
}

/// Where the figures of stage `s` show: `results/<pipeline>/<stage>/figures`.
fn results_folder(pipeline: &Path, loaded: &super::Loaded, s: usize) -> PathBuf {
    super::results_dir(pipeline, None)
        .join(&loaded.pipeline.name)
        .join(loaded.pipeline.stages[s].results_path())
        .join(pictures::FOLDER)
}
