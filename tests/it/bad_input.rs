//! The bad-input corpus: every file in tests/bad_pipelines/ must make `edem-pipe run` exit 2
//! with its message (file:line:column, stage, field, what is wrong), within a bounded time,
//! and write nothing into the cache.

use std::path::Path;
use std::time::{Duration, Instant};

use crate::support::Project;

#[test]
fn every_bad_pipeline_exits_2_with_its_message_and_writes_nothing() {
    let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_pipelines");
    let expected = std::fs::read_to_string(corpus.join("expected.tsv")).unwrap();
    let mut listed = Vec::new();
    let p = Project::new("bad");
    for line in expected
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
    {
        let mut parts = line.splitn(3, '\t');
        let (file, position, fragment) = (
            parts.next().unwrap(),
            parts.next().unwrap(),
            parts.next().unwrap(),
        );
        listed.push(file.to_string());
        let text = std::fs::read_to_string(corpus.join(file)).unwrap();
        let path = format!("pipelines/{file}");
        p.write(&path, &text);
        let started = Instant::now();
        let r = p.run(&["run", &path]);
        assert!(
            started.elapsed() < Duration::from_secs(10),
            "{file}: took {:?}",
            started.elapsed()
        );
        assert_eq!(r.code, 2, "{file}: {}", r.describe());
        let prefix = if position == "-" {
            format!("error: {path}: ")
        } else {
            format!("error: {path}:{position}: ")
        };
        assert!(
            r.stderr.starts_with(&prefix),
            "{file}: expected '{prefix}...'\n{}",
            r.describe()
        );
        assert!(
            r.stderr.contains(fragment),
            "{file}: expected '{fragment}'\n{}",
            r.describe()
        );
        assert!(!r.stderr.contains("panicked"), "{file}: {}", r.describe());
        assert!(
            !p.cache().exists(),
            "{file}: a bad pipeline wrote into the cache"
        );
        assert!(
            !p.dir.join("results").exists(),
            "{file}: a bad pipeline wrote results"
        );
    }
    let mut files: Vec<String> = std::fs::read_dir(&corpus)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".yaml"))
        .collect();
    files.sort();
    listed.sort();
    assert_eq!(
        files, listed,
        "every corpus file is listed in expected.tsv, and only those"
    );
    assert!(files.len() >= 25);
}

#[test]
fn bad_command_lines_exit_2() {
    let p = Project::new("badcli");
    p.write("pipelines/demo.yaml", crate::support::DEMO);
    let cases: [(&[&str], &str); 4] = [
        (&["run"], "PIPELINE"),
        (&["run", "pipelines/missing.yaml"], "cannot read"),
        (
            &["run", "pipelines/demo.yaml", "--only", "bond"],
            "--only bond: no such stage; did you mean 'bonds'?",
        ),
        (&["frobnicate"], "unrecognized subcommand"),
    ];
    for (args, fragment) in cases {
        let r = p.run(args);
        assert_eq!(r.code, 2, "{}", r.describe());
        assert!(
            r.stderr.contains(fragment),
            "expected '{fragment}': {}",
            r.describe()
        );
    }
    assert!(!p.cache().exists());
}

/// The size limit holds while reading: an endless or sparse input is refused after at most
/// 1 MiB read (a 1 GiB sparse file used to cost 1 GB; `status /dev/zero` grew to 4 GB).
#[test]
fn endless_huge_and_non_files_are_refused_without_reading_them_whole() {
    let p = Project::new("huge-inputs");
    let sparse = p.dir.join("pipelines/sparse.yaml");
    std::fs::File::create(&sparse)
        .unwrap()
        .set_len(1 << 30)
        .unwrap();
    for (input, fragment) in [
        (
            "/dev/zero",
            "the file is at least 1048577 bytes, more than the 1048576",
        ),
        (
            "pipelines/sparse.yaml",
            "the file is 1073741824 bytes, more than the 1048576",
        ),
        ("pipelines", "is a directory, not a pipeline file"),
    ] {
        for verb in ["run", "status"] {
            let started = Instant::now();
            let r = p.run(&[verb, input]);
            assert!(started.elapsed() < Duration::from_secs(5), "{input}");
            assert_eq!(r.code, 2, "{}", r.describe());
            assert!(r.stderr.contains(fragment), "{}", r.describe());
        }
    }
    assert!(!p.cache().exists() && !p.dir.join("results").exists());
}
