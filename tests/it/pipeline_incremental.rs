//! Incremental reruns: only what an edit affects runs again, and the tool says why, in the
//! user's words.

use crate::support::{DEMO, Project};

#[test]
fn first_run_runs_everything_and_the_second_takes_everything_from_the_cache() {
    let p = Project::new("first");
    p.write("pipelines/demo.yaml", DEMO);
    let first = p.ok(&["run", "pipelines/demo.yaml"]);
    for stage in ["fault", "crust", "bonds"] {
        assert_eq!(first.status(stage), "ran", "{}", first.describe());
    }
    assert!(first.stdout.contains("(new)"));
    assert_eq!(p.objects().len(), 3);
    let second = p.ok(&["run", "pipelines/demo.yaml"]);
    for stage in ["fault", "crust", "bonds"] {
        assert_eq!(second.status(stage), "cached", "{}", second.describe());
    }
    assert!(
        p.dir
            .join("results/demo/bonds/pore_springs.parquet")
            .is_file()
    );
}

#[test]
fn editing_a_leaf_reruns_only_it_and_says_why() {
    let p = Project::new("leaf");
    p.write("pipelines/demo.yaml", DEMO);
    p.ok(&["run", "pipelines/demo.yaml"]);
    p.write(
        "pipelines/demo.yaml",
        &DEMO.replace("alpha: 1.1", "alpha: 1.05"),
    );
    let r = p.ok(&["run", "pipelines/demo.yaml"]);
    assert_eq!(r.status("bonds"), "ran");
    assert_eq!(r.status("fault"), "cached");
    assert_eq!(r.status("crust"), "cached");
    assert!(
        r.stdout
            .contains("(alpha 1.1 -> 1.05 at pipelines/demo.yaml:22:5)"),
        "{}",
        r.describe()
    );
}

#[test]
fn editing_upstream_reruns_it_and_its_descendants_not_its_siblings() {
    let p = Project::new("upstream");
    p.write("pipelines/demo.yaml", DEMO);
    p.ok(&["run", "pipelines/demo.yaml"]);
    p.write(
        "pipelines/demo.yaml",
        &DEMO.replace("columns: 40", "columns: 41"),
    );
    let r = p.ok(&["run", "pipelines/demo.yaml"]);
    assert_eq!(r.status("fault"), "ran");
    assert_eq!(r.status("bonds"), "ran");
    assert_eq!(r.status("crust"), "cached");
    assert!(
        r.stdout
            .contains("(columns 40 -> 41 at pipelines/demo.yaml:11:5)"),
        "{}",
        r.describe()
    );
    assert!(
        r.stdout.contains("upstream fault changed"),
        "{}",
        r.describe()
    );
}

#[test]
fn editing_a_shared_material_reruns_the_stages_that_use_it() {
    let p = Project::new("material");
    p.write("pipelines/demo.yaml", DEMO);
    p.ok(&["run", "pipelines/demo.yaml"]);
    let edited = DEMO.replace(
        "    preset: paper-table-6-1\n",
        "    preset: paper-table-6-1\n    mu: 0.6\n",
    );
    p.write("pipelines/demo.yaml", &edited);
    let r = p.ok(&["run", "pipelines/demo.yaml"]);
    for stage in ["fault", "crust", "bonds"] {
        assert_eq!(r.status(stage), "ran", "{}", r.describe());
    }
    assert!(
        r.stdout
            .contains("(mu 2.0 -> 0.6 in material 'rock' at pipelines/demo.yaml:6:5)"),
        "{}",
        r.describe()
    );
}

#[test]
fn an_edit_of_beta_is_explained_as_beta_with_its_material_and_position() {
    let p = Project::new("beta");
    let with_beta = DEMO.replace(
        "    preset: paper-table-6-1\n",
        "    preset: paper-table-6-1\n    beta: 1.1\n",
    );
    p.write("pipelines/demo.yaml", &with_beta);
    p.ok(&["run", "pipelines/demo.yaml"]);
    p.write(
        "pipelines/demo.yaml",
        &with_beta.replace("beta: 1.1", "beta: 1.05"),
    );
    let r = p.ok(&["run", "pipelines/demo.yaml"]);
    let line = r.stdout.lines().find(|l| l.starts_with("fault ")).unwrap();
    assert!(
        line.ends_with("(beta 1.1 -> 1.05 in material 'rock' at pipelines/demo.yaml:6:5)"),
        "{}",
        r.describe()
    );
    assert!(!r.stdout.contains("critical_strain"), "{}", r.describe());
    // written inline under its long name, it is spelt that way
    let inline = DEMO.replace(
        "    material: rock\n    rows: 5",
        "    material: {preset: paper-table-6-1, critical_strain: 1.1}\n    rows: 5",
    );
    p.write("pipelines/demo.yaml", &inline);
    p.ok(&["run", "pipelines/demo.yaml"]);
    p.write(
        "pipelines/demo.yaml",
        &inline.replace("critical_strain: 1.1", "critical_strain: 1.2"),
    );
    let r = p.ok(&["run", "pipelines/demo.yaml"]);
    assert!(
        r.stdout
            .contains("(material.critical_strain 1.1 -> 1.2 at pipelines/demo.yaml:9:41)"),
        "{}",
        r.describe()
    );
}

