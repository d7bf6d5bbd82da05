//! The accuracy study's plot: for each case, the error of its headline figure against the
//! wall time of each run (log-log), a colour per family of settings, the Pareto front as a
//! line. Text comes from the bundled DejaVu Sans (`chart::register_font`), so the PNG looks
//! the same on a machine without fonts.

use std::path::Path;

use plotters::prelude::*;

use super::chart::{colour, register_font};

/// One family of points (`dt, verlet`, `effects`, ...).
pub struct Series {
    /// Its legend.
    pub label: String,
    /// (wall s, error) of each run.
    pub points: Vec<(f64, f64)>,
}

/// One case's panel.
pub struct Panel {
    /// Its title.
    pub title: String,
    /// What the error is of (`relative error of vr_over_vp`).
    pub y_label: String,
    /// Its families.
    pub series: Vec<Series>,
    /// The Pareto front, (wall s, error), by cost.
    pub front: Vec<(f64, f64)>,
}

/// Errors below this are drawn at it (a log axis has no zero); the caption says so.
pub const ERROR_FLOOR: f64 = 1e-6;

/// Draws the panels, one above the other, into a PNG at `path`.
pub fn accuracy_png(path: &Path, panels: &[Panel]) -> Result<(), String> {
    register_font()?;
    let height = 480 * panels.len().max(1) as u32;
    let root = BitMapBackend::new(path, (1100, height)).into_drawing_area();
    let e = |e: &dyn std::fmt::Display| e.to_string();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    for (panel, area) in panels.iter().zip(&areas) {
        draw_panel(area, panel).map_err(|x| e(&x))?;
    }
    root.present().map_err(|x| e(&x))
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo.is_finite() {
        (lo / 2.0, hi * 2.0)
    } else {
        (1e-3, 1.0)
    }
}

/// A tick label of a log axis of seconds: 0.5, 2, 30, 200.
fn short(v: f64) -> String {
    if v >= 10.0 {
        format!("{v:.0}")
    } else if v >= 1.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    panel: &Panel,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let floor = |e: f64| e.max(ERROR_FLOOR);
    let all = || panel.series.iter().flat_map(|s| s.points.iter());
    let (x0, x1) = range(all().map(|p| p.0));
    let (y0, y1) = range(all().map(|p| floor(p.1)));
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(90)
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("wall time of the run, s")
        .y_desc(panel.y_label.as_str())
        .x_labels(8)
        .y_labels(8)
        .x_label_formatter(&|v| short(*v))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()?;
    if panel.front.len() > 1 {
        let front: Vec<(f64, f64)> = panel.front.iter().map(|&(c, e)| (c, floor(e))).collect();
        chart
            .draw_series(LineSeries::new(front, BLACK.stroke_width(2)))?
            .label("Pareto front")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    }
    for (k, s) in panel.series.iter().enumerate() {
        let colour = colour(k);
        chart
            .draw_series(
                s.points
                    .iter()
                    .map(|&(c, e)| Circle::new((c, floor(e)), 6, colour.filled())),
            )?
            .label(s.label.as_str())
            .legend(move |(x, y)| Circle::new((x + 10, y), 6, colour.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .position(SeriesLabelPosition::LowerLeft)
        .draw()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plot_is_a_png_of_the_size_asked() {
        let dir = std::env::temp_dir().join(format!("edem-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.png");
        let panel = Panel {
            title: "case".into(),
            y_label: "relative error".into(),
            series: vec![Series {
                label: "dt".into(),
                points: vec![(1.0, 0.1), (2.0, 0.01), (4.0, 0.0)],
            }],
            front: vec![(1.0, 0.1), (2.0, 0.01), (4.0, 0.0)],
        };
        accuracy_png(&path, &[panel]).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        // width and height in the IHDR chunk
        let be = |o: usize| u32::from_be_bytes(bytes[o..o + 4].try_into().unwrap());
        assert_eq!((be(16), be(20)), (1100, 480));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
