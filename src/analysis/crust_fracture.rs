//! Figures of the crust-fracture experiments (paper 4.3, 5.3): stick-slip drops of a force
//! series, dilatation of the model's area, the orientation of the crack cloud, crack events
//! and their size distribution.

/// One drop of a force series: from a peak to the lowest value before the series recovers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drop {
    /// Time of the peak, s.
    pub time: f64,
    /// Peak value.
    pub peak: f64,
    /// Peak minus the following trough (> 0).
    pub size: f64,
}

/// The drops of `values` (at `times`): a drop is counted when the series falls from its
/// running peak by more than `threshold`; it ends at the trough, once the series has risen
/// from that trough by more than `threshold` again (or at the end). The rule is hysteresis
/// with one threshold, so noise smaller than it is never a drop. Compare magnitudes by
/// passing |F|.
pub fn drops(times: &[f64], values: &[f64], threshold: f64) -> Vec<Drop> {
    let mut out = Vec::new();
    let Some(&first) = values.first() else {
        return out;
    };
    let (mut peak, mut peak_time) = (first, times[0]);
    let mut trough = first;
    let mut falling = false;
    for (&t, &v) in times.iter().zip(values) {
        if !falling {
            if v > peak {
                peak = v;
                peak_time = t;
            } else if peak - v > threshold {
                falling = true;
                trough = v;
            }
        } else if v < trough {
            trough = v;
        } else if v - trough > threshold {
            out.push(Drop {
                time: peak_time,
                peak,
                size: peak - trough,
            });
            falling = false;
            peak = v;
            peak_time = t;
        }
    }
    if falling {
        out.push(Drop {
            time: peak_time,
            peak,
            size: peak - trough,
        });
    }
    out
}

/// The area of a polygon through `points` taken in order of angle about their centroid, m^2:
/// the area inside a ring of wall elements.
pub fn ring_area(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    if points.len() < 3 {
        return 0.0;
    }
    let cx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let cz = points.iter().map(|p| p.1).sum::<f64>() / n;
    let mut sorted: Vec<(f64, f64)> = points.to_vec();
    sorted.sort_by(|a, b| {
        (a.1 - cz)
            .atan2(a.0 - cx)
            .total_cmp(&(b.1 - cz).atan2(b.0 - cx))
    });
    let mut twice = 0.0;
    for k in 0..sorted.len() {
        let (a, b) = (sorted[k], sorted[(k + 1) % sorted.len()]);
        twice += a.0 * b.1 - b.0 * a.1;
    }
    0.5 * twice.abs()
}

/// The principal axes of a cloud of points: the major axis's angle from +x in degrees, in
/// (-90, 90], and the ratio of the major to the minor standard deviation (1 for no preferred
/// direction).
pub fn principal_axis(points: &[(f64, f64)]) -> (f64, f64) {
    let n = points.len() as f64;
    if points.len() < 2 {
        return (f64::NAN, f64::NAN);
    }
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let mz = points.iter().map(|p| p.1).sum::<f64>() / n;
    let (mut sxx, mut szz, mut sxz) = (0.0, 0.0, 0.0);
    for p in points {
        let (dx, dz) = (p.0 - mx, p.1 - mz);
        sxx += dx * dx;
        szz += dz * dz;
        sxz += dx * dz;
    }
    let angle = 0.5 * (2.0 * sxz).atan2(sxx - szz);
    let mean = 0.5 * (sxx + szz);
    let spread = (0.25 * (sxx - szz).powi(2) + sxz * sxz).sqrt();
    let (major, minor) = (mean + spread, (mean - spread).max(0.0));
    let ratio = if minor > 0.0 {
        (major / minor).sqrt()
    } else {
        f64::INFINITY
    };
    let mut degrees = angle.to_degrees();
    if degrees <= -90.0 {
        degrees += 180.0;
    }
    (degrees, ratio)
}

/// Groups crack times (ascending) into events: a crack within `window` seconds of the
/// previous one joins its event. Returns each event's size (cracks).
pub fn events(times: &[f64], window: f64) -> Vec<usize> {
    let mut sizes = Vec::new();
    let mut last = f64::NEG_INFINITY;
    for &t in times {
        if t - last <= window
            && let Some(s) = sizes.last_mut()
        {
            *s += 1;
        } else {
            sizes.push(1);
        }
        last = t;
    }
    sizes
}

/// The Hurwitz-free Riemann zeta and its first two derivatives in b: sum over k >= 1 of
/// k^-b, -ln k k^-b, ln^2 k k^-b, summed to K = 2000 with the tail as an integral plus the
/// Euler-Maclaurin half-term (accurate to better than 1e-9 relative for b > 1.05).
fn zeta_and_derivatives(b: f64) -> (f64, f64, f64) {
    const K: usize = 2000;
    let (mut z, mut d1, mut d2) = (0.0, 0.0, 0.0);
    for k in 1..K {
        let l = (k as f64).ln();
        let t = (-b * l).exp();
        z += t;
        d1 -= l * t;
        d2 += l * l * t;
    }
    // tail from K: integral of x^-b from K plus half the first term
    let (kf, l) = (K as f64, (K as f64).ln());
    let t = (-b * l).exp();
    let c = b - 1.0;
    let int0 = kf * t / c; // K^(1-b)/(b-1)
    let int1 = -int0 * (l + 1.0 / c); // d/db
    let int2 = int0 * (l * l + 2.0 * l / c + 2.0 / (c * c));
    z += int0 + 0.5 * t;
    d1 += int1 - 0.5 * l * t;
    d2 += int2 + 0.5 * l * l * t;
    (z, d1, d2)
}

