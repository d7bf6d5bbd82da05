//! A calibration's misfit against each free parameter (`stages/calibrate`): a panel per
//! parameter, a dot per evaluated point (design and refinement apart; the points that
//! reproduce every target ringed in green). Choices stand at 0, 1, ... in name order, the
//! panel's title saying which is which. The misfit is drawn as 1 + misfit on a log axis, so a
//! point that meets every target exactly (misfit 0) stands on the axis's floor. A parameter
//! searched on a log scale (`log: true`) has a log axis.

use arrow_array::cast::AsArray;

use super::{FigureKind, Input, opt_f64s};
use crate::report::chart::{Axis, Figure, Layer, Mark, Panel};

/// The figure.
pub const MISFIT: FigureKind = FigureKind {
    name: "calibration_misfit",
    about: "misfit against each free parameter",
    draw,
};

fn draw(input: &Input) -> Result<Option<Figure>, String> {
    let Some(t) = input.table("calibration_points") else {
        return Ok(None);
    };
    let schema = t.batch.schema();
    let misfit = opt_f64s(t, "misfit")?;
    let phase = super::strings(t, "phase")?;
    let all: Vec<Option<bool>> = match t.batch.column_by_name("reproduces_all") {
        Some(c) => c.as_boolean().iter().collect(),
        None => vec![None; misfit.len()],
    };
    let mut panels = Vec::new();
    for field in schema.fields() {
        let Some(kind) = field.metadata().get("free_parameter") else {
            continue;
        };
        let name = field.name();
        let ranged = kind == "range" || kind == "log_range";
        let (xs, title): (Vec<Option<f64>>, String) = if ranged {
            (opt_f64s(t, name)?, format!("misfit against {name}"))
        } else {
            let labels: Vec<Option<String>> = t
                .batch
                .column_by_name(name)
                .map(|c| {
                    c.as_string::<i32>()
                        .iter()
                        .map(|s| s.map(str::to_string))
                        .collect()
                })
                .unwrap_or_default();
            let mut known: Vec<String> = labels.iter().flatten().cloned().collect();
            known.sort();
            known.dedup();
            let xs = labels
                .iter()
                .map(|l| {
                    l.as_ref()
                        .and_then(|l| known.iter().position(|k| k == l))
                        .map(|k| k as f64)
                })
                .collect();
            let legend: Vec<String> = known
                .iter()
                .enumerate()
                .map(|(k, l)| format!("{k} = {l}"))
                .collect();
            (xs, format!("misfit against {name} ({})", legend.join(", ")))
        };
        let pick = |wanted: &dyn Fn(usize) -> bool| -> Vec<(f64, f64)> {
            (0..misfit.len())
                .filter(|&i| wanted(i))
                .filter_map(|i| Some((xs[i]?, 1.0 + misfit[i]?)))
                .collect()
        };
        let mut layers = vec![
            Layer::new(
                "design",
                0,
                Mark::Points(pick(&|i| phase[i] == "design"), 4),
            ),
            Layer::new(
                "refinement",
                1,
                Mark::Points(pick(&|i| phase[i] != "design"), 3),
            ),
        ];
        let good = pick(&|i| all[i] == Some(true));
        if !good.is_empty() {
            layers.insert(
                0,
                Layer::new("reproduces every target", 2, Mark::Points(good, 8)),
            );
        }
        panels.push(Panel {
            title,
            // a parameter searched on a log scale is drawn on one
            x: if kind == "log_range" {
                Axis::log(name.clone())
            } else {
                Axis::linear(name.clone())
            },
            y: Axis::log("1 + misfit (weighted squared deviations in tolerances)"),
            layers,
            equal_aspect: false,
        });
    }
    if panels.is_empty() || misfit.iter().all(Option::is_none) {
        return Ok(None);
    }
    Ok(Some(Figure {
        name: "calibration_misfit".into(),
        title: format!("{}: misfit against each free parameter", input.stage),
        columns: panels.len().min(2),
        panels,
    }))
}
