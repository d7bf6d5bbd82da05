//! Time series: reaction sums on the supports (Figures 5.3.2, 5.3.3, 7.3.6; the shear box's
//! boundary forces, 4.3.3), the shear box's area (4.3.4) and crack counts per time bin (4.3.5),
//! the speed decay while damping to rest (5.2.3), displacement histories along lines, and the
//! second crack's trials (7.3.1).

use super::{FigureKind, Input, columns, f64s, label};
use crate::report::chart::{Axis, Figure, Layer, Mark, Panel};
use crate::tables::{Columns, Table};

pub const FORCES: FigureKind = FigureKind {
    name: "forces",
    about: "reaction force sums on the supports against time (Figures 5.3.2, 5.3.3, 7.3.6; \
            the shear box's boundary forces, 4.3.3)",
    draw: forces,
};

pub const AREA: FigureKind = FigureKind {
    name: "area",
    about: "the area inside the shear box's wall ring against time (Figure 4.3.4)",
    draw: area,
};

pub const CRACK_COUNTS: FigureKind = FigureKind {
    name: "crack_counts",
    about: "cracks per time bin (Figure 4.3.5)",
    draw: crack_counts,
};

pub const REST_DECAY: FigureKind = FigureKind {
    name: "rest_decay",
    about: "the mean element speed while the model is damped to rest (Figure 5.2.3)",
    draw: rest_decay,
};

pub const HISTORIES: FigureKind = FigureKind {
    name: "histories",
    about: "the horizontal displacement of each watched line against time",
    draw: histories,
};

pub const TRIALS: FigureKind = FigureKind {
    name: "trials",
    about: "cracks of each trial against the second crack's offset from the first (7.3.1)",
    draw: trials,
};

/// Series with more members than this are thinned to this many, evenly.
const MOST_SERIES: usize = 10;

/// `bottom_x0146_fx_n` -> `x = 146 m`; a sum keeps its name.
fn station(column: &str) -> Option<String> {
    let (_, rest) = column.split_once("_x")?;
    let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
    (digits.len() == 4).then(|| format!("x = {} m", digits.trim_start_matches('0')))
}

fn thinned<T: Clone>(items: &[T]) -> Vec<T> {
    if items.len() <= MOST_SERIES {
        return items.to_vec();
    }
    (0..MOST_SERIES)
        .map(|k| items[k * (items.len() - 1) / (MOST_SERIES - 1)].clone())
        .collect()
}

fn lines(
    t: &Table,
    x: &[f64],
    names: &[String],
    label: impl Fn(&str) -> String,
) -> Result<Vec<Layer>, String> {
    names
        .iter()
        .enumerate()
        .map(|(k, c)| {
            Ok(Layer::new(
                label(c),
                k,
                Mark::Line(x.iter().copied().zip(f64s(t, c)?).collect()),
            ))
        })
        .collect()
}

fn forces(input: &Input) -> Result<Option<Figure>, String> {
    let Some(t) = input.table("forces") else {
        return Ok(None);
    };
    let time = f64s(t, "time_s")?;
    let force_columns: Vec<String> = columns(t)
        .into_iter()
        .filter(|c| c.ends_with("_fx_n") || c.ends_with("_fz_n"))
        .collect();
    let sums: Vec<String> = force_columns
        .iter()
        .filter(|c| station(c).is_none())
        .cloned()
        .collect();
    let stations: Vec<String> = force_columns
        .iter()
        .filter(|c| station(c).is_some() && c.ends_with("_fx_n"))
        .cloned()
        .collect();
    let x = Axis::linear(label(t, "time_s", "time"));
    let mut panels = Vec::new();
    if !sums.is_empty() {
        panels.push(Panel {
            title: format!("{}: reaction sums on the supports", input.stage),
            x: x.clone(),
            y: Axis::linear("force, N"),
            layers: lines(t, &time, &sums, |c| c.trim_end_matches("_n").to_string())?,
            equal_aspect: false,
        });
    }
    if !stations.is_empty() {
        let stations = thinned(&stations);
        panels.push(Panel {
            title: format!("{}: horizontal reaction below each station", input.stage),
            x,
            y: Axis::linear("horizontal force, N"),
            layers: lines(t, &time, &stations, |c| station(c).unwrap_or_default())?,
            equal_aspect: false,
        });
    }
    if panels.is_empty() {
        return Ok(None);
    }
    Ok(Some(Figure {
        name: "forces".into(),
        title: format!(
            "{}: reaction forces on the supports against time",
            input.stage
        ),
        columns: 1,
        panels,
    }))
}

