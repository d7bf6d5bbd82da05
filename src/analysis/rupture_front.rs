//! The rupture front and its speed (paper 6.3, Figures 6.3.2, 6.3.4, 6.3.7): the running
//! extreme of crack positions along the fault against time, and the least-squares slope of
//! the front over its steadily propagating part.
//!
//! Rule for the steady part: the front points (the cracks that moved the front) whose distance
//! from the incitation lies in a window [from, to] given by the stage, by default from 10% of
//! the fault's length past the incitation to 5% before the fault's end (or the barrier's start,
//! for the part before a barrier). Near the incitation the front is still accelerating (the
//! paper's Figure 7.3.5, "nonlinear build-up"); near the end it meets the support column.

/// One crack reduced to what the front needs: time (s) and position along the fault (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CrackPoint {
    /// Time, s.
    pub time: f64,
    /// Position along the fault, m.
    pub x: f64,
}

/// The front's advances: the extent of the cracked zone that grows from `origin` in direction
/// `sign` (+1 to the right, -1 to the left), as (time, distance from origin). A crack extends
/// the zone when it lies beyond the zone's edge by at most `gap` (m); a crack farther out (one
/// broken early by a wave at a far stress concentration) joins the zone only when the zone
/// reaches it. `cracks` must be in time order.
pub fn front_advances(cracks: &[CrackPoint], origin: f64, sign: f64, gap: f64) -> Vec<CrackPoint> {
    let mut out: Vec<CrackPoint> = Vec::new();
    let mut edge = 0.0f64;
    // cracks ahead of the edge not yet joined, by distance
    let mut ahead: Vec<f64> = Vec::new();
    for c in cracks {
        let d = sign * (c.x - origin);
        if d <= edge {
            continue;
        }
        ahead.push(d);
        let before = edge;
        loop {
            let mut joined = false;
            ahead.retain(|&a| {
                if a <= edge + gap {
                    edge = edge.max(a);
                    joined = true;
                    false
                } else {
                    true
                }
            });
            if !joined {
                break;
            }
        }
        if edge > before {
            out.push(CrackPoint {
                time: c.time,
                x: edge,
            });
        }
    }
    out
}

/// A straight line x = intercept + slope*t fitted by least squares.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineFit {
    /// Slope, m/s: the rupture velocity.
    pub slope: f64,
    /// Intercept, m.
    pub intercept: f64,
    /// Standard error of the slope, m/s.
    pub slope_error: f64,
    /// Points used.
    pub points: usize,
}

impl LineFit {
    /// Standard error over slope (infinite for a zero slope).
    pub fn relative_error(&self) -> f64 {
        (self.slope_error / self.slope).abs()
    }
}

/// Least-squares line through (time, x); `None` with fewer than three points or no spread in
/// time. Sums are over points in order (deterministic).
pub fn fit_line(points: &[CrackPoint]) -> Option<LineFit> {
    let n = points.len();
    if n < 3 {
        return None;
    }
    let nf = n as f64;
    let mean_t = points.iter().map(|p| p.time).sum::<f64>() / nf;
    let mean_x = points.iter().map(|p| p.x).sum::<f64>() / nf;
    let stt: f64 = points.iter().map(|p| (p.time - mean_t).powi(2)).sum();
    if stt <= 0.0 {
        return None;
    }
    let stx: f64 = points
        .iter()
        .map(|p| (p.time - mean_t) * (p.x - mean_x))
        .sum();
    let slope = stx / stt;
    let intercept = mean_x - slope * mean_t;
    let residual: f64 = points
        .iter()
        .map(|p| (p.x - intercept - slope * p.time).powi(2))
        .sum();
    let slope_error = (residual / (nf - 2.0) / stt).sqrt();
    Some(LineFit {
        slope,
        intercept,
        slope_error,
        points: n,
    })
}

/// The fit over the front advances whose distance lies in [from, to].
pub fn fit_window(advances: &[CrackPoint], from: f64, to: f64) -> Option<LineFit> {
    let window: Vec<CrackPoint> = advances
        .iter()
        .copied()
        .filter(|p| p.x >= from && p.x <= to)
        .collect();
    fit_line(&window)
}

/// How a rupture speed compares with the lattice's wave speeds.
pub fn regime(speed: f64, s_speed: f64, p_speed: f64) -> &'static str {
    if !speed.is_finite() {
        "no steady propagation"
    } else if speed < s_speed {
        "below the shear-wave speed"
    } else if speed <= p_speed {
        "between the shear- and P-wave speeds"
    } else {
        "ABOVE the P-wave speed (a warning sign, not a result)"
    }
}

/// The front's speed over consecutive windows of `length` metres of distance: a zigzag
/// (paper 6.3.2.2, Figure 6.3.9) shows as speeds that alternate about their median. Each
/// entry is (window start, speed from the first and last advance in it); windows with fewer
/// than two advances are skipped.
pub fn segment_speeds(advances: &[CrackPoint], from: f64, length: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let Some(last) = advances.last() else {
        return out;
    };
    let mut start = from;
    while start < last.x {
        let inside: Vec<&CrackPoint> = advances
            .iter()
            .filter(|p| p.x >= start && p.x < start + length)
            .collect();
        if inside.len() >= 2 {
            let (a, b) = (inside[0], inside[inside.len() - 1]);
            if b.time > a.time {
                out.push((start, (b.x - a.x) / (b.time - a.time)));
            }
        }
        start += length;
    }
    out
}

