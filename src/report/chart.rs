//! One way to draw every figure: a [`Figure`] is panels of layers (lines, points, segments,
//! arrows, bars, discs) in data coordinates, drawn by plotters to PNG and to SVG from the same
//! description. PNG text comes from the bundled DejaVu Sans (its licence beside it), so a PNG
//! looks the same on a machine without fonts; SVG text names the same family and falls back
//! to the viewer's sans-serif.

use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::prelude::*;
use plotters::style::FontStyle;

/// A figure: one or more panels in a grid, written as `<name>.png` and `<name>.svg`.
#[derive(Clone, Debug)]
pub struct Figure {
    /// Its file name without extension (`crack_map`).
    pub name: String,
    /// What it shows, for the report (`Cracks at four time stations (Figure 6.3.1)`).
    pub title: String,
    /// Its panels, row by row.
    pub panels: Vec<Panel>,
    /// Panels per row.
    pub columns: usize,
}

/// One panel: axes and what is drawn on them.
#[derive(Clone, Debug)]
pub struct Panel {
    /// Its title.
    pub title: String,
    /// The horizontal axis.
    pub x: Axis,
    /// The vertical axis.
    pub y: Axis,
    /// What is drawn, bottom first.
    pub layers: Vec<Layer>,
    /// One metre is as long across as up (maps of the model).
    pub equal_aspect: bool,
}

/// An axis: its label with the unit, and whether it is logarithmic.
#[derive(Clone, Debug)]
pub struct Axis {
    /// `time since incitation, s`.
    pub label: String,
    /// Logarithmic (values at or below zero are left out).
    pub log: bool,
}

impl Axis {
    /// A linear axis.
    pub fn linear(label: impl Into<String>) -> Axis {
        Axis {
            label: label.into(),
            log: false,
        }
    }

    /// A logarithmic axis.
    pub fn log(label: impl Into<String>) -> Axis {
        Axis {
            label: label.into(),
            log: true,
        }
    }
}

/// Something drawn, in data coordinates.
#[derive(Clone, Debug)]
pub enum Mark {
    /// A polyline.
    Line(Vec<(f64, f64)>),
    /// Filled dots of this pixel radius.
    Points(Vec<(f64, f64)>, u32),
    /// Separate straight segments.
    Segments(Vec<[(f64, f64); 2]>),
    /// Segments with a head at their second end.
    Arrows(Vec<[(f64, f64); 2]>),
    /// Bars (from x, to x, height) standing on zero.
    Bars(Vec<(f64, f64, f64)>),
    /// Disc outlines (x, z, radius in data units): the elements of a model.
    Discs(Vec<(f64, f64, f64)>),
}

/// A mark with its style and legend.
#[derive(Clone, Debug)]
pub struct Layer {
    /// Its legend entry (none: not in the legend).
    pub label: Option<String>,
    /// Index into the palette, or [`GREY`] / [`BLACK_INK`].
    pub colour: usize,
    /// Line width in pixels.
    pub width: u32,
    /// What it draws.
    pub mark: Mark,
}

impl Layer {
    /// A layer of `mark` in palette colour `colour`, width 2, labelled `label`.
    pub fn new(label: impl Into<String>, colour: usize, mark: Mark) -> Layer {
        Layer {
            label: Some(label.into()),
            colour,
            width: 2,
            mark,
        }
    }

    /// The same layer with no legend entry.
    pub fn unlabelled(mut self) -> Layer {
        self.label = None;
        self
    }

    /// The same layer at another line width.
    pub fn width(mut self, width: u32) -> Layer {
        self.width = width;
        self
    }

    fn points(&self) -> Vec<(f64, f64)> {
        match &self.mark {
            Mark::Line(p) | Mark::Points(p, _) => p.clone(),
            Mark::Segments(s) | Mark::Arrows(s) => s.iter().flatten().copied().collect(),
            Mark::Bars(b) => b.iter().flat_map(|&(a, c, h)| [(a, 0.0), (c, h)]).collect(),
            Mark::Discs(d) => d
                .iter()
                .flat_map(|&(x, z, r)| [(x - r, z - r), (x + r, z + r)])
                .collect(),
        }
    }
}

