//! What a calibration found, from its evaluated points: each point's figures and misfit, the
//! best point, the points that reproduce each target and every target at once (within its
//! tolerance: the paper's reading precision), how narrowly that set pins each parameter, and a
//! verdict per target in words.

use std::collections::BTreeMap;

use super::misfit::{Score, got_text, score, wanted_text};
use super::params::{CalibrateParams, TracePoint};
use crate::tables::summary::{Value, significant};

/// A continuous parameter counts as pinned to one setting when the points that reproduce a
/// target span at most this fraction of its range.
pub const ONE_SETTING: f64 = 0.1;

/// One evaluated point with its figures.
pub struct Evaluated<'a> {
    /// What the run recorded of it.
    pub trace: &'a TracePoint,
    /// Each target's figure (None: not reported), in target order; empty when it failed.
    pub got: Vec<Option<Value>>,
    /// Each target's score, in target order; empty when it failed.
    pub scores: Vec<Score>,
    /// The sum of the scores' misfits (None: failed).
    pub misfit: Option<f64>,
}

impl Evaluated<'_> {
    /// Whether it reproduces every target.
    pub fn reproduces_all(&self) -> bool {
        self.misfit.is_some() && self.scores.iter().all(|s| s.reproduced)
    }
}

/// Scores the points of `p.trace`; `figure(point, case, figure)` reads an evaluation's figure.
pub fn evaluate<'a>(
    p: &'a CalibrateParams,
    figure: &dyn Fn(usize, &str, &str) -> Option<Value>,
) -> Vec<Evaluated<'a>> {
    p.trace
        .iter()
        .map(|t| {
            if t.failed.is_some() {
                return Evaluated {
                    trace: t,
                    got: vec![],
                    scores: vec![],
                    misfit: None,
                };
            }
            let got: Vec<Option<Value>> = p
                .targets
                .iter()
                .map(|g| figure(t.point, &g.case, &g.figure))
                .collect();
            let scores: Vec<Score> = p
                .targets
                .iter()
                .zip(&got)
                .map(|(g, v)| score(g, v.as_ref()))
                .collect();
            let misfit = Some(scores.iter().map(|s| s.misfit).sum());
            Evaluated {
                trace: t,
                got,
                scores,
                misfit,
            }
        })
        .collect()
}

/// The point with the least misfit (the first of equals).
pub fn best<'a, 'b>(points: &'b [Evaluated<'a>]) -> Option<&'b Evaluated<'a>> {
    points.iter().filter(|e| e.misfit.is_some()).min_by(|a, b| {
        a.misfit
            .unwrap_or(f64::INFINITY)
            .total_cmp(&b.misfit.unwrap_or(f64::INFINITY))
    })
}

