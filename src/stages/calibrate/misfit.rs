//! How far a case's figure is from its target, in tolerances: a number `r = (got - wanted) /
//! tolerance` adds `weight * r^2` and is reproduced when `|r| <= 1`; a bound adds nothing
//! inside it and `weight * (distance / tolerance)^2` outside; a yes/no or a word adds nothing
//! when it matches and [`MISMATCH`] when not; a figure the case did not measure (null: no
//! rupture speed for a rupture that arrested) adds the target's `missing`, by default
//! [`MISSING`].

use super::params::{Target, Wanted};
use crate::tables::summary::Value;

/// What a wrong yes/no or word adds (as a number two tolerances off).
pub const MISMATCH: f64 = 4.0;
/// What a figure that was not measured adds (as a number three tolerances off).
pub const MISSING: f64 = 9.0;

/// One target scored.
#[derive(Clone, Debug, PartialEq)]
pub struct Score {
    /// Its weighted share of the misfit.
    pub misfit: f64,
    /// Whether it reads as the paper's figure.
    pub reproduced: bool,
}

/// The score of `got` (None: the case reports no such figure) against `t`.
pub fn score(t: &Target, got: Option<&Value>) -> Score {
    let number = match got {
        Some(Value::Number(x)) => Some(*x),
        Some(Value::Count(n)) => Some(*n as f64),
        _ => None,
    };
    let tolerance = t.tolerance.unwrap_or(1.0);
    let (share, reproduced) = match (&t.value, number, got) {
        (Some(Wanted::Number(w)), Some(x), _) => {
            let r = (x - w) / tolerance;
            (r * r, r.abs() <= 1.0)
        }
        (Some(Wanted::Bool(w)), _, Some(Value::Bool(b))) => matched(w == b),
        (Some(Wanted::Text(w)), _, Some(Value::Text(s))) => matched(w == s),
        (None, Some(x), _) => {
            let outside = match (t.at_least, t.at_most) {
                (Some(lo), _) if x < lo => lo - x,
                (_, Some(hi)) if x > hi => x - hi,
                _ => 0.0,
            };
            let r = outside / tolerance;
            (r * r, outside == 0.0)
        }
        (Some(Wanted::Bool(_) | Wanted::Text(_)), _, Some(Value::Number(_) | Value::Count(_))) => {
            matched(false)
        }
        _ => (t.missing.unwrap_or(MISSING), false),
    };
    Score {
        misfit: t.weight * share,
        reproduced,
    }
}

fn matched(yes: bool) -> (f64, bool) {
    if yes { (0.0, true) } else { (MISMATCH, false) }
}

/// The value wanted, as a person reads it (`2270 ± 92`, `yes`, `at most 800 (± 25)`).
pub fn wanted_text(t: &Target) -> String {
    let tol = t
        .tolerance
        .map(|x| format!(" ± {}", crate::tables::summary::significant(x, 3)));
    match (&t.value, t.at_least, t.at_most) {
        (Some(Wanted::Number(v)), _, _) => format!(
            "{}{}",
            crate::tables::summary::significant(*v, 4),
            tol.unwrap_or_default()
        ),
        (Some(Wanted::Bool(b)), _, _) => crate::tables::summary::yes_no(*b).to_string(),
        (Some(Wanted::Text(s)), _, _) => s.clone(),
        (None, Some(lo), _) => format!("at least {}", crate::tables::summary::significant(lo, 4)),
        (None, _, Some(hi)) => format!("at most {}", crate::tables::summary::significant(hi, 4)),
        _ => String::new(),
    }
}

/// A figure's value as a person reads it (`null` when not measured).
pub fn got_text(got: Option<&Value>) -> String {
    match got {
        Some(Value::Number(x)) => crate::tables::summary::significant(*x, 4),
        Some(Value::Count(n)) => n.to_string(),
        Some(Value::Text(s)) => s.clone(),
        Some(Value::Bool(b)) => crate::tables::summary::yes_no(*b).to_string(),
        Some(Value::Missing) => "null".into(),
        None => "not reported".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn target(value: Option<Wanted>, tolerance: Option<f64>) -> Target {
        Target {
            case: "c".into(),
            figure: "f".into(),
            value,
            at_least: None,
            at_most: None,
            tolerance,
            weight: 2.0,
            label: None,
            missing: None,
        }
    }

    #[test]
    fn numbers_count_in_tolerances_and_words_match_or_not() {
        let t = target(Some(Wanted::Number(2270.0)), Some(92.0));
        let s = score(&t, Some(&Value::Number(2270.0 + 46.0)));
        assert_eq!(
            s,
            Score {
                misfit: 2.0 * 0.25,
                reproduced: true
            }
        );
        let s = score(&t, Some(&Value::Number(2270.0 - 184.0)));
        assert_eq!(
            s,
            Score {
                misfit: 2.0 * 4.0,
                reproduced: false
            }
        );
        assert_eq!(
            score(&t, Some(&Value::Missing)),
            Score {
                misfit: 2.0 * MISSING,
                reproduced: false
            }
        );
        assert_eq!(score(&t, None).misfit, 2.0 * MISSING);
        let far = Target {
            missing: Some(100.0),
            ..t.clone()
        };
        assert_eq!(score(&far, Some(&Value::Missing)).misfit, 2.0 * 100.0);
        let yes = target(Some(Wanted::Bool(true)), None);
        assert!(score(&yes, Some(&Value::Bool(true))).reproduced);
        assert_eq!(
            score(&yes, Some(&Value::Bool(false))).misfit,
            2.0 * MISMATCH
        );
        let word = target(Some(Wanted::Text("arrested".into())), None);
        assert!(score(&word, Some(&Value::Text("arrested".into()))).reproduced);
        assert!(!score(&word, Some(&Value::Text("through".into()))).reproduced);
    }

    #[test]
    fn a_bound_costs_nothing_inside_and_grows_outside() {
        let mut t = target(None, Some(25.0));
        t.at_most = Some(800.0);
        assert_eq!(
            score(&t, Some(&Value::Number(760.0))),
            Score {
                misfit: 0.0,
                reproduced: true
            }
        );
        assert_eq!(
            score(&t, Some(&Value::Number(850.0))),
            Score {
                misfit: 2.0 * 4.0,
                reproduced: false
            }
        );
        assert_eq!(wanted_text(&t), "at most 800.0");
    }
}
