//! The rupture experiments of sections 6 and 7 as pipelines/paper.yaml runs them: what must
//! hold of them (issue 4), checked on the one run of the real pipeline the tests share
//! (`support::paper`).
//! Exact figures are pinned by the golden files; these are the qualitative results and the
//! pipeline's behaviour around them.

use crate::support::{PAPER, Project, from_paper, paper, stage_dir};
use edem_pipe::tables::summary::{number, text};
use edem_pipe::tables::{Table, read_parquet};

fn table(p: &Project, stage: &str, name: &str) -> Table {
    let path = p
        .dir
        .join(format!("results/paper/{}/{name}.parquet", stage_dir(stage)));
    let batch = read_parquet(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    Table::new(name, batch)
}

fn summary(stage: &str) -> Table {
    table(paper(), stage, "summary")
}

/// Vr of a case, 0 when it arrested before a steady part inside its barrier.
fn speed(stage: &str) -> f64 {
    let s = summary(stage);
    let v = number(&s, "rupture_velocity_m_per_s");
    if v.is_finite() { v } else { 0.0 }
}

#[test]
fn the_standard_case_crosses_the_whole_fault_at_a_steady_sub_p_speed() {
    let s = summary("standard");
    assert_eq!(text(&s, "reached_end"), "yes");
    let vr = number(&s, "rupture_velocity_m_per_s");
    assert!(number(&s, "rupture_velocity_relative_error") < 0.05);
    assert!(number(&s, "fit_points") >= 100.0);
    // the tool classifies the speed against the lattice's waves; here below P (measured), but
    // above the measured P speed in tension, the speed of the pore springs alone
    assert_eq!(
        text(&s, "regime"),
        "between the shear- and P-wave speeds, faster than the measured tensile P-wave speed"
    );
    assert!(vr < number(&s, "measured_p_compression_m_per_s"));
    assert!(vr > number(&s, "measured_p_tension_m_per_s"));
    assert!(vr < number(&s, "lattice_p_compression_m_per_s"));
    assert!(vr > number(&s, "lattice_s_compression_m_per_s"));
    // cracks by tension, as the paper attributes its speed to (C = 5e9 N is above the demand)
    assert!(number(&s, "tension_cracks") > 200.0);
    assert_eq!(number(&s, "shear_cracks"), 0.0);
}

#[test]
fn the_critical_beta_is_the_largest_stretch_at_rest_and_nothing_cracks_before_it() {
    let s = summary("fault-critical");
    let (ramp, demand) = (number(&s, "beta_cr"), number(&s, "beta_demand_at_rest"));
    // the ramp lowers beta by (1.10 - 1)/1e4 per step: it meets the static demand to that
    assert!((ramp - demand).abs() < 2e-5, "{ramp} vs {demand}");
    assert_eq!(number(&s, "beta_handed_on"), ramp);
    assert_eq!(number(&s, "cohesion_handed_on_n"), 5.0e9);
    assert!(number(&s, "cohesion_demand_at_rest_n") < 5.0e9);
    for stage in ["fault-press", "fault-preshear"] {
        assert_eq!(number(&summary(stage), "cracks"), 0.0, "{stage}");
    }
}

#[test]
fn for_every_barrier_reading_vr_does_not_rise_with_the_barrier_factor() {
    let standard = speed("standard");
    for reading in ["beta", "strain"] {
        let v: Vec<f64> = ["1.1", "1.2", "1.3"]
            .iter()
            .map(|f| speed(&format!("barrier[scale={reading},factor={f}]")))
            .collect();
        assert!(v[0] < standard, "{reading}: {v:?} against {standard}");
        assert!(v[0] >= v[1] && v[1] >= v[2], "{reading}: {v:?}");
    }
    // with tension cracks only, cohesion and friction angle cannot slow it
    let angle = speed("barrier-angle-130");
    assert!(
        (angle - standard).abs() < 0.01 * standard,
        "{angle} vs {standard}"
    );
}

#[test]
fn the_default_reading_slows_at_110_and_arrests_at_the_barrier_from_120() {
    let s110 = summary("barrier[scale=beta,factor=1.1]");
    assert!(speed("barrier[scale=beta,factor=1.1]") < speed("standard"));
    assert!(number(&s110, "front_reach_m") > 900.0);
    for stage in [
        "barrier[scale=beta,factor=1.2]",
        "barrier[scale=beta,factor=1.3]",
        "barrier-random[scale=beta]",
    ] {
        let s = summary(stage);
        assert_eq!(text(&s, "arrested"), "yes", "{stage}");
        let x = number(&s, "arrest_x_m");
        assert!((700.0..850.0).contains(&x), "{stage} arrested at {x} m");
    }
}

#[test]
fn the_110_barrier_is_not_called_an_arrest_it_crosses_the_barrier_to_the_end() {
    // the paper-literal law stopped it 20 m from the end columns, and that was called an arrest
    let s = summary("barrier[scale=beta,factor=1.1]");
    assert_eq!(text(&s, "stopped"), "no crack for quiet_time");
    assert_eq!(text(&s, "outcome"), "reached_end");
    assert_eq!(text(&s, "arrested"), "no");
    assert!(number(&s, "end_distance_m") <= number(&s, "reached_within_m"));
    for stage in [
        "barrier[scale=beta,factor=1.2]",
        "barrier[scale=beta,factor=1.3]",
        "barrier-random[scale=beta]",
    ] {
        let s = summary(stage);
        assert_eq!(text(&s, "outcome"), "arrested", "{stage}");
        assert!(number(&s, "end_distance_m") > number(&s, "end_zone_m"));
    }
}

#[test]
fn every_crack_is_logged_with_its_cause_and_the_front_table_advances() {
    let p = paper();
    let cracks = table(p, "standard", "cracks");
    let s = summary("standard");
    assert_eq!(cracks.batch.num_rows() as f64, number(&s, "cracks"));
    let front = table(p, "standard", "rupture_front");
    let floats = |t: &edem_pipe::tables::Table, name: &str| {
        t.batch
            .column_by_name(name)
            .unwrap()
            .as_any()
            .downcast_ref::<arrow_array::Float64Array>()
            .unwrap()
            .values()
            .to_vec()
    };
    let times = floats(&front, "time_since_incitation_s");
    assert!(times.windows(2).all(|w| w[0] <= w[1]));
    // The model's clock of the same advances: the incitation's time later, as in `cracks`.
    let clock = floats(&front, "time_s");
    let first_crack = floats(&cracks, "time_s")[0];
    let incited_at = clock[0] - times[0];
    assert!(
        clock
            .iter()
            .zip(&times)
            .all(|(c, t)| (c - t - incited_at).abs() < 1e-9)
    );
    assert!(
        first_crack >= incited_at - 1e-9,
        "{first_crack} {incited_at}"
    );
    assert!(front.batch.num_rows() > 250);
}

#[test]
fn a_far_second_crack_does_not_start_a_rupture_and_a_near_one_does() {
    let s = summary("second-crack");
    assert_eq!(text(&s, "first_crack_alone_propagated"), "no");
    let threshold = number(&s, "threshold_offset_elements");
    assert!((1.0..100.0).contains(&threshold), "{threshold}");
    assert_eq!(text(&s, "farther_offsets_do_not_propagate"), "yes");
    let trials = table(paper(), "second-crack", "trials");
    assert_eq!(trials.batch.num_rows(), 11);
}

#[test]
fn isolated_cracks_stay_isolated_until_a_weakened_trigger_starts_the_rupture() {
    for stage in ["crack-swarm", "crack-swarm-weakened"] {
        assert_eq!(
            text(&summary(stage), "pairs_stayed_isolated"),
            "yes",
            "{stage}"
        );
    }
    let s = summary("crack-swarm-weakened");
    assert!(number(&s, "cracks") > 100.0);
    // reactions of watched support elements rise before the cracked zone reaches them and drop
    assert!(number(&s, "watched_rise_then_drop") >= 2.0);
}

#[test]
fn the_summary_table_lists_every_case_beside_the_paper() {
    let md = std::fs::read_to_string(paper().dir.join("results/paper/summary.md")).unwrap();
    for case in [
        "standard (6.3.1)",
        "110% barrier, beta as written",
        "random barrier, strain to failure",
        "compressive pore springs (7.2)",
        "second crack (7.3.1)",
    ] {
        assert!(md.contains(case), "{case} missing from\n{md}");
    }
    assert!(md.contains("| 2.76 |"));
    let cases = table(paper(), "report", "cases");
    assert_eq!(cases.batch.num_rows(), 22);
}

#[test]
fn editing_one_barrier_factor_reruns_only_its_expansions_and_the_report() {
    let p = from_paper("paper-edit");
    // the factor in the matrix, and the report's two cases of it
    let edited = PAPER
        .replacen(
            "barrier.factor: [1.1, 1.2, 1.3]",
            "barrier.factor: [1.1, 1.25, 1.3]",
            1,
        )
        .replace(",factor=1.2]\"", ",factor=1.25]\"");
    assert_ne!(edited, PAPER);
    p.write("pipelines/paper.yaml", &edited);
    let r = p.ok(&["run", "pipelines/paper.yaml", "--only", "report"]);
    let ran: Vec<&str> = r
        .stdout
        .lines()
        .filter(|l| l.split_whitespace().nth(1) == Some("ran"))
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    assert_eq!(
        ran,
        [
            "barrier[scale=beta,factor=1.25]",
            "barrier[scale=strain,factor=1.25]",
            "report"
        ],
        "{}",
        r.describe()
    );
    // each new expansion says how it differs from its nearest one of the last run
    let line = r
        .stdout
        .lines()
        .find(|l| l.starts_with("barrier[scale=beta,factor=1.25]"))
        .unwrap();
    assert!(
        line.contains("new in the matrix: barrier.factor 1.2 -> 1.25")
            && line.contains("(from barrier[scale=beta,factor=1.2])"),
        "{line}"
    );
}

#[test]
fn a_rupture_gives_the_same_bytes_on_one_and_two_threads() {
    let p = from_paper("paper-threads");
    p.write("pipelines/paper.yaml", PAPER);
    let manifest = |p: &Project| {
        let link = p
            .dir
            .join("results/paper/barrier-random/scale=strain/manifest.json");
        let m: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(link).unwrap()).unwrap();
        m["outputs_sha256"].as_str().unwrap().to_string()
    };
    let stage = "barrier-random[scale=strain]";
    let args = [
        "run",
        "pipelines/paper.yaml",
        "--only",
        stage,
        "--force",
        stage,
    ];
    let r = p.ok(&[&args[..], &["--threads", "1"]].concat());
    assert_eq!(r.status(stage), "ran");
    let one = manifest(&p);
    let r = p.ok(&[&args[..], &["--threads", "2"]].concat());
    assert_eq!(r.status(stage), "ran");
    assert_eq!(one, manifest(&p));
}
