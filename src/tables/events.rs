//! The tables of what happens during a stage: `cracks` (one row per pore spring that broke:
//! time_s, step, pore_spring, i, j, x_m, z_m, cause, break_normal_force_n, break_shear_force_n)
//! and `forces` (time series of named reaction sums: time_s, step, then `<group>_fx_n` and
//! `<group>_fz_n` of each named group). `time_s` is the model's clock (step x dt since the
//! model's first stage), the one origin of both tables; the break forces have the names the
//! `pore_springs` table gives them.

use arrow_array::RecordBatch;

use super::state::cause_from;
use super::{Columns, Table, TableBuilder, TableError};
use crate::kernel::BreakEvent;

/// The `cracks` table of break events (SI units; forces of the intact spring at the break,
/// compression positive).
pub fn cracks_table(events: &[BreakEvent]) -> Table {
    let f = |g: fn(&BreakEvent) -> f64| events.iter().map(g);
    TableBuilder::new("cracks")
        .f64s("time_s", f(|e| e.time))
        .unit("s")
        .u64s("step", events.iter().map(|e| e.step))
        .unit("1")
        .u32s("pore_spring", events.iter().map(|e| e.pore_spring))
        .unit("1")
        .u32s("i", events.iter().map(|e| e.i))
        .unit("1")
        .u32s("j", events.iter().map(|e| e.j))
        .unit("1")
        .f64s("x_m", f(|e| e.x))
        .unit("m")
        .f64s("z_m", f(|e| e.z))
        .unit("m")
        .strings("cause", events.iter().map(|e| e.cause.as_str()))
        .f64s("break_normal_force_n", f(|e| e.normal_force))
        .unit("N")
        .f64s("break_shear_force_n", f(|e| e.shear_force))
        .unit("N")
        .build()
}

/// Break events back from a `cracks` table.
pub fn cracks_from(batch: &RecordBatch) -> Result<Vec<BreakEvent>, TableError> {
    let c = Columns(batch);
    let (time, x, z) = (c.f64s("time_s")?, c.f64s("x_m")?, c.f64s("z_m")?);
    let (normal, shear) = (
        c.f64s("break_normal_force_n")?,
        c.f64s("break_shear_force_n")?,
    );
    let (spring, i, j) = (c.u32s("pore_spring")?, c.u32s("i")?, c.u32s("j")?);
    let step = c.u64s("step")?;
    let causes = c.strings("cause")?;
    (0..batch.num_rows())
        .map(|r| {
            let cause = cause_from(&causes[r])?
                .ok_or_else(|| TableError::Invalid(format!("row {r}: a crack without a cause")))?;
            Ok(BreakEvent {
                time: time[r],
                step: step[r],
                pore_spring: spring[r],
                i: i[r],
                j: j[r],
                x: x[r],
                z: z[r],
                cause,
                normal_force: normal[r],
                shear_force: shear[r],
            })
        })
        .collect()
}

/// A time series of reaction sums: at each recorded step, FX and FZ of each named group.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ForceSeries {
    /// The groups, in column order.
    pub groups: Vec<String>,
    /// Simulated time of each row, s.
    pub time: Vec<f64>,
    /// Step of each row.
    pub step: Vec<u64>,
    /// `fx[g][row]`, N.
    pub fx: Vec<Vec<f64>>,
    /// `fz[g][row]`, N.
    pub fz: Vec<Vec<f64>>,
}

impl ForceSeries {
    /// An empty series for these groups.
    pub fn new(groups: &[&str]) -> ForceSeries {
        ForceSeries {
            groups: groups.iter().map(|g| g.to_string()).collect(),
            fx: vec![Vec::new(); groups.len()],
            fz: vec![Vec::new(); groups.len()],
            ..ForceSeries::default()
        }
    }

    /// Appends a row: (FX, FZ) of each group in order.
    pub fn push(&mut self, time: f64, step: u64, sums: &[(f64, f64)]) {
        self.time.push(time);
        self.step.push(step);
        for (g, &(x, z)) in sums.iter().enumerate() {
            self.fx[g].push(x);
            self.fz[g].push(z);
        }
    }

    /// The `forces` table: time_s, step, then `<group>_fx_n`, `<group>_fz_n` for each group.
    pub fn to_table(&self) -> Table {
        let mut b = TableBuilder::new("forces")
            .f64s("time_s", self.time.iter().copied())
            .unit("s")
            .u64s("step", self.step.iter().copied())
            .unit("1");
        for (g, name) in self.groups.iter().enumerate() {
            b = b
                .f64s(&format!("{name}_fx_n"), self.fx[g].iter().copied())
                .unit("N")
                .f64s(&format!("{name}_fz_n"), self.fz[g].iter().copied())
                .unit("N");
        }
        b.build()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::BreakCause;

    #[test]
    fn cracks_round_trip_and_forces_have_a_column_per_group_and_axis() {
        let e = BreakEvent {
            time: 0.25,
            step: 2500,
            pore_spring: 7,
            i: 3,
            j: 4,
            x: 12.5,
            z: -1.0,
            cause: BreakCause::Shear,
            normal_force: 1e6,
            shear_force: -2e6,
        };
        assert_eq!(
            cracks_from(&cracks_table(&[e, e]).batch).unwrap(),
            vec![e, e]
        );
        let mut f = ForceSeries::new(&["bottom", "top"]);
        f.push(0.0, 0, &[(1.0, 2.0), (3.0, 4.0)]);
        f.push(0.1, 1000, &[(5.0, 6.0), (7.0, 8.0)]);
        let t = f.to_table();
        let names: Vec<String> = t
            .batch
            .schema()
            .fields()
            .iter()
            .map(|f| f.name().clone())
            .collect();
        assert_eq!(
            names,
            [
                "time_s",
                "step",
                "bottom_fx_n",
                "bottom_fz_n",
                "top_fx_n",
                "top_fz_n"
            ]
        );
        assert_eq!(t.batch.num_rows(), 2);
    }
}