/// A point's settings in words: `gain=2.31, reading=strain`.
pub fn settings(p: &CalibrateParams, t: &TracePoint) -> String {
    p.free
        .keys()
        .map(|name| match (t.values.get(name), t.choices.get(name)) {
            (Some(v), _) => format!("{name}={}", significant(*v, 4)),
            (_, Some(c)) => format!("{name}={c}"),
            _ => name.clone(),
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// How a set of points pins one free parameter.
pub struct Spread {
    /// The parameter.
    pub name: String,
    /// The span in words (`1.2 to 3.4 (25% of the range 1 to 10)`, `beta or strain`).
    pub words: String,
    /// Whether the points agree (one choice; at most [`ONE_SETTING`] of the range).
    pub pinned: bool,
    /// The lowest and highest value among them, for a continuous parameter with points.
    pub span: Option<(f64, f64)>,
}

/// How the points `among` pin each free parameter.
pub fn spread(p: &CalibrateParams, among: &[&Evaluated]) -> Vec<Spread> {
    p.free
        .iter()
        .map(|(name, f)| {
            let name = name.clone();
            if let Some([lo, hi]) = f.range {
                let values: Vec<f64> = among
                    .iter()
                    .filter_map(|e| e.trace.values.get(&name).copied())
                    .collect();
                let span = values
                    .iter()
                    .copied()
                    .reduce(f64::min)
                    .zip(values.iter().copied().reduce(f64::max));
                let Some((a, b)) = span else {
                    let words = "no point".to_string();
                    return Spread {
                        name,
                        words,
                        pinned: false,
                        span,
                    };
                };
                let share = (f.coordinate(b) - f.coordinate(a)).abs();
                let words = if values.len() == 1 {
                    format!("{} (one point)", significant(a, 4))
                } else {
                    format!(
                        "{} to {} ({:.0}% of the range {} to {})",
                        significant(a, 4),
                        significant(b, 4),
                        100.0 * share,
                        significant(lo, 4),
                        significant(hi, 4)
                    )
                };
                Spread {
                    name,
                    words,
                    pinned: share <= ONE_SETTING,
                    span,
                }
            } else {
                let mut seen: Vec<&str> = among
                    .iter()
                    .filter_map(|e| e.trace.choices.get(&name).map(String::as_str))
                    .collect();
                seen.sort();
                seen.dedup();
                let (words, pinned) = (seen.join(" or "), seen.len() <= 1);
                Spread {
                    name,
                    words,
                    pinned,
                    span: None,
                }
            }
        })
        .collect()
}

/// The verdict on target `k` in words.
pub fn verdict(p: &CalibrateParams, points: &[Evaluated], k: usize) -> String {
    let t = &p.targets[k];
    let reproducing: Vec<&Evaluated> = points
        .iter()
        .filter(|e| e.scores.get(k).is_some_and(|s| s.reproduced))
        .collect();
    if reproducing.is_empty() {
        let nearest = points
            .iter()
            .filter(|e| !e.scores.is_empty())
            .min_by(|a, b| a.scores[k].misfit.total_cmp(&b.scores[k].misfit));
        return match nearest {
            None => "not reproduced: every evaluation failed".into(),
            Some(e) => format!(
                "not reproduced by any setting tried in the range; nearest: {} = {} (wanted {}) at point {} ({})",
                t.figure,
                got_text(e.got[k].as_ref()),
                wanted_text(t),
                e.trace.point,
                settings(p, e.trace)
            ),
        };
    }
    let spread = spread(p, &reproducing);
    let best = reproducing
        .iter()
        .min_by(|a, b| a.scores[k].misfit.total_cmp(&b.scores[k].misfit))
        .expect("not empty");
    if spread.iter().all(|s| s.pinned) {
        format!(
            "reproduced under one setting: {} ({} = {}, wanted {}; {} of {} points)",
            settings(p, best.trace),
            t.figure,
            got_text(best.got[k].as_ref()),
            wanted_text(t),
            reproducing.len(),
            points.len()
        )
    } else {
        let ranges: Vec<String> = spread
            .iter()
            .map(|s| format!("{} {}", s.name, s.words))
            .collect();
        format!(
            "reproduced by several settings ({} of {} points): {}",
            reproducing.len(),
            points.len(),
            ranges.join("; ")
        )
    }
}

/// The verdicts as a short text document.
pub fn document(
    stage_params: &CalibrateParams,
    points: &[Evaluated],
    evaluations: usize,
) -> String {
    let p = stage_params;
    let mut out = String::from("# Calibration verdicts\n\n");
    let failed = points.iter().filter(|e| e.misfit.is_none()).count();
    out.push_str(&format!(
        "{evaluations} evaluations ({failed} failed) of at most {}; a target is reproduced when its figure is within its tolerance (the paper's reading precision).\n\n",
        p.evaluations
    ));
    out.push_str("## Targets\n\n");
    for (k, t) in p.targets.iter().enumerate() {
        out.push_str(&format!(
            "- **{}** (wanted {}): {}\n",
            t.name(),
            wanted_text(t),
            verdict(p, points, k)
        ));
    }
    out.push_str("\n## Best point\n\n");
    match best(points) {
        None => out.push_str("none: every evaluation failed\n"),
        Some(b) => {
            out.push_str(&format!(
                "point {} ({}), misfit {}: {}\n\n",
                b.trace.point,
                b.trace.phase,
                significant(b.misfit.unwrap_or(0.0), 4),
                settings(p, b.trace)
            ));
            for (k, t) in p.targets.iter().enumerate() {
                out.push_str(&format!(
                    "- {}: {} (wanted {}){}\n",
                    t.name(),
                    got_text(b.got[k].as_ref()),
                    wanted_text(t),
                    if b.scores[k].reproduced {
                        ""
                    } else {
                        ", not reproduced"
                    }
                ));
            }
        }
    }
    out.push_str("\n## Every target at once\n\n");
    let all: Vec<&Evaluated> = points.iter().filter(|e| e.reproduces_all()).collect();
    if all.is_empty() {
        out.push_str("No setting tried reproduces every target at once.\n");
    } else {
        out.push_str(&format!(
            "{} of {} points reproduce every target; there the parameters span:\n\n",
            all.len(),
            points.len()
        ));
        for Spread {
            name,
            words,
            pinned,
            ..
        } in spread(p, &all)
        {
            let how = if pinned {
                "determined"
            } else {
                "not determined by the targets"
            };
            out.push_str(&format!("- {name}: {words} ({how})\n"));
        }
    }
    out
}

/// Each continuous parameter's values, by name, in point order.
pub fn values_by_parameter(p: &CalibrateParams) -> BTreeMap<String, Vec<Option<f64>>> {
    p.continuous()
        .iter()
        .map(|(n, _)| {
            (
                n.to_string(),
                p.trace.iter().map(|t| t.values.get(*n).copied()).collect(),
            )
        })
        .collect()
}
