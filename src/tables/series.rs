//! The stage-specific output tables: what a stage records over time or per trial, beside the
//! state tables. SI units; times in seconds, as each table's doc says from when.

use super::{Table, TableBuilder};

/// The `rest_decay` table: time (s, since damping started), mean_speed (m/s, of the inner
/// elements), then `<group>_fx`, `<group>_fz` (N) for each watched group (`reactions[row][g]`).
pub fn rest_decay_table(
    time: &[f64],
    mean_speed: &[f64],
    names: &[&str],
    reactions: &[Vec<(f64, f64)>],
) -> Table {
    let mut b = TableBuilder::new("rest_decay")
        .f64s("time", time.iter().copied())
        .f64s("mean_speed", mean_speed.iter().copied());
    for (g, name) in names.iter().enumerate() {
        b = b
            .f64s(&format!("{name}_fx"), reactions.iter().map(|row| row[g].0))
            .f64s(&format!("{name}_fz"), reactions.iter().map(|row| row[g].1));
    }
    b.build()
}

/// The `rupture_front` table: each advance of the front, as (time since incitation in s,
/// distance from the incitation in m), with its position x = origin + distance (m).
pub fn rupture_front_table(advances: &[(f64, f64)], origin: f64) -> Table {
    TableBuilder::new("rupture_front")
        .f64s("time", advances.iter().map(|a| a.0))
        .f64s("distance", advances.iter().map(|a| a.1))
        .f64s("x", advances.iter().map(|a| a.1 + origin))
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
    /// From the second crack to the first crack beyond the sites, s.
    pub start_delay: f64,
}

/// The `trials` table: offset_elements, propagated, cracks, left_m, right_m, start_delay_s.
pub fn trials_table(trials: &[TrialRow]) -> Table {
    TableBuilder::new("trials")
        .i64s("offset_elements", trials.iter().map(|t| t.offset))
        .bools("propagated", trials.iter().map(|t| t.propagated))
        .i64s("cracks", trials.iter().map(|t| t.cracks))
        .f64s("left_m", trials.iter().map(|t| t.left))
        .f64s("right_m", trials.iter().map(|t| t.right))
        .f64s("start_delay_s", trials.iter().map(|t| t.start_delay))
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

/// The `displacements` table: station_s, id, x, z, ux, uz.
pub fn displacements_table(rows: &[DisplacementRow]) -> Table {
    TableBuilder::new("displacements")
        .f64s("station_s", rows.iter().map(|r| r.station))
        .u32s("id", rows.iter().map(|r| r.id))
        .f64s("x", rows.iter().map(|r| r.x))
        .f64s("z", rows.iter().map(|r| r.z))
        .f64s("ux", rows.iter().map(|r| r.ux))
        .f64s("uz", rows.iter().map(|r| r.uz))
        .build()
}

/// The `area` table: time (s since shearing started), area_m2 (inside the wall ring).
pub fn area_table(time: &[f64], area: &[f64]) -> Table {
    TableBuilder::new("area")
        .f64s("time", time.iter().copied())
        .f64s("area_m2", area.iter().copied())
        .build()
}

/// The `crack_counts` table: bin_start_s, cracks (per bin of `bin` seconds).
pub fn crack_counts_table(bin: f64, counts: &[usize]) -> Table {
    TableBuilder::new("crack_counts")
        .f64s("bin_start_s", (0..counts.len()).map(|b| b as f64 * bin))
        .f64s("cracks", counts.iter().map(|&c| c as f64))
        .build()
}

/// The `histories` table: time (s), then `line<k>_ux` (m) for each recorded element, k from 1.
pub fn histories_table(time: &[f64], series: &[Vec<f64>]) -> Table {
    let mut b = TableBuilder::new("histories").f64s("time", time.iter().copied());
    for (h, s) in series.iter().enumerate() {
        b = b.f64s(&format!("line{}_ux", h + 1), s.iter().copied());
    }
    b.build()
}

/// One row of a report's `cases` table.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseRow {
    /// The stage it reads.
    pub stage: String,
    /// What the row is.
    pub label: String,
    /// Vr, m/s.
    pub velocity: f64,
    /// Vr/Vp.
    pub over_vp: f64,
    /// Vr over the measured P-wave speed in compression.
    pub over_measured_p: f64,
    /// Vr over the measured P-wave speed in tension.
    pub over_measured_p_tension: f64,
    /// The fit's relative error.
    pub error: f64,
    /// `reached_end`, `end_effect`, `arrested`, `time_limit` or empty (not a rupture).
    pub outcome: String,
    /// `yes`, `no` or empty.
    pub arrested: String,
    /// Where it arrested, m.
    pub arrest_x: f64,
    /// Where the front got to, m.
    pub front_x: f64,
    /// How far short of the last breakable pore springs it stopped, m.
    pub end_distance: f64,
    /// Tension cracks.
    pub tension: f64,
    /// Shear cracks.
    pub shear: f64,
    /// Other findings, in words.
    pub notes: String,
    /// The paper's Vr, m/s.
    pub paper_velocity: f64,
    /// What the paper reports.
    pub paper: String,
}

/// The `cases` table of a report.
pub fn cases_table(rows: &[CaseRow]) -> Table {
    let f = |get: fn(&CaseRow) -> f64| rows.iter().map(get);
    TableBuilder::new("cases")
        .strings("stage", rows.iter().map(|r| r.stage.as_str()))
        .strings("label", rows.iter().map(|r| r.label.as_str()))
        .f64s("rupture_velocity_m_per_s", f(|r| r.velocity))
        .f64s("vr_over_vp", f(|r| r.over_vp))
        .f64s("vr_over_measured_p_compression", f(|r| r.over_measured_p))
        .f64s(
            "vr_over_measured_p_tension",
            f(|r| r.over_measured_p_tension),
        )
        .f64s("relative_error", f(|r| r.error))
        .strings("outcome", rows.iter().map(|r| r.outcome.as_str()))
        .strings("arrested", rows.iter().map(|r| r.arrested.as_str()))
        .f64s("arrest_x_m", f(|r| r.arrest_x))
        .f64s("front_x_m", f(|r| r.front_x))
        .f64s("end_distance_m", f(|r| r.end_distance))
        .f64s("tension_cracks", f(|r| r.tension))
        .f64s("shear_cracks", f(|r| r.shear))
        .strings("notes", rows.iter().map(|r| r.notes.as_str()))
        .f64s("paper_velocity_m_per_s", f(|r| r.paper_velocity))
        .strings("paper", rows.iter().map(|r| r.paper.as_str()))
        .build()
}
