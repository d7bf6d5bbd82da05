//! Every figure kind drawn from a small known table: a picture that is not blank (coloured
//! pixels inside its panels, several colours), a title, axis labels with units, and a legend
//! wherever more than one series is drawn.

use serde_json::json;

use super::{FIGURES, Input, figure_kind};
use crate::report::chart::{Figure, GREY};
use crate::tables::{Table, TableBuilder};

fn draw(
    name: &str,
    tables: &[Table],
    upstream: &[(String, Vec<Table>)],
    params: serde_json::Value,
) -> Figure {
    let input = Input {
        stage: "test",
        tables,
        upstream,
        params: &params,
    };
    (figure_kind(name).expect("a kind").draw)(&input)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
        .unwrap_or_else(|| panic!("{name}: nothing drawn from a table with rows"))
}

/// Checks what every figure must hold; `x_unit` is the unit the first panel's x label names.
fn check(f: &Figure, x_unit: &str) {
    assert!(!f.title.is_empty() && !f.panels.is_empty(), "{}", f.name);
    for p in &f.panels {
        assert!(!p.title.is_empty(), "{}: a panel without a title", f.name);
        assert!(!p.y.label.is_empty(), "{}: no y label", f.name);
        let series = p.layers.iter().filter(|l| l.colour != GREY).count();
        let labelled = p.layers.iter().filter(|l| l.label.is_some()).count();
        assert!(
            series <= 1 || labelled >= 2,
            "{}: {series} series, {labelled} in the legend",
            f.name
        );
    }
    assert!(
        f.panels[0].x.label.ends_with(x_unit),
        "{}: x label '{}'",
        f.name,
        f.panels[0].x.label
    );
    let rgb = f.rgb().expect("drawn");
    let (w, h) = f.size();
    let px = |x: u32, y: u32| {
        let k = 3 * (y * w + x) as usize;
        (rgb[k], rgb[k + 1], rgb[k + 2])
    };
    let mut colours = std::collections::HashSet::new();
    let mut coloured_inside = 0;
    for y in (0..h).step_by(2) {
        for x in (0..w).step_by(2) {
            let (r, g, b) = px(x, y);
            colours.insert((r, g, b));
            let spread = r.max(g).max(b) - r.min(g).min(b);
            // inside a panel: away from its title, labels and margins
            let (cx, cy) = (x % 720, y % 500);
            if spread > 60 && (120..690).contains(&cx) && (50..420).contains(&cy) {
                coloured_inside += 1;
            }
        }
    }
    assert!(
        colours.len() >= 4,
        "{}: {} colours: blank",
        f.name,
        colours.len()
    );
    assert!(
        coloured_inside >= 20,
        "{}: {coloured_inside} coloured pixels in the plot area",
        f.name
    );
}

/// The legend entries of a figure's first panel.
fn labels(f: &Figure) -> Vec<&str> {
    f.panels[0]
        .layers
        .iter()
        .filter_map(|l| l.label.as_deref())
        .collect()
}

fn elements(n: u32) -> Table {
    let side = 4;
    TableBuilder::new("elements")
        .u32s("id", 0..n)
        .f64s("x", (0..n).map(|k| 10.0 * (k % side) as f64))
        .unit("m")
        .f64s("z", (0..n).map(|k| 10.0 * (k / side) as f64))
        .unit("m")
        .f64s("radius", (0..n).map(|k| 4.0 + 0.1 * k as f64))
        .unit("m")
        .strings(
            "element_group",
            (0..n).map(|k| if k % 5 == 0 { "wall" } else { "inner" }),
        )
        .build()
}

fn one(name: &str, column: &str, v: f64) -> Table {
    TableBuilder::new(name).f64s(column, [v]).build()
}

#[test]
fn every_kind_is_tested_here() {
    assert_eq!(FIGURES.len(), 15);
}

#[test]
fn a_calibration_draws_its_misfit_against_each_free_parameter() {
    let points = TableBuilder::new("calibration_points")
        .strings("phase", ["design", "design", "design", "refine"])
        .opt_strings(
            "reading",
            [Some("beta"), Some("strain"), Some("beta"), Some("strain")],
        )
        .meta("free_parameter", "choices")
        .opt_f64s("gain", [Some(0.5), Some(1.5), Some(2.5), Some(1.6)])
        .meta("free_parameter", "range")
        .opt_f64s("misfit", [Some(40.0), Some(3.0), None, Some(0.0)])
        .opt_bools(
            "reproduces_all",
            [Some(false), Some(false), None, Some(true)],
        )
        .build();
    let f = draw("calibration_misfit", &[points], &[], json!({}));
    check(&f, "reading");
    assert_eq!(f.panels.len(), 2, "one panel per free parameter");
    assert!(
        f.panels[0].title.contains("0 = beta, 1 = strain"),
        "{}",
        f.panels[0].title
    );
    assert!(f.panels[0].y.log && f.panels[0].y.label.starts_with("1 + misfit"));
    let gain = &f.panels[1];
    // the failed point (no misfit) is left out; the one that reproduces every target is ringed
    let drawn: usize = gain
        .layers
        .iter()
        .map(|l| match &l.mark {
            crate::report::chart::Mark::Points(p, _) => p.len(),
            _ => 0,
        })
        .sum();
    assert_eq!(drawn, 3 + 1);
    assert_eq!(
        gain.layers[0].label.as_deref(),
        Some("reproduces every target")
    );
    let none = Input {
        stage: "test",
        tables: &[],
        upstream: &[],
        params: &json!({}),
    };
    assert!(
        (figure_kind("calibration_misfit").unwrap().draw)(&none)
            .unwrap()
            .is_none()
    );
}

