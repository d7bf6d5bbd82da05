//! The rupture front's figures (paper 6.3): the front grown from the incitation, the rupture
//! velocity over its steady part before a barrier and inside it, how far it reached, whether
//! cracks broke behind it, and the zigzag of its speed (6.3.2.2).

use crate::analysis::rupture_front::{
    CrackPoint, LineFit, fit_window, front_advances, late_cracks, segment_speeds,
};
use crate::kernel::BreakEvent;
use crate::tables::series::rupture_front_table;
use crate::tables::{Table, TableBuilder};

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
    /// Cracks that broke well behind the front.
    pub late: usize,
    /// Speeds over consecutive 50 m windows inside the barrier (or the whole fault).
    pub segments: Vec<(f64, f64)>,
    /// The distances from the incitation between which each fit took the front's advances:
    /// before the barrier, and inside it if there is one, m.
    pub windows: ([f64; 2], Option<[f64; 2]>),
}

impl FrontFigures {
    /// The `rupture_fits` table: each fit of the front (before the barrier, or the whole
    /// fault; inside the barrier), its slope, intercept and window, and whether it is the
    /// headline Vr. A figure draws the fitted lines from it.
    pub fn fits_table(&self, barrier: bool) -> Table {
        let mut rows: Vec<(&str, LineFit, [f64; 2], bool)> = Vec::new();
        if let Some(b) = self.before {
            let segment = if barrier {
                "before the barrier"
            } else {
                "along the fault"
            };
            rows.push((segment, b, self.windows.0, !barrier));
        }
        if let (Some(i), Some(w)) = (self.inside, self.windows.1) {
            rows.push(("inside the barrier", i, w, true));
        }
        TableBuilder::new("rupture_fits")
            .strings("segment", rows.iter().map(|r| r.0))
            .f64s("slope_m_per_s", rows.iter().map(|r| r.1.slope))
            .unit("m/s")
            .f64s("intercept_m", rows.iter().map(|r| r.1.intercept))
            .unit("m")
            .f64s("from_m", rows.iter().map(|r| r.2[0]))
            .unit("m")
            .f64s("to_m", rows.iter().map(|r| r.2[1]))
            .unit("m")
            .u64s("points", rows.iter().map(|r| r.1.points as u64))
            .unit("1")
            .bools("headline", rows.iter().map(|r| r.3))
            .build()
    }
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
    let inside_window = [edge + 0.05 * length, length - 0.05 * length];
    let inside = barrier.and_then(|_| fit_window(&advances, inside_window[0], inside_window[1]));
    let last = advances
        .last()
        .copied()
        .unwrap_or(CrackPoint { time: 0.0, x: 0.0 });
    FrontFigures {
        before,
        inside,
        reach: last.x,
        last_advance: last.time,
        late: late_cracks(points, origin, 1.0, 3.0 * spacing, 10.0 * spacing),
        segments: segment_speeds(&advances, if barrier.is_some() { edge } else { 0.0 }, 50.0),
        windows: ([from, to.min(edge)], barrier.map(|_| inside_window)),
    }
}

/// What a rupture did, in the order it is decided.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// The front reached the last breakable pore springs before the end columns (within
    /// `REACHED_SPACINGS` element spacings of them).
    ReachedEnd,
    /// Still cracking when `limits.duration` ended: the run was too short to tell.
    TimeLimit,
    /// It stopped (no crack for `limits.quiet_time`) within `end_zone` of the last breakable
    /// pore springs: the driven end columns, not the fault, decided where.
    EndEffect,
    /// It stopped (no crack for `limits.quiet_time`) inside the model, away from the ends.
    Arrested,
}

/// Within this many element spacings of the last breakable pore springs the front has
/// reached the end.
pub const REACHED_SPACINGS: f64 = 2.0;

impl Outcome {
    /// Decides the outcome from how far the front stopped from the last breakable pore
    /// springs (`end_distance`, m), the zone next to the end columns (`end_zone`, m) and
    /// whether the duration ended the run.
    pub fn of(end_distance: f64, spacing: f64, end_zone: f64, duration_ended: bool) -> Outcome {
        if end_distance <= REACHED_SPACINGS * spacing {
            Outcome::ReachedEnd
        } else if duration_ended {
            Outcome::TimeLimit
        } else if end_distance <= end_zone {
            Outcome::EndEffect
        } else {
            Outcome::Arrested
        }
    }

    /// Its name in the tables: `reached_end`, `time_limit`, `end_effect`, `arrested`.
    pub const fn as_str(self) -> &'static str {
        match self {
            Outcome::ReachedEnd => "reached_end",
            Outcome::TimeLimit => "time_limit",
            Outcome::EndEffect => "end_effect",
            Outcome::Arrested => "arrested",
        }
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
pub fn front_table(points: &[CrackPoint], origin: f64, incited_at: f64, spacing: f64) -> Table {
    let advances = front_advances(points, origin, 1.0, 3.0 * spacing);
    let rows: Vec<(f64, f64)> = advances.iter().map(|a| (a.time, a.x)).collect();
    rupture_front_table(&rows, origin, incited_at)
}

#[cfg(test)]
mod tests {
    use super::Outcome;

    #[test]
    fn the_outcome_is_decided_by_the_distance_to_the_end_then_by_why_it_stopped() {
        let (spacing, zone) = (5.0, 50.0);
        // at the end, whatever stopped it
        assert_eq!(Outcome::of(0.0, spacing, zone, false), Outcome::ReachedEnd);
        assert_eq!(Outcome::of(10.0, spacing, zone, true), Outcome::ReachedEnd);
        // short of it with the clock run out: too short a run to tell, near the end or not
        assert_eq!(Outcome::of(10.1, spacing, zone, true), Outcome::TimeLimit);
        assert_eq!(Outcome::of(800.0, spacing, zone, true), Outcome::TimeLimit);
        // quiet near the end columns, then inside the model
        assert_eq!(Outcome::of(20.0, spacing, zone, false), Outcome::EndEffect);
        assert_eq!(Outcome::of(50.0, spacing, zone, false), Outcome::EndEffect);
        assert_eq!(Outcome::of(50.1, spacing, zone, false), Outcome::Arrested);
    }
}