/// A one-panel figure of `y` against `x` of table `t`.
fn single(
    input: &Input,
    t: &Table,
    name: &str,
    what: (&str, &str),
    columns: (&str, &str),
    log_y: bool,
) -> Result<Option<Figure>, String> {
    let points: Vec<(f64, f64)> = f64s(t, columns.0)?
        .into_iter()
        .zip(f64s(t, columns.1)?)
        .collect();
    let y = label(t, columns.1, what.1);
    Ok(Some(Figure::one(
        name,
        format!("{}: {}", input.stage, what.0),
        Panel {
            title: format!("{}: {}", input.stage, what.0),
            x: Axis::linear(label(t, columns.0, "time")),
            y: if log_y { Axis::log(y) } else { Axis::linear(y) },
            layers: vec![Layer::new(what.1, 0, Mark::Line(points)).unlabelled()],
            equal_aspect: false,
        },
    )))
}

fn area(input: &Input) -> Result<Option<Figure>, String> {
    match input.table("area") {
        None => Ok(None),
        Some(t) => single(
            input,
            t,
            "area",
            ("area inside the wall ring", "area"),
            ("time_since_shear_start_s", "area_m2"),
            false,
        ),
    }
}

fn rest_decay(input: &Input) -> Result<Option<Figure>, String> {
    match input.table("rest_decay") {
        None => Ok(None),
        Some(t) => single(
            input,
            t,
            "rest_decay",
            ("mean speed while damping to rest", "mean element speed"),
            ("time_since_rest_start_s", "mean_speed_m_per_s"),
            true,
        ),
    }
}

fn crack_counts(input: &Input) -> Result<Option<Figure>, String> {
    let Some(t) = input.table("crack_counts") else {
        return Ok(None);
    };
    let start = f64s(t, "bin_start_since_shear_start_s")?;
    let counts = Columns(&t.batch)
        .i64s("cracks")
        .or_else(|_| {
            Columns(&t.batch)
                .u64s("cracks")
                .map(|v| v.into_iter().map(|c| c as i64).collect())
        })
        .map_err(|e| format!("table crack_counts: {e}"))?;
    let width = if start.len() > 1 {
        start[1] - start[0]
    } else {
        1.0
    };
    let bars = start
        .iter()
        .zip(&counts)
        .map(|(&s, &c)| (s, s + width, c as f64))
        .collect();
    Ok(Some(Figure::one(
        "crack_counts",
        format!("{}: cracks per time bin", input.stage),
        Panel {
            title: format!("{}: cracks per {:.3} s", input.stage, width),
            x: Axis::linear(label(
                t,
                "bin_start_since_shear_start_s",
                "time since the shear starts",
            )),
            y: Axis::linear("cracks in the bin"),
            layers: vec![Layer::new("cracks", 0, Mark::Bars(bars)).unlabelled()],
            equal_aspect: false,
        },
    )))
}

fn histories(input: &Input) -> Result<Option<Figure>, String> {
    let Some(t) = input.table("histories") else {
        return Ok(None);
    };
    let time = f64s(t, "time_s")?;
    let names: Vec<String> = columns(t)
        .into_iter()
        .filter(|c| c.ends_with("_ux_m"))
        .collect();
    if names.is_empty() {
        return Ok(None);
    }
    Ok(Some(Figure::one(
        "histories",
        format!("{}: displacement of each watched line", input.stage),
        Panel {
            title: format!("{}: horizontal displacement of each line", input.stage),
            x: Axis::linear(label(t, "time_s", "time")),
            y: Axis::linear(label(t, &names[0], "horizontal displacement")),
            layers: lines(t, &time, &thinned(&names), |c| {
                c.trim_end_matches("_ux_m").to_string()
            })?,
            equal_aspect: false,
        },
    )))
}

fn trials(input: &Input) -> Result<Option<Figure>, String> {
    let Some(t) = input.table("trials") else {
        return Ok(None);
    };
    let c = Columns(&t.batch);
    let err = |e: crate::tables::TableError| format!("table trials: {e}");
    let offset = c.i64s("offset_elements").map_err(err)?;
    let cracks = c.i64s("cracks").map_err(err)?;
    let propagated = c.bools("propagated").map_err(err)?;
    let pick = |p: bool| -> Vec<(f64, f64)> {
        (0..offset.len())
            .filter(|&k| propagated[k] == p)
            .map(|k| (offset[k] as f64, cracks[k] as f64))
            .collect()
    };
    Ok(Some(Figure::one(
        "trials",
        format!("{}: the second crack's trials", input.stage),
        Panel {
            title: format!("{}: cracks of each trial", input.stage),
            x: Axis::linear("offset of the second crack from the first, elements"),
            y: Axis::linear("cracks"),
            layers: vec![
                Layer::new("propagated", 1, Mark::Points(pick(true), 6)),
                Layer::new("did not propagate", 0, Mark::Points(pick(false), 6)),
            ],
            equal_aspect: false,
        },
    )))
}