#[test]
fn a_crack_map_draws_tension_bold_and_shear_thin() {
    let cracks = TableBuilder::new("cracks")
        .f64s("time_s", [0.1, 0.2, 0.3, 0.4])
        .u32s("i", [0, 1, 4, 5])
        .u32s("j", [1, 2, 5, 6])
        .f64s("x_m", [5.0, 15.0, 5.0, 15.0])
        .f64s("z_m", [0.0, 0.0, 10.0, 10.0])
        .strings("cause", ["tension", "shear", "tension", "tension"])
        .build();
    let f = draw(
        "crack_map",
        &[cracks],
        &[("up".into(), vec![elements(16)])],
        json!({}),
    );
    assert_eq!(f.panels.len(), 4);
    let last = &f.panels[3].layers;
    let width = |c: &str| {
        last.iter()
            .find(|l| l.label.as_deref().is_some_and(|n| n.starts_with(c)))
            .map(|l| l.width)
    };
    assert_eq!((width("tension"), width("shear")), (Some(3), Some(1)));
    assert!(f.panels[3].title.contains("4 cracks") && f.panels[0].title.contains("1 cracks"));
    check(&f, "m");
}

#[test]
fn displacement_fields_draw_arrows() {
    let n = 8;
    let t = TableBuilder::new("displacements")
        .f64s(
            "time_since_shear_start_s",
            (0..2 * n).map(|k| if k < n { 1.0 } else { 2.0 }),
        )
        .u32s("id", (0..2 * n).map(|k| k % n))
        .f64s("x_m", (0..2 * n).map(|k| 10.0 * (k % 4) as f64))
        .f64s("z_m", (0..2 * n).map(|k| 10.0 * ((k % n) / 4) as f64))
        .f64s("ux_m", (0..2 * n).map(|k| 0.1 * k as f64))
        .f64s("uz_m", (0..2 * n).map(|_| 0.05))
        .build();
    let f = draw("displacements", &[t], &[], json!({}));
    assert_eq!(f.panels.len(), 2);
    check(&f, "m");
    let mut moved = elements(16);
    moved = {
        let c = crate::tables::Columns(&moved.batch);
        TableBuilder::new("elements")
            .u32s("id", 0..16)
            .f64s("x", c.f64s("x").unwrap().iter().map(|x| x + 0.3))
            .f64s("z", c.f64s("z").unwrap())
            .f64s("radius", c.f64s("radius").unwrap())
            .build()
    };
    let f = draw(
        "model_displacement",
        &[moved],
        &[("up".into(), vec![elements(16)])],
        json!({}),
    );
    check(&f, "m");
}

fn front(speed: f64) -> Vec<Table> {
    let t: Vec<f64> = (0..30).map(|k| k as f64 * 0.01).collect();
    vec![
        TableBuilder::new("rupture_front")
            .f64s("time_since_incitation_s", t.iter().copied())
            .unit("s")
            .f64s("distance_m", t.iter().map(|t| speed * t))
            .unit("m")
            .build(),
        TableBuilder::new("summary")
            .f64s("rupture_velocity_m_per_s", [speed])
            .f64s("vr_over_vp", [speed / 3050.0])
            .build(),
        TableBuilder::new("rupture_fits")
            .strings("segment", ["before the barrier"])
            .f64s("slope_m_per_s", [speed])
            .f64s("intercept_m", [0.0])
            .f64s("from_m", [0.1 * speed * 0.29])
            .f64s("to_m", [0.9 * speed * 0.29])
            .bools("headline", [true])
            .build(),
    ]
}

#[test]
fn a_rupture_front_has_its_fitted_line_with_the_speed_in_the_legend() {
    let f = draw("rupture_front", &front(2760.0), &[], json!({}));
    let labels = labels(&f);
    assert!(
        labels.iter().any(|l| l.contains("2,760 m/s = 0.905 Vp")),
        "{labels:?}"
    );
    assert!(f.panels[0].y.label.ends_with(", m"));
    check(&f, "s");
    let f = draw(
        "fronts",
        &[one("collected", "x", 1.0)],
        &[("a".into(), front(2760.0)), ("b".into(), front(1800.0))],
        json!({}),
    );
    check(&f, "s");
}

