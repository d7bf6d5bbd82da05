//! The reference value of a figure from a sequence of runs that refine one parameter h (the
//! time step, the element radius), and the Pareto front of error against cost.
//!
//! Richardson extrapolation: where f(h) = f* + K h^p near h = 0, three runs at h1 < h2 < h3
//! with a common ratio r = h2/h1 = h3/h2 give the observed order p = ln((f3 - f2)/(f2 - f1)) /
//! ln r and f* = f1 - (f2 - f1)/(r^p - 1). That holds only where the sequence is regular:
//! the two differences have one sign and p is a plausible order (0.5 to 6). A figure that a
//! chaotic crack pattern or a count decides is not: then the reference is the finest run's
//! value and the three runs' spread says how far to trust it.

/// How the reference of a figure was found.
#[derive(Clone, Debug, PartialEq)]
pub enum Method {
    /// Richardson extrapolation, with the observed order.
    Richardson {
        /// p.
        order: f64,
    },
    /// The three finest runs agree exactly.
    Exact,
    /// The sequence is not regular: the finest run's value.
    Finest,
}

/// A figure's reference.
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    /// The reference value.
    pub value: f64,
    /// How it was found.
    pub method: Method,
    /// The finest run's value.
    pub finest: f64,
    /// max - min over the runs used.
    pub spread: f64,
    /// The runs used.
    pub runs: usize,
}

impl Method {
    /// `richardson`, `exact` or `finest`.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Richardson { .. } => "richardson",
            Method::Exact => "exact",
            Method::Finest => "finest",
        }
    }

    /// The observed order, where extrapolated.
    pub fn order(&self) -> Option<f64> {
        match self {
            Method::Richardson { order } => Some(*order),
            _ => None,
        }
    }
}

/// The reference of a figure measured at `points` (h, f(h)); None with no finite point.
/// Uses the three smallest h; with fewer, or without a common ratio (within 2%), the finest.
pub fn reference(points: &[(f64, f64)]) -> Option<Reference> {
    let mut p: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|(h, f)| h.is_finite() && *h > 0.0 && f.is_finite())
        .collect();
    p.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (_, finest) = *p.first()?;
    let used = &p[..p.len().min(3)];
    let spread = used.iter().map(|x| x.1).fold(f64::NEG_INFINITY, f64::max)
        - used.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
    let plain = |method| Reference {
        value: finest,
        method,
        finest,
        spread,
        runs: used.len(),
    };
    if used.len() < 3 {
        return Some(plain(Method::Finest));
    }
    let [(h1, f1), (h2, f2), (h3, f3)] = [used[0], used[1], used[2]];
    if f1 == f2 && f2 == f3 {
        return Some(plain(Method::Exact));
    }
    let r = h2 / h1;
    if ((h3 / h2) / r - 1.0).abs() > 0.02 || r <= 1.0 {
        return Some(plain(Method::Finest));
    }
    let (d1, d2) = (f2 - f1, f3 - f2);
    let ratio = d2 / d1;
    if d1 == 0.0 || !(ratio.is_finite() && ratio > 0.0) {
        return Some(plain(Method::Finest));
    }
    let order = ratio.ln() / r.ln();
    if !(0.5..=6.0).contains(&order) {
        return Some(plain(Method::Finest));
    }
    Some(Reference {
        value: f1 - d1 / (r.powf(order) - 1.0),
        method: Method::Richardson { order },
        finest,
        spread,
        runs: 3,
    })
}

/// The relative error of `value` against `reference` (the absolute difference where the
/// reference is zero).
pub fn error(value: f64, reference: f64) -> f64 {
    if reference == 0.0 {
        (value - reference).abs()
    } else {
        ((value - reference) / reference).abs()
    }
}

/// Which of the points (cost, error) are on the Pareto front: no other point costs no more
/// and errs no more, and one of the two strictly less.
pub fn pareto(points: &[(f64, f64)]) -> Vec<bool> {
    points
        .iter()
        .map(|&(c, e)| {
            c.is_finite()
                && e.is_finite()
                && !points
                    .iter()
                    .any(|&(c2, e2)| c2 <= c && e2 <= e && (c2 < c || e2 < e))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_order_sequence_extrapolates_to_its_limit_with_its_order() {
        // f(h) = 3 + 5 h^2
        let f = |h: f64| 3.0 + 5.0 * h * h;
        let points: Vec<(f64, f64)> = [0.8, 0.4, 0.2, 0.1].iter().map(|&h| (h, f(h))).collect();
        let r = reference(&points).unwrap();
        assert!((r.value - 3.0).abs() < 1e-12, "{r:?}");
        assert!((r.method.order().unwrap() - 2.0).abs() < 1e-9);
        assert_eq!(r.finest, f(0.1));
        assert_eq!(r.runs, 3);
        assert!((r.spread - (f(0.4) - f(0.1))).abs() < 1e-12);
    }

    #[test]
    fn an_irregular_sequence_takes_the_finest_run_and_says_so() {
        // differences of opposite sign: no order
        let points = [(0.1, 2.0), (0.2, 2.5), (0.4, 2.2)];
        let r = reference(&points).unwrap();
        assert_eq!((r.method.clone(), r.value), (Method::Finest, 2.0));
        assert_eq!(r.spread, 0.5);
        // an implausible order (ratio 1000) is no order either
        let points = [(0.1, 1.0), (0.2, 1.001), (0.4, 2.001)];
        assert_eq!(reference(&points).unwrap().method, Method::Finest);
        // without a common ratio
        let points = [(0.1, 1.0), (0.2, 1.1), (0.5, 1.5)];
        assert_eq!(reference(&points).unwrap().method, Method::Finest);
        // all equal
        let points = [(0.1, 7.0), (0.2, 7.0), (0.4, 7.0)];
        assert_eq!(reference(&points).unwrap().method, Method::Exact);
        assert_eq!(reference(&[(0.1, f64::NAN)]), None);
    }

    #[test]
    fn the_pareto_front_keeps_what_nothing_beats_on_both() {
        let points = [(1.0, 0.5), (2.0, 0.1), (3.0, 0.2), (0.5, 0.9), (2.0, 0.1)];
        assert_eq!(pareto(&points), [true, true, false, true, true]);
        assert_eq!(error(1.1, 1.0), 0.10000000000000009);
        assert_eq!(error(0.5, 0.0), 0.5);
    }
}
