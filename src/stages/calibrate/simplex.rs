//! Nelder-Mead on the unit cube, driven from outside: [`Simplex::ask`] says which points to
//! evaluate next, [`Simplex::tell`] takes their values in the same order. Standard
//! coefficients (reflection 1, expansion 2, contraction 1/2, shrink 1/2); every point is
//! clamped into the cube and snapped to the grid. A failed evaluation is told as
//! `f64::INFINITY` (worse than anything). It has converged when the simplex is smaller than
//! `x_tolerance` in every coordinate or its values agree within `f_tolerance`.

use super::snap;

/// Where the simplex is in one iteration.
#[derive(Clone, Debug)]
enum Step {
    /// The starting vertices are being evaluated.
    Start(Vec<Vec<f64>>),
    /// The reflection of the worst vertex.
    Reflect(Vec<f64>),
    /// The expansion beyond a reflection that beat the best vertex.
    Expand {
        reflected: (Vec<f64>, f64),
        expanded: Vec<f64>,
    },
    /// A contraction towards the centroid.
    Contract {
        reflected: (Vec<f64>, f64),
        contracted: Vec<f64>,
    },
    /// Every vertex but the best moved halfway to it.
    Shrink(Vec<Vec<f64>>),
    /// Converged (or stopped).
    Done,
}

/// A Nelder-Mead simplex in `[0, 1]^d`.
#[derive(Clone, Debug)]
pub struct Simplex {
    vertices: Vec<(Vec<f64>, f64)>,
    step: Step,
    x_tolerance: f64,
    f_tolerance: f64,
}

impl Simplex {
    /// A simplex from `start` (already evaluated: `value`), its other vertices `size` away
    /// along each coordinate (towards the cube's inside where a step would leave it).
    pub fn new(start: Vec<f64>, value: f64, size: f64, x_tolerance: f64, f_tolerance: f64) -> Self {
        let others: Vec<Vec<f64>> = (0..start.len())
            .map(|k| {
                let mut v = start.clone();
                v[k] = if v[k] + size <= 1.0 {
                    v[k] + size
                } else {
                    v[k] - size
                };
                v.iter().map(|&x| snap(x)).collect()
            })
            .collect();
        let step = if others.is_empty() {
            Step::Done
        } else {
            Step::Start(others)
        };
        Simplex {
            vertices: vec![(start, value)],
            step,
            x_tolerance,
            f_tolerance,
        }
    }

    /// Whether it has stopped.
    pub fn done(&self) -> bool {
        matches!(self.step, Step::Done)
    }

    /// Stops it where it is (its budget is spent).
    pub fn stop(&mut self) {
        self.step = Step::Done;
    }

    /// The best vertex so far and its value.
    pub fn best(&self) -> (&[f64], f64) {
        let b = self
            .vertices
            .iter()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("a simplex has a vertex");
        (&b.0, b.1)
    }

    /// The points to evaluate next (empty once done).
    pub fn ask(&self) -> Vec<Vec<f64>> {
        match &self.step {
            Step::Start(points) | Step::Shrink(points) => points.clone(),
            Step::Reflect(x) => vec![x.clone()],
            Step::Expand { expanded, .. } => vec![expanded.clone()],
            Step::Contract { contracted, .. } => vec![contracted.clone()],
            Step::Done => Vec::new(),
        }
    }

    /// The values of the points [`Simplex::ask`] gave, in its order.
    pub fn tell(&mut self, values: &[f64]) {
        let step = std::mem::replace(&mut self.step, Step::Done);
        match step {
            Step::Start(points) | Step::Shrink(points) => {
                // a start has one vertex; a shrink keeps the best one and moves the others
                self.order();
                self.vertices.truncate(1);
                self.vertices
                    .extend(points.into_iter().zip(values.iter().copied()));
                self.next();
            }
            Step::Reflect(x) => {
                let fr = values[0];
                self.order();
                let (best, second_worst, worst) = self.ranks();
                if fr < best {
                    let expanded = self.along(&x, 2.0);
                    self.step = Step::Expand {
                        reflected: (x, fr),
                        expanded,
                    };
                } else if fr < second_worst {
                    self.replace_worst(x, fr);
                    self.next();
                } else {
                    let toward = if fr < worst { 0.5 } else { -0.5 };
                    let contracted = self.along(&x, toward);
                    self.step = Step::Contract {
                        reflected: (x, fr),
                        contracted,
                    };
                }
            }
            Step::Expand {
                reflected,
                expanded,
            } => {
                let fe = values[0];
                if fe < reflected.1 {
                    self.replace_worst(expanded, fe);
                } else {
                    self.replace_worst(reflected.0, reflected.1);
                }
                self.next();
            }
            Step::Contract {
                reflected,
                contracted,
            } => {
                let fc = values[0];
                let worst = self.vertices.last().map_or(f64::INFINITY, |v| v.1);
                if fc < reflected.1.min(worst) {
                    self.replace_worst(contracted, fc);
                    self.next();
                } else {
                    let best = self.vertices[0].0.clone();
                    let moved = self.vertices[1..]
                        .iter()
                        .map(|(v, _)| {
                            v.iter()
                                .zip(&best)
                                .map(|(a, b)| snap(b + 0.5 * (a - b)))
                                .collect()
                        })
                        .collect();
                    self.step = Step::Shrink(moved);
                }
            }
            Step::Done => {}
        }
    }

