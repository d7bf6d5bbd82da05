//! The crust-fracture experiments of sections 4 and 5 as pipelines/paper.yaml runs them: what
//! must hold of them (issue 5), checked on the one run of the real pipeline the tests share
//! (`support::paper`).

use crate::support::paper;
use edem_pipe::tables::summary::{number, text};
use edem_pipe::tables::{Table, read_parquet};

fn summary(stage: &str) -> Table {
    let path = paper()
        .dir
        .join(format!("results/paper/{stage}/summary.parquet"));
    Table::new("summary", read_parquet(&path).unwrap())
}

#[test]
fn the_packing_and_its_compression_give_a_dense_assembly_of_the_papers_size() {
    let s = summary("crust");
    assert_eq!(number(&s, "inner_elements"), 1800.0);
    assert_eq!(number(&s, "frame_elements"), 166.0);
    let c = summary("compress");
    assert!((number(&c, "inner_width_m") - 400.0).abs() < 1.0);
    assert!((number(&c, "inner_height_m") - 200.0).abs() < 1.0);
    let phi = number(&c, "packing_fraction");
    assert!((0.78..0.86).contains(&phi), "packing fraction {phi}");
    assert!(number(&c, "coordination_number") > 3.0);
    assert!((number(&c, "wall_radius_m") - 2.5).abs() < 1e-9);
    // pressed from all sides: every wall pushes back
    assert!(number(&c, "confining_stress_x_n_per_m") > 0.0);
    assert!(number(&c, "confining_stress_z_n_per_m") > 0.0);
}

#[test]
fn the_shear_box_cracks_along_a_diagonal_with_stick_slip_and_dilatation() {
    let s = summary("shear-box");
    assert!(number(&s, "cracks") > 100.0);
    assert!(number(&s, "force_drops") >= 3.0);
    assert_eq!(text(&s, "area_falls_then_rises"), "yes");
    assert!(number(&s, "area_min_m2") < number(&s, "area_start_m2"));
    let angle = number(&s, "crack_axis_deg");
    let diagonal = number(&s, "box_diagonal_deg");
    assert!(
        (angle.abs() - diagonal).abs() < 10.0,
        "crack axis {angle} deg, diagonal {diagonal} deg"
    );
    let b = number(&s, "event_size_exponent");
    assert!(b.is_finite() && b > 1.0, "{b}");
}

#[test]
fn the_pre_strained_models_base_shear_drops_once_cracks_appear() {
    let pre = summary("preshear-base");
    assert_eq!(number(&pre, "cracks"), 0.0);
    let c = summary("crust-critical");
    assert!((number(&c, "beta_cr") - number(&c, "beta_demand_at_rest")).abs() < 1e-4);
    let f = summary("fracture-by-beta");
    assert!(number(&f, "cracks") > 100.0);
    assert!(number(&f, "base_shear_drop_fraction") > 0.1);
    // the near-field displacement histories are not linear ramps
    for line in 1..=7 {
        assert!(
            number(&f, &format!("line{line}_ramp_r2")) < 0.99,
            "line {line}"
        );
    }
}
