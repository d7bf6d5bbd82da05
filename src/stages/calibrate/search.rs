//! The calibration's search, as ask and tell: first a space-filling design of the continuous
//! parameters for every combination of choices ([`super::design`]), then a
//! Nelder-Mead refinement ([`super::simplex`]) from each of the `starts` best
//! design points, its choices held, all refinements advancing together so that one round's
//! points run side by side. It never asks for more than `evaluations` points. Given the same
//! values it asks for the same points, so a calibration replays from the cache exactly.

use super::design::latin_hypercube;
use super::simplex::Simplex;

use super::params::CalibrateParams;

/// The size of a refinement's first simplex, as a fraction of every range.
pub const START_SIZE: f64 = 0.15;
/// A refinement stops when its values agree within this (misfit units: tolerances squared).
pub const F_TOLERANCE: f64 = 1e-3;

/// One point to evaluate.
#[derive(Clone, Debug, PartialEq)]
pub struct Proposal {
    /// Its combination of choices (an index into [`CalibrateParams::combinations`]).
    pub combination: usize,
    /// Its continuous coordinates, normalised to [0, 1], in name order.
    pub x: Vec<f64>,
    /// `design` or `refine`.
    pub phase: &'static str,
}

enum Phase {
    Design,
    Refine(Vec<(usize, Simplex)>),
    Done,
}

/// The search.
pub struct Search {
    combinations: usize,
    dims: usize,
    design: usize,
    starts: usize,
    budget: usize,
    x_tolerance: f64,
    seed: u64,
    phase: Phase,
    asked: Vec<Proposal>,
    /// Every point told, with its misfit (infinite: failed).
    pub told: Vec<(Proposal, f64)>,
}

impl Search {
    /// A search for `p`, its design drawn from `seed`.
    pub fn new(p: &CalibrateParams, seed: u64) -> Search {
        Search {
            combinations: p.combinations().len(),
            dims: p.continuous().len(),
            design: p.design,
            starts: p.starts,
            budget: p.evaluations,
            x_tolerance: p.x_tolerance,
            seed,
            phase: Phase::Design,
            asked: Vec::new(),
            told: Vec::new(),
        }
    }

    /// The points of the next round (empty: the search is over).
    pub fn ask(&mut self) -> Vec<Proposal> {
        let room = self.budget.saturating_sub(self.told.len());
        let mut out = Vec::new();
        match &mut self.phase {
            Phase::Design => {
                for c in 0..self.combinations {
                    let seed = self.seed.wrapping_add(c as u64);
                    for x in latin_hypercube(self.design, self.dims, seed) {
                        out.push(Proposal {
                            combination: c,
                            x,
                            phase: "design",
                        });
                    }
                }
                out.truncate(room);
            }
            Phase::Refine(simplexes) => {
                for (c, s) in simplexes.iter_mut() {
                    let points = s.ask();
                    if out.len() + points.len() > room {
                        // this refinement's next step does not fit in the budget
                        s.stop();
                        continue;
                    }
                    out.extend(points.into_iter().map(|x| Proposal {
                        combination: *c,
                        x,
                        phase: "refine",
                    }));
                }
            }
            Phase::Done => {}
        }
        self.asked = out.clone();
        out
    }

    /// The misfits of the points [`Search::ask`] gave, in its order (infinite: failed).
    pub fn tell(&mut self, misfits: &[f64]) {
        let asked = std::mem::take(&mut self.asked);
        self.told
            .extend(asked.iter().cloned().zip(misfits.iter().copied()));
        match &mut self.phase {
            Phase::Design => {
                self.phase = if self.dims == 0 || self.starts == 0 {
                    Phase::Done
                } else {
                    Phase::Refine(self.starting_points())
                };
            }
            Phase::Refine(simplexes) => {
                let mut at = 0;
                for (_, s) in simplexes.iter_mut() {
                    let n = s.ask().len();
                    if n > 0 {
                        s.tell(&misfits[at..at + n]);
                        at += n;
                    }
                }
                if simplexes.iter().all(|(_, s)| s.done()) {
                    self.phase = Phase::Done;
                }
            }
            Phase::Done => {}
        }
    }

