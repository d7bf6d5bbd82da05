//! Slurm's commands as the controller uses them: the job script and `sbatch` line of a batch,
//! and `squeue` and `scontrol show job` run and read back (the readers are pure functions of
//! text, tested on the texts Slurm 22.05 prints).

use std::collections::HashMap;
use std::path::Path;
use std::process::Command;

/// What `--executor slurm` was asked for.
#[derive(Clone, Debug, PartialEq)]
pub struct SlurmOptions {
    /// `--partition`.
    pub partition: Option<String>,
    /// `--time` (Slurm's own format, checked by [`check_time`]).
    pub time: Option<String>,
    /// `--cpus-per-stage`: the job's `--cpus-per-task`, and the stage's threads.
    pub cpus_per_stage: usize,
    /// `--max-jobs`: at most this many of the controller's stages queued or running at once
    /// (an array holds at most as many tasks, throttled to as many).
    pub max_jobs: usize,
}

/// One `sbatch` call: `tasks` stages (an array when more than one) of one script.
pub fn sbatch_args(
    options: &SlurmOptions,
    name: &str,
    tasks: usize,
    log_pattern: &str,
    script: &str,
) -> Vec<String> {
    let mut args = vec![
        "--parsable".to_string(),
        format!("--job-name={name}"),
        format!("--cpus-per-task={}", options.cpus_per_stage),
        format!("--output={log_pattern}"),
    ];
    if let Some(p) = &options.partition {
        args.push(format!("--partition={p}"));
    }
    if let Some(t) = &options.time {
        args.push(format!("--time={t}"));
    }
    if tasks > 1 {
        let throttle = options.max_jobs.min(tasks);
        args.push(format!("--array=0-{}%{throttle}", tasks - 1));
    }
    args.push(script.to_string());
    args
}

/// The job id `sbatch --parsable` printed (`123`, or `123;cluster`).
pub fn parse_job_id(stdout: &str) -> Option<String> {
    let id = stdout.trim().split(';').next()?.trim();
    (!id.is_empty() && id.chars().all(|c| c.is_ascii_digit())).then(|| id.to_string())
}

/// Where a job is in the queue.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Queued {
    /// Waiting for resources.
    Pending,
    /// Started (or ending).
    Running,
}

/// `squeue -h -r -o '%i|%T'`: each listed job or array task (`123`, `123_4`) and its state.
/// Finished jobs are not listed; neither is anything unparseable.
pub fn parse_squeue(stdout: &str) -> HashMap<String, Queued> {
    stdout
        .lines()
        .filter_map(|line| {
            let (id, state) = line.trim().split_once('|')?;
            let queued = match state.trim() {
                "PENDING" | "REQUEUED" | "REQUEUE_HOLD" | "SUSPENDED" | "RESV_DEL_HOLD" => {
                    Queued::Pending
                }
                "RUNNING" | "COMPLETING" | "CONFIGURING" | "STAGE_OUT" | "RESIZING"
                | "SIGNALING" => Queued::Running,
                _ => return None,
            };
            Some((id.trim().to_string(), queued))
        })
        .collect()
}

/// How a finished job ended, from `scontrol show job -o`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Ended {
    /// `COMPLETED`, `FAILED`, `CANCELLED`, `TIMEOUT`, `OUT_OF_MEMORY`, `NODE_FAIL`, ...
    pub state: String,
    /// The job's exit code and the signal that ended it (`ExitCode=1:0`).
    pub exit_code: i32,
    pub signal: i32,
    /// Why, where Slurm says (`Reason=...`).
    pub reason: String,
}

/// `scontrol show job -o ID`: one line per job or array task, by its id (`123`, `123_4`).
pub fn parse_scontrol(stdout: &str) -> HashMap<String, Ended> {
    let mut out = HashMap::new();
    for line in stdout.lines() {
        let fields: HashMap<&str, &str> = line
            .split_whitespace()
            .filter_map(|f| f.split_once('='))
            .collect();
        let Some(job) = fields.get("JobId") else {
            continue;
        };
        let id = match (fields.get("ArrayJobId"), fields.get("ArrayTaskId")) {
            (Some(array), Some(task)) if task.chars().all(|c| c.is_ascii_digit()) => {
                format!("{array}_{task}")
            }
            _ => job.to_string(),
        };
        let (code, signal) = fields
            .get("ExitCode")
            .and_then(|e| e.split_once(':'))
            .map_or((0, 0), |(c, s)| {
                (c.parse().unwrap_or(0), s.parse().unwrap_or(0))
            });
        out.insert(
            id,
            Ended {
                state: fields.get("JobState").unwrap_or(&"UNKNOWN").to_string(),
                exit_code: code,
                signal,
                reason: fields.get("Reason").unwrap_or(&"None").to_string(),
            },
        );
    }
    out
}

