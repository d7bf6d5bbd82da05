//! The stage-specific output tables: what a stage records over time or per trial, beside the
//! state tables. SI units, each in its field's metadata and in the column's suffix. A column
//! called `time_s` is the model's clock (that of `cracks` and `forces`); a time from another
//! origin says it in its name (`time_since_incitation_s`, `time_since_rest_start_s`,
//! `time_since_shear_start_s`).

use super::{Table, TableBuilder};

/// The `rest_decay` table: time_since_rest_start_s (since damping started), mean_speed_m_per_s
/// (of the inner elements), then `<group>_fx_n`, `<group>_fz_n` for each watched group
/// (`reactions[row][g]`).
pub fn rest_decay_table(
    time: &[f64],
    mean_speed: &[f64],
    names: &[&str],
    reactions: &[Vec<(f64, f64)>],
) -> Table {
    let mut b = TableBuilder::new("rest_decay")
        .f64s("time_since_rest_start_s", time.iter().copied())
        .unit("s")
        .f64s("mean_speed_m_per_s", mean_speed.iter().copied())
        .unit("m/s");
    for (g, name) in names.iter().enumerate() {
        b = b
            .f64s(
                &format!("{name}_fx_n"),
                reactions.iter().map(|row| row[g].0),
            )
            .unit("N")
            .f64s(
                &format!("{name}_fz_n"),
                reactions.iter().map(|row| row[g].1),
            )
            .unit("N");
    }
    b.build()
}

/// The `rupture_front` table: each advance of the front, as time_s (the model's clock, as in
/// `cracks`), time_since_incitation_s (`time_s` - `incited_at`), distance_m (from the
/// incitation) and its position x_m = origin + distance.
pub fn rupture_front_table(advances: &[(f64, f64)], origin: f64, incited_at: f64) -> Table {
    TableBuilder::new("rupture_front")
        .f64s("time_s", advances.iter().map(|a| a.0 + incited_at))
        .unit("s")
        .f64s("time_since_incitation_s", advances.iter().map(|a| a.0))
        .unit("s")
        .f64s("distance_m", advances.iter().map(|a| a.1))
        .unit("m")
        .f64s("x_m", advances.iter().map(|a| a.1 + origin))
        .unit("m")
        .build()
}

/// One trial of a second-crack stage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrialRow {
    /// Elements between the two cracks.
    pub offset: i64,
    /// Whether a rupture spread from them.
    pub propagated: bool,
    /// Pore springs that cracked.
    pub cracks: i64,
    /// Left end of the cracked zone, m.
    pub left: f64,
    /// Right end of the cracked zone, m.
    pub right: f64,
    /// From the second crack to the first crack beyond the sites, s (None if none).
    pub start_delay: Option<f64>,
}

/// The `trials` table: offset_elements, propagated, cracks, left_m, right_m, start_delay_s.
pub fn trials_table(trials: &[TrialRow]) -> Table {
    TableBuilder::new("trials")
        .i64s("offset_elements", trials.iter().map(|t| t.offset))
        .unit("1")
        .bools("propagated", trials.iter().map(|t| t.propagated))
        .i64s("cracks", trials.iter().map(|t| t.cracks))
        .unit("1")
        .f64s("left_m", trials.iter().map(|t| t.left))
        .unit("m")
        .f64s("right_m", trials.iter().map(|t| t.right))
        .unit("m")
        .opt_f64s("start_delay_s", trials.iter().map(|t| t.start_delay))
        .unit("s")
        .build()
}

/// One element's displacement at a station of a shear box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisplacementRow {
    /// The station: time since shearing started, s.
    pub station: f64,
    /// The element.
    pub id: u32,
    /// Its position at the station, m.
    pub x: f64,
    /// Its position at the station, m.
    pub z: f64,
    /// Its displacement since shearing started, m.
    pub ux: f64,
    /// Its displacement since shearing started, m.
    pub uz: f64,
}

/// The `displacements` table: time_since_shear_start_s (the station), id, x_m, z_m, ux_m, uz_m.
pub fn displacements_table(rows: &[DisplacementRow]) -> Table {
    TableBuilder::new("displacements")
        .f64s("time_since_shear_start_s", rows.iter().map(|r| r.station))
        .unit("s")
        .u32s("id", rows.iter().map(|r| r.id))
        .unit("1")
        .f64s("x_m", rows.iter().map(|r| r.x))
        .unit("m")
        .f64s("z_m", rows.iter().map(|r| r.z))
        .unit("m")
        .f64s("ux_m", rows.iter().map(|r| r.ux))
        .unit("m")
        .f64s("uz_m", rows.iter().map(|r| r.uz))
        .unit("m")
        .build()
}

