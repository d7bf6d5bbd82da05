//! The rupture front's figures (paper 6.3): the front grown from the incitation, the rupture
//! velocity over its steady part before a barrier and inside it, how far it reached, whether
//! cracks broke behind it, and the zigzag of its speed (6.3.2.2).

use crate::analysis::rupture_front::{
    CrackPoint, LineFit, fit_window, front_advances, late_cracks, segment_speeds,
};
use crate::kernel::BreakEvent;
use crate::tables::Table;
use crate::tables::series::rupture_front_table;

/// What a rupture's front did, for the summary.
pub struct FrontFigures {
    /// The fit over the steady part before any barrier (the whole fault without one).
    pub before: Option<LineFit>,
    /// The fit inside the barrier.
    pub inside: Option<LineFit>,
    /// Farthest crack from the incitation, m.
    pub reach: f64,
    /// Time of the last advance, s after incitation.
    pub last_advance: f64,
    /// Whether the front got within three spacings of the fault's far end.
    pub reached_end: bool,
    /// Cracks that broke well behind the front.
    pub late: usize,
    /// Speeds over consecutive 50 m windows inside the barrier (or the whole fault).
    pub segments: Vec<(f64, f64)>,
}

/// The front's figures for cracks `points` (time since incitation, x) from `origin` to the
/// right along a fault that ends at `end`, with a barrier from `barrier` (if any).
pub fn front_figures(
    points: &[CrackPoint],
    origin: f64,
    end: f64,
    spacing: f64,
    barrier: Option<f64>,
    fit: Option<[f64; 2]>,
) -> FrontFigures {
    let advances = front_advances(points, origin, 1.0, 3.0 * spacing);
    let length = end - origin;
    let edge = barrier.map(|b| b - origin).unwrap_or(length);
    let [from, to] = fit.unwrap_or([0.1 * length, edge - 0.05 * length]);
    let before = fit_window(&advances, from, to.min(edge));
    let inside =
        barrier.and_then(|_| fit_window(&advances, edge + 0.05 * length, length - 0.05 * length));
    let last = advances
        .last()
        .copied()
        .unwrap_or(CrackPoint { time: 0.0, x: 0.0 });
    FrontFigures {
        before,
        inside,
        reach: last.x,
        last_advance: last.time,
        reached_end: last.x >= length - 3.0 * spacing,
        late: late_cracks(points, origin, 1.0, 3.0 * spacing, 10.0 * spacing),
        segments: segment_speeds(&advances, if barrier.is_some() { edge } else { 0.0 }, 50.0),
    }
}

/// How often a sequence of speeds crosses its median: the zigzag of 6.3.2.2.
pub fn alternations(speeds: &[f64]) -> usize {
    if speeds.len() < 3 {
        return 0;
    }
    let mut sorted = speeds.to_vec();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    speeds
        .windows(2)
        .filter(|w| (w[0] - median).signum() * (w[1] - median).signum() < 0.0)
        .count()
}

/// Cracks as (time since `t0`, x) points for the front analysis.
pub fn crack_points(cracks: &[BreakEvent], t0: f64) -> Vec<CrackPoint> {
    cracks
        .iter()
        .map(|c| CrackPoint {
            time: c.time - t0,
            x: c.x,
        })
        .collect()
}

/// The `rupture_front` table: each advance of the front to the right (a cracked zone grown
/// from the incitation, gaps of up to three spacings bridged).
pub fn front_table(points: &[CrackPoint], origin: f64, spacing: f64) -> Table {
    let advances = front_advances(points, origin, 1.0, 3.0 * spacing);
    let rows: Vec<(f64, f64)> = advances.iter().map(|a| (a.time, a.x)).collect();
    rupture_front_table(&rows, origin)
}
