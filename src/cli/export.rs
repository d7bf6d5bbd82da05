//! `edem-pipe export vtk PIPELINE STAGE [--every N] [--out DIR]`: a stage's model from the
//! cache as ParaView files (`pipeline/vtk.rs`), running nothing.

use std::path::{Path, PathBuf};

use super::{CliError, cached_dirs, load, results_dir, stage_names};
use crate::pipeline::executor::{load_tables, pictures};
use crate::pipeline::vtk::{Model, export};
use crate::tables::Table;

/// Writes the files; returns what it wrote.
pub fn vtk(
    pipeline: &Path,
    stage: &str,
    every: usize,
    out: Option<&Path>,
    cache: Option<&Path>,
) -> Result<String, CliError> {
    if every == 0 {
        return Err(CliError::Usage(
            "--every 0: give 1 or more (every Nth frame)".into(),
        ));
    }
    let loaded = load(pipeline, cache)?;
    let names = stage_names(&loaded, &[stage.to_string()], "export vtk")?;
    if names.len() > 1 {
        return Err(CliError::Usage(format!(
            "export vtk {stage}: '{stage}' is {} stages; name one in quotes ('{}')",
            names.len(),
            names[0]
        )));
    }
    let p = &loaded.pipeline;
    let s = p
        .stages
        .iter()
        .position(|x| x.name == names[0])
        .expect("named");
    let dirs = cached_dirs(&loaded)?;
    let Some(dir) = &dirs[s] else {
        return Err(CliError::Usage(format!(
            "export vtk {}: the stage is not in the cache; run it first: edem-pipe run {} --only '{}'",
            names[0],
            pipeline.display(),
            names[0]
        )));
    };
    let io = |error| CliError::Io {
        path: dir.display().to_string(),
        error,
    };
    let own = load_tables(dir).map_err(io)?;
    let upstream: Vec<Table> = pictures::upstream_tables(p, &loaded.dag, s, &dirs)
        .map_err(io)?
        .into_iter()
        .flat_map(|(_, t)| t)
        .collect();
    let find = |tables: &[Table], n: &str| tables.iter().find(|t| t.name == n).cloned();
    let frames = find(&own, "frames");
    let Some(elements) = find(&own, "elements").or_else(|| find(&upstream, "elements")) else {
        return Err(CliError::Usage(format!(
            "export vtk {}: neither the stage nor a stage it needs has elements (a {} stage holds no model)",
            names[0], p.stages[s].kind.name
        )));
    };
    // with frames, the pore springs as the stage started; without, as it ended
    let springs = if frames.is_some() {
        find(&upstream, "pore_springs").or_else(|| find(&own, "pore_springs"))
    } else {
        find(&own, "pore_springs").or_else(|| find(&upstream, "pore_springs"))
    };
    let cracks = find(&own, "cracks");
    let model = Model {
        elements: &elements,
        pore_springs: springs.as_ref(),
        cracks: cracks.as_ref(),
        frames: frames.as_ref(),
    };
    let target: PathBuf = match out {
        Some(o) => o.to_path_buf(),
        None => results_dir(pipeline, None)
            .join(&p.name)
            .join("vtk")
            .join(p.stages[s].results_path()),
    };
    let base = p.stages[s]
        .results_path()
        .to_string_lossy()
        .replace(['/', '\\'], "_");
    let pvd = export(&model, &target, &base, every).map_err(|error| CliError::Io {
        path: target.display().to_string(),
        error,
    })?;
    let note = if frames.is_some() {
        ""
    } else {
        " (its end state: the stage recorded no frames; add frames: {every: S} to it for a time series)"
    };
    Ok(format!("wrote {}{note}\n", pvd.display()))
}