    /// Sorts the vertices best first (ties by position, for determinism).
    fn order(&mut self) {
        self.vertices.sort_by(|a, b| {
            a.1.total_cmp(&b.1).then_with(|| {
                a.0.iter()
                    .zip(&b.0)
                    .map(|(x, y)| x.total_cmp(y))
                    .find(|o| o.is_ne())
                    .unwrap_or(std::cmp::Ordering::Equal)
            })
        });
    }

    /// The best, second-worst and worst values (vertices ordered).
    fn ranks(&self) -> (f64, f64, f64) {
        let n = self.vertices.len();
        (
            self.vertices[0].1,
            self.vertices[n - 2].1,
            self.vertices[n - 1].1,
        )
    }

    fn replace_worst(&mut self, x: Vec<f64>, f: f64) {
        if let Some(last) = self.vertices.last_mut() {
            *last = (x, f);
        }
    }

    /// The centroid of all vertices but the worst (ordered).
    fn centroid(&self) -> Vec<f64> {
        let n = self.vertices.len() - 1;
        let d = self.vertices[0].0.len();
        (0..d)
            .map(|k| self.vertices[..n].iter().map(|v| v.0[k]).sum::<f64>() / n as f64)
            .collect()
    }

    /// The point `c + t (x - c)` from the centroid `c` through `x` (the reflection), snapped.
    fn along(&self, x: &[f64], t: f64) -> Vec<f64> {
        let c = self.centroid();
        c.iter()
            .zip(x)
            .map(|(c, x)| snap(c + t * (x - c)))
            .collect()
    }

    /// Orders the vertices, then stops if converged, else asks for the reflection.
    fn next(&mut self) {
        self.order();
        let (best, _, worst) = self.ranks();
        let d = self.vertices[0].0.len();
        let size = (0..d)
            .map(|k| {
                let (lo, hi) = self
                    .vertices
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                        (lo.min(v.0[k]), hi.max(v.0[k]))
                    });
                hi - lo
            })
            .fold(0.0, f64::max);
        let flat = worst.is_finite() && (worst - best).abs() <= self.f_tolerance;
        if size <= self.x_tolerance || flat {
            self.step = Step::Done;
            return;
        }
        let worst_vertex = self.vertices[self.vertices.len() - 1].0.clone();
        let reflected = self.along(&worst_vertex, -1.0);
        self.step = Step::Reflect(reflected);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs a simplex on `f` until it stops or `budget` evaluations are spent.
    fn minimise(
        f: impl Fn(&[f64]) -> f64,
        start: Vec<f64>,
        budget: usize,
    ) -> (Vec<f64>, f64, usize) {
        let f0 = f(&start);
        let mut s = Simplex::new(start, f0, 0.2, 1e-3, 1e-9);
        let mut spent = 1;
        while !s.done() && spent < budget {
            let points = s.ask();
            spent += points.len();
            let values: Vec<f64> = points.iter().map(|p| f(p)).collect();
            s.tell(&values);
        }
        let (x, v) = s.best();
        (x.to_vec(), v, spent)
    }

    #[test]
    fn finds_the_minimum_of_a_tilted_quadratic_bowl() {
        let f = |x: &[f64]| {
            (x[0] - 0.3).powi(2) + 4.0 * (x[1] - 0.7).powi(2) + (x[0] - 0.3) * (x[1] - 0.7)
        };
        let (x, v, spent) = minimise(f, vec![0.9, 0.1], 200);
        assert!(
            (x[0] - 0.3).abs() < 2e-3 && (x[1] - 0.7).abs() < 2e-3,
            "{x:?} after {spent}"
        );
        assert!(v < 1e-5, "{v}");
        assert!(spent < 150, "{spent} evaluations");
    }

    #[test]
    fn a_minimum_on_the_boundary_is_reached_and_never_left() {
        // the minimum of (x - 1.5)^2 over [0, 1] is at 1: every point asked stays inside
        let f = |x: &[f64]| {
            assert!(
                x.iter().all(|v| (0.0..=1.0).contains(v)),
                "{x:?} left the cube"
            );
            (x[0] - 1.5).powi(2) + (x[1] - 0.5).powi(2)
        };
        let (x, _, _) = minimise(f, vec![0.2, 0.2], 200);
        assert!(
            (x[0] - 1.0).abs() < 2e-3 && (x[1] - 0.5).abs() < 2e-3,
            "{x:?}"
        );
    }

    #[test]
    fn a_failed_point_is_worse_than_any_and_the_search_goes_on() {
        // a region that fails (x0 > 0.8) is avoided
        let f = |x: &[f64]| {
            if x[0] > 0.8 {
                f64::INFINITY
            } else {
                (x[0] - 0.5).powi(2) + x[1] * x[1]
            }
        };
        let (x, v, _) = minimise(f, vec![0.7, 0.9], 300);
        assert!(v < 1e-5 && (x[0] - 0.5).abs() < 3e-3, "{x:?} {v}");
    }
}