/// The maximum-likelihood exponent b of a discrete power law P(s) = s^-b / zeta(b) for event
/// sizes s >= 1 (Clauset, Shalizi and Newman 2009, eq. 3.5, with s_min = 1): the b in
/// (1.05, 6) where zeta'(b)/zeta(b) = -mean(ln s), found by bisection, with its standard
/// error 1/sqrt(n * (zeta''/zeta - (zeta'/zeta)^2)).
pub fn power_law_exponent(sizes: &[usize]) -> (f64, f64) {
    let n = sizes.len() as f64;
    if sizes.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let mean_log = sizes.iter().map(|&s| (s as f64).ln()).sum::<f64>() / n;
    if mean_log <= 0.0 {
        return (f64::INFINITY, f64::NAN); // every event of size 1
    }
    // -zeta'/zeta falls from +inf at b -> 1 to 0 as b grows
    let score = |b: f64| {
        let (z, d1, _) = zeta_and_derivatives(b);
        -d1 / z - mean_log
    };
    let (mut lo, mut hi) = (1.05, 6.0);
    if score(hi) > 0.0 {
        return (hi, f64::NAN);
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if score(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let b = 0.5 * (lo + hi);
    let (z, d1, d2) = zeta_and_derivatives(b);
    let information = d2 / z - (d1 / z).powi(2);
    (b, 1.0 / (n * information).sqrt())
}

/// Counts of `times` in bins of `width` from `start`, as many bins as reach `end`.
pub fn histogram(times: &[f64], start: f64, end: f64, width: f64) -> Vec<usize> {
    let bins = (((end - start) / width).ceil().max(1.0)) as usize;
    let mut counts = vec![0; bins];
    for &t in times {
        let b = ((t - start) / width).floor();
        if b >= 0.0 && (b as usize) < bins {
            counts[b as usize] += 1;
        }
    }
    counts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_saw_teeth_are_three_drops_and_noise_below_the_threshold_is_none() {
        let t: Vec<f64> = (0..300).map(|k| k as f64).collect();
        // rise 0 -> 10 over 90 samples, fall to 2 over 10, three times; plus +-0.3 noise
        let v: Vec<f64> = t
            .iter()
            .map(|&x| {
                let k = x as usize % 100;
                let saw = if k < 90 {
                    k as f64 / 9.0
                } else {
                    10.0 - 0.8 * (k - 90) as f64
                };
                saw + if (x as usize).is_multiple_of(2) {
                    0.3
                } else {
                    -0.3
                }
            })
            .collect();
        let d = drops(&t, &v, 2.0);
        assert_eq!(d.len(), 3, "{d:?}");
        // each tooth falls from 10.3 at its peak to -0.3 where the next one starts
        for drop in &d[..2] {
            assert!((drop.size - 10.5).abs() < 0.3, "{drop:?}");
        }
        assert!(drops(&t, &v.iter().map(|x| x * 0.01).collect::<Vec<_>>(), 2.0).is_empty());
    }

    #[test]
    fn a_square_ring_has_its_area_and_a_diagonal_cloud_its_angle() {
        let mut ring = Vec::new();
        for k in 0..10 {
            let s = k as f64;
            ring.extend([(s, 0.0), (10.0, s), (10.0 - s, 10.0), (0.0, 10.0 - s)]);
        }
        assert!((ring_area(&ring) - 100.0).abs() < 1e-9);
        let cloud: Vec<(f64, f64)> = (0..100)
            .map(|k| {
                let s = k as f64;
                (s, s + if k % 2 == 0 { 1.0 } else { -1.0 })
            })
            .collect();
        let (angle, ratio) = principal_axis(&cloud);
        assert!((angle - 45.0).abs() < 1.0, "{angle}");
        assert!(ratio > 10.0);
    }

    #[test]
    fn events_group_close_cracks_and_the_exponent_recovers_a_known_law() {
        assert_eq!(events(&[0.0, 0.01, 0.5, 0.51, 0.52, 2.0], 0.05), [2, 3, 1]);
        // sizes s with counts proportional to s^-2.5, s = 1..200 (integer power law)
        let mut sizes = Vec::new();
        for s in 1..=200usize {
            let count = (20000.0 * (s as f64).powf(-2.5)).round() as usize;
            sizes.extend(std::iter::repeat_n(s, count));
        }
        let (b, err) = power_law_exponent(&sizes);
        assert!((b - 2.5).abs() < 3.0 * err + 0.02, "{b} +- {err}");
        assert!((zeta_and_derivatives(2.0).0 - std::f64::consts::PI.powi(2) / 6.0).abs() < 1e-9);
        assert_eq!(histogram(&[0.1, 0.2, 1.5, 2.9], 0.0, 3.0, 1.0), [2, 1, 1]);
    }
}
