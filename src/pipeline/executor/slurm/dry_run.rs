//! `run --executor slurm --dry-run`: the `sbatch` lines the controller would send.

use std::collections::HashMap;
use std::fs;

use super::commands::{SlurmOptions, sbatch_args};
use super::group_of;
use crate::pipeline::executor::{StageReport, Status};
use crate::pipeline::spec::Pipeline;
use crate::pipeline::store::Store;

/// What `run --executor slurm --dry-run` prints: the `sbatch` lines it would send, wave by
/// wave (a wave is sent when the objects it needs exist; its keys are known only then).
pub fn planned(
    pipeline: &Pipeline,
    dag: &crate::pipeline::dag::Dag,
    store: &Store,
    reports: &[StageReport],
    options: &SlurmOptions,
) -> String {
    let would: HashMap<&str, ()> = reports
        .iter()
        .filter(|r| matches!(r.status, Status::WouldRun(_)))
        .map(|r| (r.stage.as_str(), ()))
        .collect();
    let mut wave = vec![None; pipeline.stages.len()];
    for &s in &dag.order {
        if would.contains_key(pipeline.stages[s].name.as_str()) {
            let after = dag.upstream[s]
                .iter()
                .filter_map(|&u| wave[u])
                .max()
                .map_or(0, |w: usize| w + 1);
            wave[s] = Some(after);
        }
    }
    let waves = wave.iter().flatten().max().map_or(0, |w| w + 1);
    if waves == 0 {
        return "# --executor slurm would send nothing: every stage is cached\n".to_string();
    }
    let cache = fs::canonicalize(store.root()).unwrap_or_else(|_| store.root().to_path_buf());
    let dir = cache.join("slurm").join(&pipeline.name);
    let mut out = format!(
        "# --executor slurm would send, in {waves} wave{} (each when the objects it needs \
         exist):\n",
        if waves == 1 { "" } else { "s" }
    );
    let mut batch = 0;
    for w in 0..waves {
        out.push_str(&format!("# wave {}\n", w + 1));
        let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
        for &s in dag.order.iter().filter(|&&s| wave[s] == Some(w)) {
            let g = group_of(pipeline, s);
            match groups.iter_mut().find(|(name, _)| *name == g) {
                Some((_, members)) => members.push(s),
                None => groups.push((g, vec![s])),
            }
        }
        for (group, members) in groups {
            batch += 1;
            let base = format!("BATCH{batch}");
            let log = if members.len() > 1 {
                dir.join(format!("{base}_%a.log"))
            } else {
                dir.join(format!("{base}.log"))
            };
            let args = sbatch_args(
                options,
                &format!("edem:{}:{group}", pipeline.name),
                members.len(),
                &log.to_string_lossy(),
                &dir.join(format!("{base}.sh")).to_string_lossy(),
            );
            let quoted: Vec<String> = args.iter().map(|a| shell_quoted(a)).collect();
            let names: Vec<&str> = members
                .iter()
                .map(|&s| pipeline.stages[s].name.as_str())
                .collect();
            out.push_str(&format!(
                "sbatch {}    # {}\n",
                quoted.join(" "),
                names.join(", ")
            ));
        }
    }
    out
}

fn shell_quoted(arg: &str) -> String {
    if arg
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || "-_=.,/:%@+".contains(c))
    {
        arg.to_string()
    } else {
        format!("'{}'", arg.replace('\'', "'\\''"))
    }
}