/// The `area` table: time_since_shear_start_s, area_m2 (inside the wall ring).
pub fn area_table(time: &[f64], area: &[f64]) -> Table {
    TableBuilder::new("area")
        .f64s("time_since_shear_start_s", time.iter().copied())
        .unit("s")
        .f64s("area_m2", area.iter().copied())
        .unit("m^2")
        .build()
}

/// The `crack_counts` table: bin_start_since_shear_start_s, cracks (a count per bin of `bin`
/// seconds).
pub fn crack_counts_table(bin: f64, counts: &[usize]) -> Table {
    TableBuilder::new("crack_counts")
        .f64s(
            "bin_start_since_shear_start_s",
            (0..counts.len()).map(|b| b as f64 * bin),
        )
        .unit("s")
        .i64s("cracks", counts.iter().map(|&c| c as i64))
        .unit("1")
        .build()
}

/// The `histories` table: time_s (the model's clock, as in `forces`), then `line<k>_ux_m` for
/// each recorded element, k from 1.
pub fn histories_table(time: &[f64], series: &[Vec<f64>]) -> Table {
    let mut b = TableBuilder::new("histories")
        .f64s("time_s", time.iter().copied())
        .unit("s");
    for (h, s) in series.iter().enumerate() {
        b = b
            .f64s(&format!("line{}_ux_m", h + 1), s.iter().copied())
            .unit("m");
    }
    b.build()
}

/// One row of a report's `cases` table; None where the case has no such figure (a velocity
/// never measured, an arrest that did not happen, a stage that is not a rupture).
#[derive(Clone, Debug, PartialEq)]
pub struct CaseRow {
    /// The stage it reads.
    pub stage: String,
    /// What the row is.
    pub label: String,
    /// Vr, m/s.
    pub velocity: Option<f64>,
    /// Vr/Vp.
    pub over_vp: Option<f64>,
    /// Vr over the measured P-wave speed in compression.
    pub over_measured_p: Option<f64>,
    /// Vr over the measured P-wave speed in tension.
    pub over_measured_p_tension: Option<f64>,
    /// The fit's relative error.
    pub error: Option<f64>,
    /// `reached_end`, `end_effect`, `arrested`, `time_limit` (None: not a rupture).
    pub outcome: Option<String>,
    /// Whether the front arrested (None: not a rupture).
    pub arrested: Option<bool>,
    /// Where it arrested, m.
    pub arrest_x: Option<f64>,
    /// Where the front got to, m.
    pub front_x: Option<f64>,
    /// How far short of the last breakable pore springs it stopped, m.
    pub end_distance: Option<f64>,
    /// Tension cracks.
    pub tension: Option<i64>,
    /// Shear cracks.
    pub shear: Option<i64>,
    /// Other findings, in words.
    pub notes: String,
    /// The paper's Vr, m/s.
    pub paper_velocity: Option<f64>,
    /// What the paper reports.
    pub paper: String,
}

/// The `cases` table of a report (`case_stage`: the stage a case reads): the figures have the names and units of the rupture
/// stages' summary tables.
pub fn cases_table(rows: &[CaseRow]) -> Table {
    let f = |get: fn(&CaseRow) -> Option<f64>| rows.iter().map(get);
    TableBuilder::new("cases")
        .strings("case_stage", rows.iter().map(|r| r.stage.as_str()))
        .strings("label", rows.iter().map(|r| r.label.as_str()))
        .f64s_of("rupture_velocity_m_per_s", "m/s", f(|r| r.velocity))
        .f64s_of("vr_over_vp", "1", f(|r| r.over_vp))
        .f64s_of(
            "vr_over_measured_p_compression",
            "1",
            f(|r| r.over_measured_p),
        )
        .f64s_of(
            "vr_over_measured_p_tension",
            "1",
            f(|r| r.over_measured_p_tension),
        )
        .f64s_of("rupture_velocity_relative_error", "1", f(|r| r.error))
        .opt_strings("outcome", rows.iter().map(|r| r.outcome.as_deref()))
        .opt_bools("arrested", rows.iter().map(|r| r.arrested))
        .f64s_of("arrest_x_m", "m", f(|r| r.arrest_x))
        .f64s_of("front_x_m", "m", f(|r| r.front_x))
        .f64s_of("end_distance_m", "m", f(|r| r.end_distance))
        .opt_i64s("tension_cracks", rows.iter().map(|r| r.tension))
        .unit("1")
        .opt_i64s("shear_cracks", rows.iter().map(|r| r.shear))
        .unit("1")
        .strings("notes", rows.iter().map(|r| r.notes.as_str()))
        .f64s_of("paper_velocity_m_per_s", "m/s", f(|r| r.paper_velocity))
        .strings("paper", rows.iter().map(|r| r.paper.as_str()))
        .build()
}
