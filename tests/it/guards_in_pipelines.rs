//! Guards in a pipeline: a stage that a guard stops fails (exit 1) with the diagnosis, writes
//! its last good state to the diagnostic folder and nothing into the cache; a model that starts
//! with deep overlaps is refused before its first step; every dynamic stage reports its energy
//! balance.

use crate::support::Project;

fn pipeline(spacing: f64, displacement: f64, rate: f64) -> String {
    pipeline_with(spacing, displacement, rate, "dt: 5.0e-5")
}

fn pipeline_with(spacing: f64, displacement: f64, rate: f64, defaults: &str) -> String {
    format!(
        "pipeline: hard\nseed: 1\ndefaults: {{{defaults}}}\nmaterials:\n  rock: {{preset: paper-table-6-1}}\nstages:\n  \
         fault: {{kind: lattice, material: rock, rows: 5, columns: 30, radius: 2.5, spacing: {spacing}}}\n  \
         bonds: {{kind: bond, needs: fault, alpha: 1.1}}\n  \
         press:\n    kind: press\n    needs: bonds\n    displacement: {displacement}\n    rate: {rate}\n    \
         rest: {{damping: 50.0, speed: 4.0e-3, min_time: 0.05, max_time: 5.0}}\n"
    )
}

#[test]
fn a_stage_a_guard_stops_fails_with_the_diagnosis_and_its_last_good_state_and_is_not_cached() {
    let p = Project::new("guard-stop");
    // 1e4 m/s at dt 5e-5: the bottom row moves 0.5 m, 20% of its radius, in each of 280 steps.
    p.write("pipelines/hard.yaml", &pipeline(5.0, -140.0, 1.0e4));
    let r = p.run(&["run", "pipelines/hard.yaml"]);
    assert_eq!(r.code, 1, "{}", r.describe());
    let all = format!("{}{}", r.stdout, r.stderr);
    for fragment in [
        "press: guard 'step displacement' stopped the run at step 256",
        "moved 5.0000e-1 m in one step, 20.0% of its radius",
        "the support is driven too fast",
        "Its last good state is in",
        "nothing was written to the cache",
    ] {
        assert!(
            all.contains(fragment),
            "lacks '{fragment}':\n{}",
            r.describe()
        );
    }
    let diagnostics = p.cache().join("diagnostics/hard/press");
    for file in [
        "elements.parquet",
        "pore_springs.parquet",
        "clock.parquet",
        "diagnosis.txt",
    ] {
        assert!(
            diagnostics.join(file).is_file(),
            "{file} missing:\n{}",
            p.listing()
        );
    }
    let text = std::fs::read_to_string(diagnostics.join("diagnosis.txt")).unwrap();
    assert!(text.contains("guard 'step displacement'"), "{text}");
    // fault and bonds are objects; press is not
    assert_eq!(p.objects().len(), 2, "{}", p.listing());
    assert!(p.temps().is_empty(), "no temporary left behind");
    // the last good state is the model as it was at the check before: step 0, before the drive
    let clock = edem_pipe::tables::read_parquet(&diagnostics.join("clock.parquet")).unwrap();
    assert_eq!(clock.num_rows(), 1);
}

#[test]
fn a_model_that_starts_with_deep_overlaps_is_refused_before_its_first_step() {
    let p = Project::new("guard-overlap");
    // spacing 4 m for radius 2.5 m: neighbours overlap by 1 m, 40% of the radius
    p.write("pipelines/hard.yaml", &pipeline(4.0, -0.05, 0.1));
    let r = p.run(&["run", "pipelines/hard.yaml"]);
    assert_eq!(r.code, 1, "{}", r.describe());
    let all = format!("{}{}", r.stdout, r.stderr);
    for fragment in [
        "press: refused before the first step: guard 'overlap'",
        "overlap by 40.0% of the smaller radius (the limit is 20.0% before the first step)",
        "the initial placement overlaps",
    ] {
        assert!(
            all.contains(fragment),
            "lacks '{fragment}':\n{}",
            r.describe()
        );
    }
    assert_eq!(p.objects().len(), 2, "{}", p.listing());
}

