//! The `elements` table: the state of every element, enough to continue a model exactly.
//!
//! Columns: id, division, element_group (the group the pipeline names: `inner`, `bottom`, ...;
//! not `group`, an SQL keyword), motion (`free`, `prescribed`, `anchored`), x, z, phi, vx, vz,
//! omega, step_dx, step_dz, step_dphi, radius, mass, inertia, drive_vx, drive_vz (the
//! prescribed velocity, or the anchor's; null for a free element), anchor_x, anchor_z,
//! anchor_stiffness, anchor_damping (null unless anchored). SI units, each in its field's
//! metadata.

use arrow_array::RecordBatch;

use super::{Columns, Table, TableBuilder, TableError};
use crate::kernel::{Anchor, ElementSet, Motion, Motions};

/// The unit of each of [`FLOATS`].
const UNITS: [&str; 18] = [
    "m", "m", "rad", "m/s", "m/s", "rad/s", "m", "m", "rad", "m", "kg", "kg m^2", "m/s", "m/s",
    "m", "m", "N/m", "N s/m",
];

const FLOATS: [&str; 18] = [
    "x",
    "z",
    "phi",
    "vx",
    "vz",
    "omega",
    "step_dx",
    "step_dz",
    "step_dphi",
    "radius",
    "mass",
    "inertia",
    "drive_vx",
    "drive_vz",
    "anchor_x",
    "anchor_z",
    "anchor_stiffness",
    "anchor_damping",
];

/// The table of `elements`, with each element's group name (`groups[i]`).
pub fn to_table(e: &ElementSet, groups: &[&str]) -> Table {
    let motion_name = |m: &Motion| match m {
        Motion::Free => "free",
        Motion::Prescribed { .. } => "prescribed",
        Motion::Anchored(_) => "anchored",
    };
    let drive = |m: &Motion| match *m {
        Motion::Free => [None; 6],
        Motion::Prescribed { vx, vz } => [Some(vx), Some(vz), None, None, None, None],
        Motion::Anchored(a) => [a.vx, a.vz, a.x, a.z, a.stiffness, a.damping].map(Some),
    };
    let drives: Vec<[Option<f64>; 6]> = e.motion.iter().map(drive).collect();
    let mut b = TableBuilder::new("elements")
        .u32s("id", 0..e.len() as u32)
        .unit("1")
        .u32s("division", e.division.iter().copied())
        .unit("1")
        .strings("element_group", groups.iter().copied())
        .strings("motion", e.motion.iter().map(motion_name));
    let state = [
        &e.x,
        &e.z,
        &e.phi,
        &e.vx,
        &e.vz,
        &e.omega,
        &e.step_dx,
        &e.step_dz,
        &e.step_dphi,
        &e.radius,
        &e.mass,
        &e.inertia,
    ];
    for ((name, unit), v) in FLOATS.iter().zip(UNITS).zip(state) {
        b = b.f64s(name, v.iter().copied()).unit(unit);
    }
    for (k, (name, unit)) in FLOATS[12..].iter().zip(&UNITS[12..]).enumerate() {
        b = b.opt_f64s(name, drives.iter().map(|d| d[k])).unit(unit);
    }
    b.build()
}

/// The elements and their group names back from a table.
pub fn from_batch(batch: &RecordBatch) -> Result<(ElementSet, Vec<String>), TableError> {
    let c = Columns(batch);
    let division = c.u32s("division")?;
    c.u32s("id")?;
    let groups = c.strings("element_group")?;
    let motions = c.strings("motion")?;
    let mut floats: Vec<Vec<f64>> = FLOATS[..12]
        .iter()
        .map(|n| c.f64s(n))
        .collect::<Result<_, _>>()?;
    for name in &FLOATS[12..] {
        let values = c.opt_f64s(name)?;
        floats.push(values.into_iter().map(|v| v.unwrap_or(0.0)).collect());
    }
    let d = &floats[12..];
    let mut motion = Vec::with_capacity(batch.num_rows());
    for (i, name) in motions.iter().enumerate() {
        motion.push(match name.as_str() {
            "free" => Motion::Free,
            "prescribed" => Motion::Prescribed {
                vx: d[0][i],
                vz: d[1][i],
            },
            "anchored" => Motion::Anchored(Anchor {
                vx: d[0][i],
                vz: d[1][i],
                x: d[2][i],
                z: d[3][i],
                stiffness: d[4][i],
                damping: d[5][i],
            }),
            other => {
                return Err(TableError::Invalid(format!(
                    "row {i}: unknown motion '{other}'"
                )));
            }
        });
    }
    let mut f = floats.into_iter();
    let mut next = || f.next().expect("one column per name");
    let e = ElementSet {
        x: next(),
        z: next(),
        phi: next(),
        vx: next(),
        vz: next(),
        omega: next(),
        step_dx: next(),
        step_dz: next(),
        step_dphi: next(),
        radius: next(),
        mass: next(),
        inertia: next(),
        division,
        motion: Motions::from_iter(motion),
    };
    Ok((e, groups))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::Material;

    #[test]
    fn elements_round_trip_through_the_table() {
        let m = Material::paper_table_6_1();
        let mut e = ElementSet::default();
        e.push(1.0, 2.0, 2.5, 0, &m, Motion::Free);
        e.push(
            3.0,
            2.0,
            2.5,
            0,
            &m,
            Motion::Prescribed { vx: 0.1, vz: 0.0 },
        );
        let anchor = Anchor {
            x: 5.0,
            z: 1.0,
            vx: 0.0,
            vz: -0.2,
            stiffness: 1e7,
            damping: 1e3,
        };
        e.push(5.0, 2.0, 2.5, 0, &m, Motion::Anchored(anchor));
        e.vx[0] = -1.25e-3;
        let t = to_table(&e, &["inner", "bottom", "wall"]);
        let (back, groups) = from_batch(&t.batch).unwrap();
        assert_eq!(back, e);
        assert_eq!(groups, vec!["inner", "bottom", "wall"]);
    }
}
