//! The tables of a `wave-speed` stage: the measured speeds beside the computed ones, and each
//! station's arrival time.

use super::{Columns, Table, TableBuilder};

/// One measured speed.
#[derive(Clone, Copy, Debug)]
pub struct Measured {
    /// `p_compression`, `p_tension`, `s_compression` or `s_tension`.
    pub case: &'static str,
    /// The least-squares slope of distance against arrival time over the stations reached,
    /// m/s (not finite below three: null in the table).
    pub speed: f64,
    /// Its standard error, m/s (not finite below three: null in the table).
    pub error: f64,
    /// Stations inside the model.
    pub stations: usize,
    /// Stations the step reached.
    pub reached: usize,
    /// The same speed from the constants, m/s.
    pub computed: f64,
}

/// One station's arrival in one measurement.
#[derive(Clone, Copy, Debug)]
pub struct Arrival {
    /// The measurement.
    pub case: &'static str,
    /// Distance from the source, m.
    pub distance: f64,
    /// x of the station, m (before the prestrain).
    pub x: f64,
    /// Arrival time since the drive started, s (not finite if not reached: null in the table).
    pub time: f64,
    /// Whether the step reached it.
    pub reached: bool,
}

/// The `wave_speeds` table: case, speed_m_per_s, speed_error_m_per_s, stations,
/// stations_reached, computed_m_per_s (from the constants).
pub fn wave_speeds_table(rows: &[Measured]) -> Table {
    TableBuilder::new("wave_speeds")
        .strings("case", rows.iter().map(|r| r.case))
        .f64s("speed_m_per_s", rows.iter().map(|r| r.speed))
        .unit("m/s")
        .f64s("speed_error_m_per_s", rows.iter().map(|r| r.error))
        .unit("m/s")
        .u64s("stations", rows.iter().map(|r| r.stations as u64))
        .unit("1")
        .u64s("stations_reached", rows.iter().map(|r| r.reached as u64))
        .unit("1")
        .f64s("computed_m_per_s", rows.iter().map(|r| r.computed))
        .unit("m/s")
        .build()
}

/// The `arrivals` table: case, distance_m, x_m, arrival_since_drive_start_s (null if not
/// reached), reached.
pub fn arrivals_table(rows: &[Arrival]) -> Table {
    TableBuilder::new("arrivals")
        .strings("case", rows.iter().map(|r| r.case))
        .f64s("distance_m", rows.iter().map(|r| r.distance))
        .unit("m")
        .f64s("x_m", rows.iter().map(|r| r.x))
        .unit("m")
        .f64s("arrival_since_drive_start_s", rows.iter().map(|r| r.time))
        .unit("s")
        .bools("reached", rows.iter().map(|r| r.reached))
        .build()
}

/// The measured speed of `case` in a `wave_speeds` table (None if absent or not measured).
pub fn measured_speed(t: &Table, case: &str) -> Option<f64> {
    let columns = Columns(&t.batch);
    let cases = columns.strings("case").ok()?;
    let speeds = columns.opt_f64s("speed_m_per_s").ok()?;
    cases
        .iter()
        .zip(speeds)
        .find(|(c, _)| c.as_str() == case)
        .and_then(|(_, v)| v)
        .filter(|v| v.is_finite())
}