#[test]
fn a_dynamic_stage_reports_its_energy_balance_and_guard_checks() {
    let p = Project::new("guard-ledger");
    p.write("pipelines/hard.yaml", &pipeline(5.0, -0.05, 0.1));
    p.ok(&["run", "pipelines/hard.yaml"]);
    let summary = p.dir.join("results/hard/press/summary.parquet");
    let batch = edem_pipe::tables::read_parquet(&summary).unwrap();
    let number = |name: &str| {
        let column = batch
            .column_by_name(name)
            .unwrap_or_else(|| panic!("no column {name}"));
        column
            .as_any()
            .downcast_ref::<arrow_array::Float64Array>()
            .map(|a| a.value(0))
            .or_else(|| {
                column
                    .as_any()
                    .downcast_ref::<arrow_array::Int64Array>()
                    .map(|a| a.value(0) as f64)
            })
            .unwrap()
    };
    let work = number("energy_work_in_j");
    let error = number("energy_balance_error_relative");
    eprintln!(
        "press: work in {work:.4e} J, stored {:.4e} J, dissipated {:.4e} J, relative balance \
         error {error:.3e}",
        number("energy_stored_j"),
        number("energy_dissipated_j")
    );
    assert!(work > 0.0, "pulling the bottom down does work");
    assert!(error.abs() < 0.01, "balance error {error:e}");
    assert!(number("guard_checks") > 10.0);
    assert_eq!(number("elements_outside_domain"), 0.0);
}

#[test]
fn a_pipeline_can_turn_the_ledger_off_and_the_model_moves_the_same() {
    let on = Project::new("ledger-on");
    on.write("pipelines/hard.yaml", &pipeline(5.0, -0.05, 0.1));
    on.ok(&["run", "pipelines/hard.yaml"]);
    let off = Project::new("ledger-off");
    off.write(
        "pipelines/hard.yaml",
        &pipeline_with(5.0, -0.05, 0.1, "dt: 5.0e-5, energy_ledger: false"),
    );
    off.ok(&["run", "pipelines/hard.yaml"]);
    let read = |p: &Project, table: &str| {
        edem_pipe::tables::read_parquet(&p.dir.join(format!("results/hard/press/{table}.parquet")))
            .unwrap()
    };
    // The same columns; the provenance (key, params) differs, as it should.
    assert_eq!(
        read(&on, "elements").columns(),
        read(&off, "elements").columns(),
        "the ledger only watches"
    );
    let summary = read(&off, "summary");
    assert!(summary.column_by_name("energy_stored_j").is_none());
    assert!(
        summary.column_by_name("guard_checks").is_some(),
        "the guards still run"
    );
    assert!(
        read(&on, "summary")
            .column_by_name("energy_stored_j")
            .is_some()
    );
}

#[test]
fn a_guard_names_the_limit_that_relaxes_it_and_that_limit_relaxes_it() {
    let p = Project::new("guard-relax");
    p.write("pipelines/hard.yaml", &pipeline(5.0, -140.0, 1.0e4));
    let r = p.run(&["run", "pipelines/hard.yaml"]);
    assert_eq!(r.code, 1, "{}", r.describe());
    assert!(
        r.stderr
            .contains("`guards: {step_fraction: ...}` in the stage")
            && r.stderr.contains("relaxes it (now 0.1)"),
        "{}",
        r.describe()
    );
    // 20% of the radius per step passes a limit of 30%: that guard no longer stops it
    let relaxed = pipeline(5.0, -140.0, 1.0e4).replace(
        "    rate: 10000\n",
        "    rate: 10000\n    guards: {step_fraction: 0.3}\n",
    );
    assert_ne!(relaxed, pipeline(5.0, -140.0, 1.0e4), "the edit applies");
    p.write("pipelines/hard.yaml", &relaxed);
    let r = p.run(&["run", "pipelines/hard.yaml"]);
    assert!(
        !r.stderr.contains("guard 'step displacement'"),
        "{}",
        r.describe()
    );
}

#[test]
fn guard_limits_are_not_in_the_cache_key() {
    let p = Project::new("guard-key");
    let plain = pipeline(5.0, -0.05, 0.1);
    p.write("pipelines/hard.yaml", &plain);
    p.ok(&["run", "pipelines/hard.yaml"]);
    let relaxed = plain.replace(
        "    rate: 0.1\n",
        "    rate: 0.1\n    guards: {energy_margin: 0.5, overlap_fraction: 0.8}\n",
    );
    assert_ne!(relaxed, plain, "the edit applies");
    p.write("pipelines/hard.yaml", &relaxed);
    let r = p.ok(&["run", "pipelines/hard.yaml"]);
    assert!(
        r.stdout.contains("press") && !r.stdout.contains(" ran "),
        "{}",
        r.describe()
    );
}