/// The palette index of light grey (backgrounds: the model's elements).
pub const GREY: usize = 100;
/// The palette index of black.
pub const BLACK_INK: usize = 101;

const PALETTE: [RGBColor; 12] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
    RGBColor(188, 189, 34),
    RGBColor(0, 0, 128),
    RGBColor(90, 90, 90),
    RGBColor(255, 187, 0),
];

/// The colour of a palette index.
pub fn colour(k: usize) -> RGBColor {
    match k {
        GREY => RGBColor(200, 200, 200),
        BLACK_INK => BLACK,
        k => PALETTE[k % PALETTE.len()],
    }
}

/// Registers the bundled font under `sans-serif` (once).
pub fn register_font() -> Result<(), String> {
    static FONT: OnceLock<Result<(), String>> = OnceLock::new();
    FONT.get_or_init(|| {
        let bytes: &'static [u8] = include_bytes!("DejaVuSans.ttf");
        plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
            .map_err(|_| "the bundled font is unreadable".to_string())
    })
    .clone()
}

/// Pixels of one panel.
const PANEL: (u32, u32) = (720, 500);

impl Figure {
    /// A figure of one panel.
    pub fn one(name: &str, title: String, panel: Panel) -> Figure {
        Figure {
            name: name.to_string(),
            title,
            panels: vec![panel],
            columns: 1,
        }
    }

    /// Its size in pixels.
    pub fn size(&self) -> (u32, u32) {
        let columns = self.columns.clamp(1, self.panels.len().max(1));
        let rows = self.panels.len().max(1).div_ceil(columns);
        (PANEL.0 * columns as u32, PANEL.1 * rows as u32)
    }

    /// Writes `<dir>/<name>.png` and `<dir>/<name>.svg`.
    pub fn write(&self, dir: &Path) -> Result<(), String> {
        self.png(&dir.join(format!("{}.png", self.name)))?;
        self.svg(&dir.join(format!("{}.svg", self.name)))
    }

    /// Writes the PNG to `path`.
    pub fn png(&self, path: &Path) -> Result<(), String> {
        register_font()?;
        let root = BitMapBackend::new(path, self.size()).into_drawing_area();
        self.draw(&root)
    }

    /// Draws the figure into an RGB buffer (3 bytes a pixel, row by row): what the PNG holds.
    pub fn rgb(&self) -> Result<Vec<u8>, String> {
        register_font()?;
        let (w, h) = self.size();
        let mut buffer = vec![0u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
            self.draw(&root)?;
        }
        Ok(buffer)
    }

    /// Writes the SVG to `path`.
    pub fn svg(&self, path: &Path) -> Result<(), String> {
        register_font()?;
        let root = SVGBackend::new(path, self.size()).into_drawing_area();
        self.draw(&root)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
        root.fill(&WHITE).map_err(e)?;
        let columns = self.columns.clamp(1, self.panels.len().max(1));
        let rows = self.panels.len().max(1).div_ceil(columns);
        let areas = root.split_evenly((rows, columns));
        for (panel, area) in self.panels.iter().zip(&areas) {
            draw_panel(area, panel).map_err(e)?;
        }
        root.present().map_err(e)
    }
}

/// The range of `values` (finite, positive on a log axis), padded a little.
fn range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && (!log || *v > 0.0))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    match (lo.is_finite(), log) {
        (false, true) => (0.1, 10.0),
        (false, false) => (0.0, 1.0),
        (true, true) if hi / lo < 1.0001 => (lo / 2.0, hi * 2.0),
        (true, true) => (lo / (hi / lo).powf(0.03), hi * (hi / lo).powf(0.03)),
        (true, false) => {
            let pad = if hi - lo > 0.0 {
                0.04 * (hi - lo)
            } else {
                lo.abs().max(1.0) * 0.05
            };
            (lo - pad, hi + pad)
        }
    }
}