    /// Simplexes from the `starts` best design points that did not fail, no two with the same
    /// misfit (within [`F_TOLERANCE`]): points on one plateau of the misfit (every rupture
    /// arrested at the same place) would start refinements that stop at once, and a second
    /// start there adds nothing.
    fn starting_points(&self) -> Vec<(usize, Simplex)> {
        let mut ranked: Vec<&(Proposal, f64)> =
            self.told.iter().filter(|(_, f)| f.is_finite()).collect();
        ranked.sort_by(|a, b| a.1.total_cmp(&b.1));
        let mut out: Vec<(usize, Simplex)> = Vec::new();
        let mut values: Vec<f64> = Vec::new();
        for (p, f) in ranked {
            if out.len() == self.starts {
                break;
            }
            if values.iter().any(|v| (v - f).abs() <= F_TOLERANCE) {
                continue;
            }
            values.push(*f);
            out.push((
                p.combination,
                Simplex::new(p.x.clone(), *f, START_SIZE, self.x_tolerance, F_TOLERANCE),
            ));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stages::calibrate::params::{Free, Target, Wanted};

    fn params(evaluations: usize) -> CalibrateParams {
        let range = |lo, hi| Free {
            range: Some([lo, hi]),
            log: false,
            choices: None,
            set: vec!["x".into()],
        };
        let mut free = std::collections::BTreeMap::new();
        free.insert("a".to_string(), range(0.0, 1.0));
        free.insert("b".to_string(), range(0.0, 1.0));
        free.insert(
            "k".to_string(),
            Free {
                range: None,
                log: false,
                choices: Some(
                    [
                        ("p".to_string(), serde_yaml::Value::Null),
                        ("q".to_string(), serde_yaml::Value::Null),
                    ]
                    .into(),
                ),
                set: vec!["y".into()],
            },
        );
        CalibrateParams {
            cases: vec!["c".into()],
            free,
            targets: vec![Target {
                case: "c".into(),
                figure: "f".into(),
                value: Some(Wanted::Number(0.0)),
                at_least: None,
                at_most: None,
                tolerance: Some(1.0),
                weight: 1.0,
                label: None,
                missing: None,
            }],
            design: 6,
            starts: 2,
            evaluations,
            x_tolerance: 0.002,
            trace: vec![],
        }
    }

    /// Runs the search on `f(combination, x)`; returns the points told.
    fn drive(p: &CalibrateParams, f: impl Fn(usize, &[f64]) -> f64) -> Vec<(Proposal, f64)> {
        let mut s = Search::new(p, 11);
        loop {
            let batch = s.ask();
            if batch.is_empty() {
                break;
            }
            let values: Vec<f64> = batch.iter().map(|q| f(q.combination, &q.x)).collect();
            s.tell(&values);
        }
        s.told
    }

    #[test]
    fn the_design_covers_every_choice_then_refinement_finds_the_minimum() {
        // the minimum is under choice 1 at (0.62, 0.27), read to 0.01 (misfits count
        // tolerances squared)
        let f = |c: usize, x: &[f64]| {
            1e4 * ((x[0] - 0.62).powi(2) + (x[1] - 0.27).powi(2)) + if c == 1 { 0.0 } else { 50.0 }
        };
        let told = drive(&params(200), f);
        let design: Vec<_> = told.iter().filter(|(p, _)| p.phase == "design").collect();
        assert_eq!(design.len(), 12);
        assert_eq!(design.iter().filter(|(p, _)| p.combination == 0).count(), 6);
        let best = told.iter().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
        assert_eq!(best.0.combination, 1);
        assert!(
            (best.0.x[0] - 0.62).abs() < 0.01 && (best.0.x[1] - 0.27).abs() < 0.01,
            "{:?}",
            best.0.x
        );
        assert!(told.len() <= 200);
    }

    #[test]
    fn the_budget_is_never_exceeded_and_the_same_values_give_the_same_points() {
        let f = |_: usize, x: &[f64]| (x[0] - 0.3).powi(2) + x[1];
        for budget in [12, 13, 20, 31] {
            let told = drive(&params(budget), f);
            assert!(told.len() <= budget, "{} > {budget}", told.len());
        }
        assert_eq!(drive(&params(40), f), drive(&params(40), f));
    }
}