#[test]
fn an_edit_of_a_default_is_explained_at_the_default() {
    let p = Project::new("default-dt");
    let text = "pipeline: d\nseed: 1\ndefaults:\n  dt: 1.0e-4\nmaterials:\n  rock: {preset: paper-table-6-1}\nstages:\n  fault: {kind: lattice, material: rock, rows: 3, columns: 8, radius: 2.5}\n  bonds: {kind: bond, needs: fault}\n  press:\n    kind: press\n    needs: bonds\n    displacement: -0.01\n    rate: 0.5\n    rest: {damping: 20.0, speed: 0.004, min_time: 0.0, max_time: 5.0}\n";
    p.write("pipelines/d.yaml", text);
    p.ok(&["run", "pipelines/d.yaml", "--quiet"]);
    p.write(
        "pipelines/d.yaml",
        &text.replace("dt: 1.0e-4", "dt: 5.0e-5"),
    );
    let r = p.ok(&["run", "pipelines/d.yaml", "--dry-run"]);
    assert!(
        r.stdout.contains("would run  ")
            && r.stdout
                .contains("defaults.dt 0.0001 -> 5e-5 at pipelines/d.yaml:4:3"),
        "{}",
        r.describe()
    );
}

#[test]
fn reformatting_reordering_and_comments_rerun_nothing() {
    let p = Project::new("format");
    p.write("pipelines/demo.yaml", DEMO);
    p.ok(&["run", "pipelines/demo.yaml"]);
    let reformatted = "\
# the same pipeline, written differently
seed: 7            # keys in another order
pipeline: demo
stages:
  bonds: {kind: bond, needs: fault, alpha: 1.10}
  crust:
    height: 50.0
    width: 100
    count: 300
    material: rock
    kind: packing
  fault:
    radius: 2.50
    columns: 40
    rows: 5
    material: rock   # a comment
    kind: lattice
materials:
  rock: {preset: paper-table-6-1}
";
    p.write("pipelines/demo.yaml", reformatted);
    let r = p.ok(&["run", "pipelines/demo.yaml"]);
    for stage in ["fault", "crust", "bonds"] {
        assert_eq!(r.status(stage), "cached", "{}", r.describe());
    }
}

#[test]
fn reverting_an_edit_brings_the_earlier_result_back_from_the_cache() {
    let p = Project::new("revert");
    p.write("pipelines/demo.yaml", DEMO);
    p.ok(&["run", "pipelines/demo.yaml"]);
    p.write("pipelines/demo.yaml", &DEMO.replace("rows: 5", "rows: 6"));
    p.ok(&["run", "pipelines/demo.yaml"]);
    p.write("pipelines/demo.yaml", DEMO);
    let r = p.ok(&["run", "pipelines/demo.yaml"]);
    for stage in ["fault", "crust", "bonds"] {
        assert_eq!(r.status(stage), "cached", "{}", r.describe());
    }
    assert_eq!(p.objects().len(), 5, "two stages had a second version");
}

#[test]
fn an_upstream_rerun_with_identical_outputs_reruns_nothing_downstream() {
    let p = Project::new("identical");
    p.write("pipelines/demo.yaml", DEMO);
    p.ok(&["run", "pipelines/demo.yaml"]);
    let r = p.ok(&["run", "pipelines/demo.yaml", "--force", "fault"]);
    assert_eq!(r.status("fault"), "ran");
    assert!(r.stdout.contains("forced"));
    assert_eq!(
        r.status("bonds"),
        "cached",
        "same tables, same downstream key: {}",
        r.describe()
    );
}

#[test]
fn two_pipelines_with_an_identical_stage_share_one_object() {
    let p = Project::new("share");
    p.write("pipelines/demo.yaml", DEMO);
    let other = DEMO
        .replace("pipeline: demo", "pipeline: other")
        .replace("count: 300", "count: 301");
    p.write("pipelines/other.yaml", &other);
    p.ok(&["run", "pipelines/demo.yaml"]);
    let r = p.ok(&["run", "pipelines/other.yaml"]);
    assert_eq!(
        r.status("fault"),
        "cached",
        "the fault stage is the same object: {}",
        r.describe()
    );
    assert_eq!(r.status("bonds"), "cached");
    assert_eq!(r.status("crust"), "ran");
    assert_eq!(p.objects().len(), 4);
}