/// Cracks that broke well behind the front: at least `lag` metres behind the edge of the
/// cracked zone ([`front_advances`] with `gap`) when they broke (the paper's patches "left
/// intact at the beginning, but ruptured at later time stations", 6.3.2.2).
pub fn late_cracks(cracks: &[CrackPoint], origin: f64, sign: f64, gap: f64, lag: f64) -> usize {
    let advances = front_advances(cracks, origin, sign, gap);
    cracks
        .iter()
        .filter(|c| {
            let edge = advances
                .iter()
                .take_while(|a| a.time < c.time)
                .last()
                .map(|a| a.x)
                .unwrap_or(0.0);
            sign * (c.x - origin) < edge - lag
        })
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn points(v: f64, n: usize) -> Vec<CrackPoint> {
        (0..n)
            .map(|k| CrackPoint {
                time: k as f64 * 1e-3,
                x: 5.0 + v * k as f64 * 1e-3,
            })
            .collect()
    }

    #[test]
    fn a_steady_front_fits_its_speed_exactly() {
        let fit = fit_line(&points(2760.0, 50)).unwrap();
        assert!((fit.slope - 2760.0).abs() < 1e-9);
        assert!(fit.slope_error < 1e-6);
        assert!((fit.intercept - 5.0).abs() < 1e-9);
    }

    #[test]
    fn the_slope_error_matches_the_textbook_formula() {
        // x = t + noise +-1 alternating at t = 0..5: slope 1, residuals known
        let p: Vec<CrackPoint> = (0..6)
            .map(|k| CrackPoint {
                time: k as f64,
                x: k as f64 + if k % 2 == 0 { 1.0 } else { -1.0 },
            })
            .collect();
        let fit = fit_line(&p).unwrap();
        // exact least squares: stt = 17.5, stx = 17.5 - 3 = 14.5
        let slope = 14.5 / 17.5;
        assert!((fit.slope - slope).abs() < 1e-12);
        let intercept = (15.0 / 6.0) - slope * 2.5;
        let res: f64 = p
            .iter()
            .map(|q| (q.x - intercept - slope * q.time).powi(2))
            .sum();
        assert!((fit.slope_error - (res / 4.0 / 17.5).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn the_front_keeps_only_advances_and_late_cracks_are_counted() {
        let c = [(0.0, 0.0), (0.1, 10.0), (0.2, 4.0), (0.3, 20.0), (0.4, 1.0)]
            .map(|(time, x)| CrackPoint { time, x });
        let f = front_advances(&c, 0.0, 1.0, 10.0);
        assert_eq!(f.iter().map(|p| p.x).collect::<Vec<_>>(), [10.0, 20.0]);
        assert_eq!(late_cracks(&c, 0.0, 1.0, 10.0, 5.0), 2); // 4 m at front 10, 1 m at front 20
        let left = front_advances(&c, 20.0, -1.0, 10.0);
        assert_eq!(left.iter().map(|p| p.x).collect::<Vec<_>>(), [20.0]);
    }

    #[test]
    fn a_far_early_crack_joins_the_front_only_when_the_front_reaches_it() {
        let c = [
            (0.1, 5.0),
            (0.2, 100.0),
            (0.3, 10.0),
            (0.4, 15.0),
            (0.5, 96.0),
        ]
        .map(|(time, x)| CrackPoint { time, x });
        let f = front_advances(&c, 0.0, 1.0, 6.0);
        let got: Vec<(f64, f64)> = f.iter().map(|p| (p.time, p.x)).collect();
        assert_eq!(got, [(0.1, 5.0), (0.3, 10.0), (0.4, 15.0)]);
        let c2 = [(0.1, 5.0), (0.2, 12.0), (0.3, 8.0)].map(|(time, x)| CrackPoint { time, x });
        let f = front_advances(&c2, 0.0, 1.0, 6.0);
        assert_eq!(f.last().unwrap().x, 12.0); // 8 joins and brings 12 with it
    }

    #[test]
    fn segments_show_a_slow_patch() {
        let mut p = points(3000.0, 20); // 5..62 m at 3 km/s
        let t0 = p.last().unwrap().time;
        let x0 = p.last().unwrap().x;
        p.extend((1..20).map(|k| CrackPoint {
            time: t0 + k as f64 * 1e-3,
            x: x0 + 1000.0 * k as f64 * 1e-3,
        }));
        let s = segment_speeds(&p, 0.0, 30.0);
        assert!((s[0].1 - 3000.0).abs() < 1e-6);
        assert!((s.last().unwrap().1 - 1000.0).abs() < 1e-6);
        assert_eq!(
            regime(2000.0, 1500.0, 3050.0),
            "between the shear- and P-wave speeds"
        );
    }
}
