//! A rupture says what happened (issue 12): it reached the end, it stopped near the end
//! columns (an end effect), it arrested inside the model, or the duration ended while it was
//! still cracking. Each on a short fault (300 m), from one shared critical state; and the
//! critical values found statically beside the ramp.

use crate::support::{Project, short_fault};
use edem_pipe::tables::summary::{number, text};
use edem_pipe::tables::{Table, read_parquet};

const OUTCOMES_STAGES: &str = "  static:
    kind: critical
    needs: shear
    apply: [beta, cohesion]
    method: static
  side-by-side:
    kind: critical
    needs: shear
    apply: [beta]
    method: both
    cohesion_otherwise: 5.0e9
  whole:
    kind: rupture
    needs: critical
    incite: {x: 0, z: 0, count: 3}
    limits: {duration: 0.5, quiet_time: 0.05}
  short:
    kind: rupture
    needs: critical
    incite: {x: 0, z: 0, count: 3}
    limits: {duration: 0.03, quiet_time: 0.05}
  stopped:
    kind: rupture
    needs: critical
    incite: {x: 0, z: 0, count: 3}
    limits: {duration: 0.5, quiet_time: 0.05}
    barrier: {start: 150, factor: 1.3, scale: [cohesion, beta]}
  near-end:
    kind: rupture
    needs: critical
    incite: {x: 0, z: 0, count: 3}
    limits: {duration: 0.5, quiet_time: 0.05}
    barrier: {start: 265, factor: 1.3, scale: [cohesion, beta]}
";

fn summaries() -> &'static Project {
    static RUN: std::sync::OnceLock<Project> = std::sync::OnceLock::new();
    RUN.get_or_init(|| {
        let p = Project::new("rupture-outcomes");
        p.write("outcomes.yaml", &short_fault("outcomes", OUTCOMES_STAGES));
        p.ok(&["run", "outcomes.yaml", "--jobs", "2"]);
        p
    })
}

fn summary(stage: &str) -> Table {
    let path = summaries()
        .dir
        .join(format!("results/outcomes/{stage}/summary.parquet"));
    Table::new("summary", read_parquet(&path).unwrap())
}

/// The four yes/no columns, in the order reached_end, end_effect, arrested, time_limit.
fn flags(s: &Table) -> [String; 4] {
    ["reached_end", "end_effect", "arrested", "time_limit"].map(|n| text(s, n))
}

#[test]
fn a_front_that_crosses_the_fault_reached_the_end() {
    let s = summary("whole");
    assert_eq!(text(&s, "outcome"), "reached_end");
    assert_eq!(flags(&s), ["yes", "no", "no", "no"]);
    assert!(number(&s, "end_distance_m") <= number(&s, "reached_within_m"));
    assert!(number(&s, "arrest_x_m").is_nan());
}

#[test]
fn a_run_ended_by_its_duration_is_a_time_limit_never_an_arrest() {
    let s = summary("short");
    assert_eq!(text(&s, "stopped"), "duration reached");
    assert_eq!(text(&s, "outcome"), "time_limit");
    assert_eq!(flags(&s), ["no", "no", "no", "yes"]);
    assert!(text(&s, "warning").contains("limits.duration"));
    // it got somewhere, but not to the end: 0.03 s at about 2.6 km/s is about 80 m
    let x = number(&s, "front_x_m");
    assert!((20.0..200.0).contains(&x), "{x}");
    assert!(number(&s, "arrest_x_m").is_nan());
}

#[test]
fn a_front_stopped_by_a_barrier_inside_the_model_arrested_there() {
    let s = summary("stopped");
    assert_eq!(text(&s, "stopped"), "no crack for quiet_time");
    assert_eq!(text(&s, "outcome"), "arrested");
    assert_eq!(flags(&s), ["no", "no", "yes", "no"]);
    let x = number(&s, "arrest_x_m");
    assert!((140.0..155.0).contains(&x), "arrested at {x} m");
    assert!(number(&s, "end_distance_m") > number(&s, "end_zone_m"));
}

#[test]
fn a_front_stopped_next_to_the_end_columns_is_an_end_effect() {
    let s = summary("near-end");
    assert_eq!(text(&s, "outcome"), "end_effect");
    assert_eq!(flags(&s), ["yes", "yes", "no", "no"]);
    let d = number(&s, "end_distance_m");
    assert!(d > number(&s, "reached_within_m") && d <= number(&s, "end_zone_m"));
    assert_eq!(
        number(&s, "end_zone_m"),
        50.0,
        "ten 5 m spacings by default"
    );
}

#[test]
fn the_static_method_hands_on_the_demand_at_rest_exactly_and_the_ramp_meets_it() {
    let s = summary("static");
    assert_eq!(text(&s, "method"), "static demand of the state at rest");
    assert_eq!(
        number(&s, "beta_handed_on"),
        number(&s, "beta_demand_at_rest")
    );
    assert_eq!(
        number(&s, "cohesion_handed_on_n"),
        number(&s, "cohesion_demand_at_rest_n")
    );
    assert!(number(&s, "beta_cr").is_nan(), "no ramp ran");
    let both = summary("side-by-side");
    // the ramp lowers beta by (beta - 1)/1e4 per step: it meets the static demand to that
    let ratio = number(&both, "beta_ramp_over_static");
    assert!((ratio - 1.0).abs() < 2e-3, "{ratio}");
    assert_eq!(number(&both, "beta_handed_on"), number(&both, "beta_cr"));
}