#[test]
fn only_runs_the_stage_and_what_it_needs_and_status_runs_nothing() {
    let p = Project::new("only");
    p.write("pipelines/demo.yaml", DEMO);
    let s = p.ok(&["status", "pipelines/demo.yaml"]);
    assert_eq!(s.status("fault"), "would run");
    assert!(p.objects().is_empty(), "status writes nothing");
    let r = p.ok(&["run", "pipelines/demo.yaml", "--only", "bonds"]);
    assert_eq!(r.status("fault"), "ran");
    assert_eq!(r.status("bonds"), "ran");
    assert!(!r.stdout.contains("crust"), "{}", r.describe());
}

#[test]
fn the_same_seed_gives_the_same_bytes_and_another_seed_another_packing() {
    let p = Project::new("seed");
    p.write("pipelines/demo.yaml", DEMO);
    p.ok(&[
        "run",
        "pipelines/demo.yaml",
        "--cache",
        "c1",
        "--threads",
        "1",
    ]);
    p.ok(&[
        "run",
        "pipelines/demo.yaml",
        "--cache",
        "c2",
        "--threads",
        "2",
    ]);
    let hash = |cache: &str| {
        let dir = p.dir.join(cache).join("objects");
        let mut all = Vec::new();
        for prefix in std::fs::read_dir(dir).unwrap().flatten() {
            for o in std::fs::read_dir(prefix.path()).unwrap().flatten() {
                for f in std::fs::read_dir(o.path()).unwrap().flatten() {
                    if f.path().extension().is_some_and(|x| x == "parquet") {
                        all.push((
                            o.file_name(),
                            f.file_name(),
                            std::fs::read(f.path()).unwrap(),
                        ));
                    }
                }
            }
        }
        all.sort();
        all
    };
    assert_eq!(
        hash("c1"),
        hash("c2"),
        "same keys, same bytes, whatever the thread count"
    );
    p.write("pipelines/demo.yaml", &DEMO.replace("seed: 7", "seed: 8"));
    let r = p.ok(&["run", "pipelines/demo.yaml", "--cache", "c1"]);
    assert_eq!(r.status("crust"), "ran", "the packing draws random numbers");
    assert!(r.stdout.contains("seed changed"), "{}", r.describe());
    assert_eq!(r.status("fault"), "cached", "the lattice does not");
}

#[test]
fn moving_the_project_keeps_its_cache_valid() {
    let p = Project::new("move-from");
    p.write("pipelines/demo.yaml", DEMO);
    p.ok(&["run", "pipelines/demo.yaml"]);
    let moved = Project::new("move-to");
    std::fs::remove_dir_all(&moved.dir).unwrap();
    std::fs::rename(&p.dir, &moved.dir).unwrap();
    let r = moved.ok(&["run", "pipelines/demo.yaml"]);
    for stage in ["fault", "crust", "bonds"] {
        assert_eq!(
            r.status(stage),
            "cached",
            "no absolute path or mtime is in a key: {}",
            r.describe()
        );
    }
}

#[test]
fn the_cache_directory_comes_from_the_option_then_the_environment() {
    let p = Project::new("env");
    p.write("pipelines/demo.yaml", DEMO);
    let out = p
        .command(&["run", "pipelines/demo.yaml", "--quiet"])
        .env("EDEM_PIPE_CACHE", p.dir.join("from-env"))
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(p.dir.join("from-env/objects").is_dir());
    assert!(!p.cache().exists(), "the default cache was not used");
    p.ok(&[
        "run",
        "pipelines/demo.yaml",
        "--cache",
        "from-option",
        "--quiet",
    ]);
    assert!(p.dir.join("from-option/objects").is_dir());
}

#[test]
fn independent_stages_run_together_with_jobs_and_give_the_same_objects() {
    let p = Project::new("jobs");
    p.write("pipelines/demo.yaml", DEMO);
    p.ok(&[
        "run",
        "pipelines/demo.yaml",
        "--jobs",
        "3",
        "--cache",
        "parallel",
    ]);
    p.ok(&[
        "run",
        "pipelines/demo.yaml",
        "--jobs",
        "1",
        "--cache",
        "serial",
    ]);
    let keys = |c: &str| {
        let mut k: Vec<_> = std::fs::read_dir(p.dir.join(c).join("objects"))
            .unwrap()
            .flatten()
            .flat_map(|d| {
                std::fs::read_dir(d.path())
                    .unwrap()
                    .flatten()
                    .map(|o| o.file_name())
            })
            .collect();
        k.sort();
        k
    };
    assert_eq!(keys("parallel"), keys("serial"));
    assert_eq!(keys("serial").len(), 3);
}