#[test]
fn wave_arrivals_name_each_speed() {
    let case = ["p", "p", "p", "s", "s", "s"];
    let t = TableBuilder::new("arrivals")
        .strings("case", case)
        .f64s("distance_m", [100.0, 200.0, 300.0, 100.0, 200.0, 300.0])
        .unit("m")
        .f64s(
            "arrival_since_drive_start_s",
            [0.03, 0.06, 0.1, 0.06, 0.12, 0.2],
        )
        .unit("s")
        .build();
    let speeds = TableBuilder::new("wave_speeds")
        .strings("case", ["p", "s"])
        .f64s("speed_m_per_s", [3000.0, 1500.0])
        .build();
    let f = draw("wave_arrivals", &[t, speeds], &[], json!({}));
    check(&f, "m");
}

#[test]
fn series_figures_draw_each_column() {
    let t: Vec<f64> = (0..50).map(|k| k as f64 * 0.01).collect();
    let forces = TableBuilder::new("forces")
        .f64s("time_s", t.iter().copied())
        .unit("s")
        .f64s("bottom_fx_n", t.iter().map(|t| 1e9 * (1.0 - t)))
        .unit("N")
        .f64s("bottom_fz_n", t.iter().map(|t| 2e8 * t))
        .unit("N")
        .f64s(
            "bottom_x0100_fx_n",
            t.iter().map(|t| 1e8 * (10.0 * t).sin()),
        )
        .f64s(
            "bottom_x0200_fx_n",
            t.iter().map(|t| 1e8 * (10.0 * t).cos()),
        )
        .build();
    let f = draw("forces", &[forces], &[], json!({}));
    assert_eq!(f.panels.len(), 2);
    check(&f, "s");
    let area = TableBuilder::new("area")
        .f64s("time_since_shear_start_s", t.iter().copied())
        .unit("s")
        .f64s("area_m2", t.iter().map(|t| 8e4 - 100.0 * t + 300.0 * t * t))
        .unit("m^2")
        .build();
    check(&draw("area", &[area], &[], json!({})), "s");
    let decay = TableBuilder::new("rest_decay")
        .f64s("time_since_rest_start_s", t.iter().copied())
        .unit("s")
        .f64s("mean_speed_m_per_s", t.iter().map(|t| (-5.0 * t).exp()))
        .unit("m/s")
        .build();
    let f = draw("rest_decay", &[decay], &[], json!({}));
    assert!(f.panels[0].y.log);
    check(&f, "s");
    let histories = TableBuilder::new("histories")
        .f64s("time_s", t.iter().copied())
        .unit("s")
        .f64s("line1_ux_m", t.iter().map(|t| 0.1 * t))
        .unit("m")
        .f64s("line2_ux_m", t.iter().map(|t| 0.2 * t * t))
        .unit("m")
        .build();
    check(&draw("histories", &[histories], &[], json!({})), "s");
    let counts = TableBuilder::new("crack_counts")
        .f64s(
            "bin_start_since_shear_start_s",
            (0..10).map(|k| 0.05 * k as f64),
        )
        .unit("s")
        .i64s("cracks", [0, 3, 8, 2, 0, 12, 4, 1, 0, 6])
        .build();
    check(&draw("crack_counts", &[counts], &[], json!({})), "s");
    let trials = TableBuilder::new("trials")
        .i64s("offset_elements", [100, 10, 9, 8, 1])
        .i64s("cracks", [2, 2, 40, 45, 60])
        .bools("propagated", [false, false, true, true, true])
        .build();
    check(&draw("trials", &[trials], &[], json!({})), "elements");
}

#[test]
fn distributions_have_their_fits() {
    // bursts of 1, 2, 4 and 8 cracks 0.1 s apart, within a burst 0.001 s apart
    let mut times = Vec::new();
    for (b, size) in [1, 2, 4, 8, 1, 1, 2, 1].iter().enumerate() {
        times.extend((0..*size).map(|k| 0.1 * b as f64 + 0.001 * k as f64));
    }
    let n = times.len();
    let cracks = TableBuilder::new("cracks").f64s("time_s", times).build();
    let f = draw(
        "event_sizes",
        &[cracks],
        &[],
        json!({"event_window": 0.005}),
    );
    let events = labels(&f);
    assert!(
        events[0].starts_with("8 events") && events[1].contains("b = "),
        "{events:?} of {n} cracks"
    );
    check(&f, "cracks");
    let f = draw("radii", &[elements(40)], &[], json!({}));
    let radii = labels(&f);
    assert!(radii[1].starts_with("log-normal fit: median"), "{radii:?}");
    assert_eq!(f.panels[0].title, "test: 32 inner elements");
    check(&f, "m");
}

#[test]
fn a_table_without_rows_draws_nothing() {
    let empty = TableBuilder::new("cracks").f64s("time_s", []).build();
    let input = Input {
        stage: "test",
        tables: &[empty],
        upstream: &[],
        params: &json!({"event_window": 0.01}),
    };
    for kind in FIGURES {
        assert!(
            (kind.draw)(&input).expect("no error").is_none(),
            "{}",
            kind.name
        );
    }
}