/// Widens the shorter range so one unit is as long on both axes in a `w` x `h` pixel area.
fn equalise(x: &mut (f64, f64), y: &mut (f64, f64), w: f64, h: f64) {
    let (sx, sy) = ((x.1 - x.0) / w, (y.1 - y.0) / h);
    if sx > sy {
        let grow = (sx * h - (y.1 - y.0)) / 2.0;
        *y = (y.0 - grow, y.1 + grow);
    } else {
        let grow = (sy * w - (x.1 - x.0)) / 2.0;
        *x = (x.0 - grow, x.1 + grow);
    }
}

/// Tick labels to ask plotters for: on a log axis of less than a decade and a half, enough
/// for it to label 2, 3, ... 9 between the powers of ten (it labels only those otherwise).
fn labels((lo, hi): (f64, f64), log: bool) -> usize {
    if log && lo > 0.0 && (hi / lo).log10() < 1.5 {
        20
    } else {
        7
    }
}

/// A tick at zero up to rounding (1e-17 on an axis of 0.1) reads as zero.
fn snap(v: f64, (lo, hi): (f64, f64)) -> f64 {
    if v.abs() <= 1e-9 * (hi - lo).abs() {
        0.0
    } else {
        v
    }
}

/// A tick label of an axis spanning `range`: on an axis that reaches 1e5 every tick but zero is
/// scientific, so that one axis does not label "10000" beside "1.0e5"; with up to three
/// significant digits, so that 1.25e5 does not read as 1.2e5.
fn axis_tick(v: f64, (lo, hi): (f64, f64)) -> String {
    if v == 0.0 || lo.abs().max(hi.abs()) < 1e5 {
        return tick(v);
    }
    let text = format!("{v:.2e}");
    let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
    let mantissa = mantissa.trim_end_matches('0');
    let mantissa = if mantissa.ends_with('.') {
        format!("{mantissa}0")
    } else {
        mantissa.to_string()
    };
    format!("{mantissa}e{exponent}")
}