/// Checks a `--time` in one of Slurm's forms: `M`, `M:S`, `H:M:S`, `D-H`, `D-H:M`, `D-H:M:S`.
pub fn check_time(text: &str) -> Result<(), String> {
    let bad = || {
        format!(
            "'{text}' is not a Slurm time limit: minutes, MM:SS, HH:MM:SS, D-HH, D-HH:MM or \
             D-HH:MM:SS"
        )
    };
    let number = |s: &str| !s.is_empty() && s.len() <= 6 && s.chars().all(|c| c.is_ascii_digit());
    let (days, rest) = match text.split_once('-') {
        Some((d, r)) => (Some(d), r),
        None => (None, text),
    };
    if days.is_some_and(|d| !number(d)) {
        return Err(bad());
    }
    let parts: Vec<&str> = rest.split(':').collect();
    if !(1..=3).contains(&parts.len()) || !parts.iter().all(|p| number(p)) {
        return Err(bad());
    }
    Ok(())
}

/// The job script of a batch: the array task's key from the keys file, then exec-stage.
pub fn job_script(binary: &Path, cache: &Path, keys: &Path, options: &SlurmOptions) -> String {
    format!(
        "#!/bin/sh\n\
         # edem-pipe: one stage per array task, keys in {keys}\n\
         set -eu\n\
         KEY=$(sed -n \"$((${{SLURM_ARRAY_TASK_ID:-0}} + 1))p\" '{keys}')\n\
         exec '{binary}' exec-stage --cache '{cache}' --threads {threads} \"$KEY\"\n",
        keys = keys.display(),
        binary = binary.display(),
        cache = cache.display(),
        threads = options.cpus_per_stage,
    )
}

pub fn squeue() -> Result<HashMap<String, Queued>, String> {
    let out = Command::new("squeue")
        .args(["--me", "--noheader", "--array", "--format=%i|%T"])
        .output()
        .map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).trim().to_string());
    }
    Ok(parse_squeue(&String::from_utf8_lossy(&out.stdout)))
}

/// How the given jobs ended, by task id (one `scontrol` per distinct job).
pub fn scontrol(jobs: &[String]) -> HashMap<String, Ended> {
    let mut jobs = jobs.to_vec();
    jobs.sort();
    jobs.dedup();
    let mut out = HashMap::new();
    for job in jobs {
        if let Ok(o) = Command::new("scontrol")
            .args(["show", "job", "--oneliner", &job])
            .output()
        {
            out.extend(parse_scontrol(&String::from_utf8_lossy(&o.stdout)));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn options() -> SlurmOptions {
        SlurmOptions {
            partition: Some("debug".into()),
            time: Some("0:30:00".into()),
            cpus_per_stage: 2,
            max_jobs: 4,
        }
    }

    #[test]
    fn an_array_is_throttled_by_max_jobs_and_a_single_stage_is_a_plain_job() {
        let args = sbatch_args(
            &options(),
            "edem:sweep:press",
            10,
            "/c/%A_%a.log",
            "/c/b.sh",
        );
        assert_eq!(
            args,
            [
                "--parsable",
                "--job-name=edem:sweep:press",
                "--cpus-per-task=2",
                "--output=/c/%A_%a.log",
                "--partition=debug",
                "--time=0:30:00",
                "--array=0-9%4",
                "/c/b.sh"
            ]
        );
        let one = sbatch_args(&options(), "x", 1, "/c/%j.log", "/c/b.sh");
        assert!(!one.iter().any(|a| a.starts_with("--array")));
        let few = sbatch_args(&options(), "x", 3, "l", "s");
        assert!(few.contains(&"--array=0-2%3".to_string()));
    }

    #[test]
    fn squeue_and_scontrol_output_reads_back_by_task() {
        assert_eq!(parse_job_id("4242\n"), Some("4242".into()));
        assert_eq!(parse_job_id("77;edemtest\n"), Some("77".into()));
        assert_eq!(parse_job_id("sbatch: error"), None);
        let q = parse_squeue("12_0|RUNNING\n12_3|PENDING\n13|COMPLETING\nnonsense\n14|FAILED\n");
        assert_eq!(q.len(), 3);
        assert_eq!(q["12_0"], Queued::Running);
        assert_eq!(q["12_3"], Queued::Pending);
        assert_eq!(q["13"], Queued::Running);
        let text = "JobId=21 ArrayJobId=20 ArrayTaskId=1 JobName=x JobState=FAILED Reason=NonZeroExitCode Dependency=(null) ExitCode=1:0\n\
                    JobId=20 ArrayJobId=20 ArrayTaskId=0 JobName=x JobState=COMPLETED Reason=None ExitCode=0:0\n\
                    JobId=30 JobName=y JobState=CANCELLED Reason=None ExitCode=0:15\n";
        let e = parse_scontrol(text);
        assert_eq!(e["20_1"].state, "FAILED");
        assert_eq!(e["20_1"].exit_code, 1);
        assert_eq!(e["20_0"].state, "COMPLETED");
        assert_eq!(e["30"].signal, 15);
    }

    #[test]
    fn slurm_time_limits_are_checked() {
        for ok in ["30", "30:00", "1:00:00", "2-12", "2-12:30", "2-12:30:00"] {
            assert!(check_time(ok).is_ok(), "{ok}");
        }
        for bad in ["", "1h", "1:2:3:4", "-5", "2-", "a-1", "1.5"] {
            assert!(check_time(bad).is_err(), "{bad}");
        }
    }
}