/// A tick label: few digits, scientific where the magnitude asks for it.
pub fn tick(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 1.0 {
        format!("{v:.2}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .into()
    } else {
        format!("{v:.4}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .into()
    }
}

const LABEL_AREA: (u32, u32) = (50, 86);

/// Lines that turn back more often than this are drawn one pixel wide.
const DENSE: usize = 20;

/// How often a polyline turns back in y.
fn reversals(p: &[(f64, f64)]) -> usize {
    let steps: Vec<f64> = p
        .windows(2)
        .map(|w| w[1].1 - w[0].1)
        .filter(|d| *d != 0.0)
        .collect();
    steps
        .windows(2)
        .filter(|w| (w[0] > 0.0) != (w[1] > 0.0))
        .count()
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let all = || panel.layers.iter().flat_map(Layer::points);
    let mut xr = range(all().map(|p| p.0), panel.x.log);
    let mut yr = range(all().map(|p| p.1), panel.y.log);
    if panel.equal_aspect {
        let (w, h) = area.dim_in_pixel();
        let plot_w = w as f64 - LABEL_AREA.1 as f64 - 30.0;
        let plot_h = h as f64 - LABEL_AREA.0 as f64 - 70.0;
        equalise(&mut xr, &mut yr, plot_w.max(10.0), plot_h.max(10.0));
    }
    let mut builder = ChartBuilder::on(area);
    builder
        .caption(&panel.title, ("sans-serif", 20))
        .margin(14)
        .x_label_area_size(LABEL_AREA.0)
        .y_label_area_size(LABEL_AREA.1);
    match (panel.x.log, panel.y.log) {
        (false, false) => {
            let chart = builder.build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)?;
            fill(chart, panel, (xr, yr))
        }
        (true, false) => {
            let chart = builder.build_cartesian_2d((xr.0..xr.1).log_scale(), yr.0..yr.1)?;
            fill(chart, panel, (xr, yr))
        }
        (false, true) => {
            let chart = builder.build_cartesian_2d(xr.0..xr.1, (yr.0..yr.1).log_scale())?;
            fill(chart, panel, (xr, yr))
        }
        (true, true) => {
            let chart =
                builder.build_cartesian_2d((xr.0..xr.1).log_scale(), (yr.0..yr.1).log_scale())?;
            fill(chart, panel, (xr, yr))
        }
    }
}

type Chart<'a, DB, X, Y> = ChartContext<'a, DB, Cartesian2d<X, Y>>;

fn fill<'a, DB, X, Y>(
    mut chart: Chart<'a, DB, X, Y>,
    panel: &Panel,
    (xr, yr): ((f64, f64), (f64, f64)),
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend + 'a,
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    chart
        .configure_mesh()
        .x_desc(panel.x.label.as_str())
        .y_desc(panel.y.label.as_str())
        .x_labels(labels(xr, panel.x.log))
        .y_labels(labels(yr, panel.y.log))
        .x_label_formatter(&|v| axis_tick(snap(*v, xr), xr))
        .y_label_formatter(&|v| axis_tick(snap(*v, yr), yr))
        .light_line_style(RGBColor(238, 238, 238))
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()?;
    let ok = |p: &(f64, f64)| {
        p.0.is_finite()
            && p.1.is_finite()
            && (!panel.x.log || p.0 > 0.0)
            && (!panel.y.log || p.1 > 0.0)
    };
    let mut legend = false;
    for layer in &panel.layers {
        let c = colour(layer.colour);
        let style = c.stroke_width(layer.width);
        let drawn = match &layer.mark {
            Mark::Line(p) => {
                // plotters joins thick polylines with miters, which shoot far out of the plot
                // at the sharp turns of a dense series: such a series is drawn one pixel wide
                let style = if reversals(p) > DENSE {
                    c.stroke_width(1)
                } else {
                    style
                };
                chart.draw_series(LineSeries::new(p.iter().copied().filter(ok), style))?
            }
            Mark::Points(p, r) => chart.draw_series(
                p.iter()
                    .filter(|p| ok(p))
                    .map(|&p| Circle::new(p, *r, c.filled())),
            )?,
            Mark::Segments(s) => chart.draw_series(
                s.iter()
                    .filter(|s| ok(&s[0]) && ok(&s[1]))
                    .map(|s| PathElement::new(s.to_vec(), style)),
            )?,
            Mark::Arrows(s) => {
                let (w, _) = chart.plotting_area().dim_in_pixel();
                let x = chart.x_range();
                let per_pixel = (x.end - x.start) / w.max(1) as f64;
                chart.draw_series(
                    s.iter()
                        .filter(|s| ok(&s[0]) && ok(&s[1]))
                        .map(|s| PathElement::new(arrow(s, per_pixel), style)),
                )?
            }
            Mark::Bars(b) => chart.draw_series(b.iter().map(|&(a, e, h)| {
                Rectangle::new([(a, 0.0_f64.max(base(panel))), (e, h)], c.mix(0.8).filled())
            }))?,
            Mark::Discs(d) => {
                let (w, _) = chart.plotting_area().dim_in_pixel();
                let x = chart.x_range();
                let pixels_per_unit = w as f64 / (x.end - x.start).max(f64::MIN_POSITIVE);
                chart.draw_series(d.iter().map(|&(x, z, r)| {
                    let px = (r * pixels_per_unit).round().max(1.0) as u32;
                    Circle::new((x, z), px, c.stroke_width(1))
                }))?
            }
        };
        if let Some(label) = &layer.label {
            legend = true;
            let w = layer.width;
            match layer.mark {
                Mark::Points(..) | Mark::Bars(_) => {
                    drawn.label(label.as_str()).legend(move |(x, y)| {
                        Rectangle::new([(x, y - 5), (x + 12, y + 5)], c.filled())
                    })
                }
                _ => drawn.label(label.as_str()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(w))
                }),
            };
        }
    }
    if legend {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .position(emptiest_corner(panel, xr, yr))
            .draw()?;
    }
    Ok(())
}

/// The corner of the plot (a box of 45% by 45% of it) with the fewest drawn points: where
/// the legend hides the least.
fn emptiest_corner(panel: &Panel, x: (f64, f64), y: (f64, f64)) -> SeriesLabelPosition {
    let scale = |v: f64, (lo, hi): (f64, f64), log: bool| {
        if log {
            (v.ln() - lo.ln()) / (hi.ln() - lo.ln())
        } else {
            (v - lo) / (hi - lo)
        }
    };
    let mut counts = [0usize; 4]; // upper left, upper right, lower left, lower right
    for (px, py) in panel.layers.iter().flat_map(Layer::points) {
        let (u, v) = (scale(px, x, panel.x.log), scale(py, y, panel.y.log));
        let (left, right, low, high) = (u < 0.45, u > 0.55, v < 0.45, v > 0.55);
        counts[0] += usize::from(left && high);
        counts[1] += usize::from(right && high);
        counts[2] += usize::from(left && low);
        counts[3] += usize::from(right && low);
    }
    let best = (0..4).min_by_key(|&k| counts[k]).unwrap_or(0);
    [
        SeriesLabelPosition::UpperLeft,
        SeriesLabelPosition::UpperRight,
        SeriesLabelPosition::LowerLeft,
        SeriesLabelPosition::LowerRight,
    ][best]
        .clone()
}

/// Bars stand on zero, or on the axis's bottom on a log axis (where zero is not).
fn base(panel: &Panel) -> f64 {
    if panel.y.log { f64::MIN_POSITIVE } else { 0.0 }
}

/// The polyline of an arrow from `s[0]` to `s[1]`: its shaft and a head of about 6 pixels.
fn arrow(s: &[(f64, f64); 2], per_pixel: f64) -> Vec<(f64, f64)> {
    let (a, b) = (s[0], s[1]);
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len = dx.hypot(dy);
    if len == 0.0 {
        return vec![a, b];
    }
    let head = (6.0 * per_pixel).min(0.4 * len);
    let (ux, uy) = (dx / len, dy / len);
    let back = (b.0 - head * ux, b.1 - head * uy);
    let side = (-uy * head * 0.5, ux * head * 0.5);
    vec![
        a,
        b,
        (back.0 + side.0, back.1 + side.1),
        b,
        (back.0 - side.0, back.1 - side.1),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_aspect_widens_the_short_side() {
        let (mut x, mut y) = ((0.0, 100.0), (0.0, 10.0));
        equalise(&mut x, &mut y, 200.0, 100.0);
        assert_eq!(x, (0.0, 100.0));
        assert!(((y.1 - y.0) - 50.0).abs() < 1e-12);
    }

    #[test]
    fn a_tick_at_zero_up_to_rounding_is_zero() {
        assert_eq!(tick(snap(1.4e-17, (-0.1, 0.0))), "0");
        assert_eq!(tick(snap(1.4e-17, (0.0, 1e-16))), "1.4e-17");
    }

    #[test]
    fn ticks_are_short() {
        assert_eq!(tick(0.0), "0");
        assert_eq!(tick(2.5), "2.5");
        assert_eq!(tick(1500.0), "1500");
        assert_eq!(tick(2.0e9), "2.0e9");
        assert_eq!(tick(0.0125), "0.0125");
    }

    #[test]
    fn an_axis_that_reaches_1e5_labels_every_tick_alike() {
        let scaling = (1e3, 1e6);
        assert_eq!(axis_tick(1e4, scaling), "1.0e4");
        assert_eq!(axis_tick(1e5, scaling), "1.0e5");
        assert_eq!(axis_tick(1.25e5, (0.0, 2e5)), "1.25e5");
        assert_eq!(axis_tick(-2.5e4, (-5e4, 1e5)), "-2.5e4");
        assert_eq!(axis_tick(0.0, scaling), "0");
        assert_eq!(axis_tick(1500.0, (0.0, 3000.0)), "1500");
    }
}
