//! The `elements` table: the state of every element, enough to continue a model exactly.
//!
//! Columns: id, division, group, motion (`free`, `prescribed`, `anchored`), x, z, phi, vx, vz,
//! omega, step_dx, step_dz, step_dphi, radius, mass, inertia, drive_vx, drive_vz (the
//! prescribed velocity, or the anchor's), anchor_x, anchor_z, anchor_stiffness, anchor_damping.
//! SI units throughout.

use std::sync::Arc;

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, UInt32Type};
use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray, UInt32Array};
use arrow_schema::{DataType, Field, Schema};

use super::tables::Table;
use crate::kernel::{Anchor, ElementSet, Motion};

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

/// The schema of the `elements` table.
pub fn schema() -> Schema {
    let mut fields = vec![
        Field::new("id", DataType::UInt32, false),
        Field::new("division", DataType::UInt32, false),
        Field::new("group", DataType::Utf8, false),
        Field::new("motion", DataType::Utf8, false),
    ];
    fields.extend(
        FLOATS
            .iter()
            .map(|n| Field::new(*n, DataType::Float64, false)),
    );
    Schema::new(fields)
}

/// The table of `elements`, with each element's group name (`groups[i]`).
pub fn to_table(e: &ElementSet, groups: &[&str]) -> Table {
    let n = e.len();
    let motion_name = |m: &Motion| match m {
        Motion::Free => "free",
        Motion::Prescribed { .. } => "prescribed",
        Motion::Anchored(_) => "anchored",
    };
    let drive = |m: &Motion| match *m {
        Motion::Free => [0.0; 6],
        Motion::Prescribed { vx, vz } => [vx, vz, 0.0, 0.0, 0.0, 0.0],
        Motion::Anchored(a) => [a.vx, a.vz, a.x, a.z, a.stiffness, a.damping],
    };
    let drives: Vec<[f64; 6]> = e.motion.iter().map(drive).collect();
    let mut columns: Vec<ArrayRef> = vec![
        Arc::new(UInt32Array::from_iter_values(0..n as u32)),
        Arc::new(UInt32Array::from(e.division.clone())),
        Arc::new(StringArray::from_iter_values(groups.iter().copied())),
        Arc::new(StringArray::from_iter_values(
            e.motion.iter().map(motion_name),
        )),
    ];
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
    for v in state {
        columns.push(Arc::new(Float64Array::from(v.clone())));
    }
    for k in 0..6 {
        columns.push(Arc::new(Float64Array::from_iter_values(
            drives.iter().map(|d| d[k]),
        )));
    }
    let batch =
        RecordBatch::try_new(Arc::new(schema()), columns).expect("the columns follow the schema");
    Table::new("elements", batch)
}

/// The elements and their group names back from a table; `Err` names the problem.
pub fn from_batch(batch: &RecordBatch) -> Result<(ElementSet, Vec<String>), String> {
    let expected = schema();
    for field in expected.fields() {
        match batch.schema().field_with_name(field.name()) {
            Ok(f) if f.data_type() == field.data_type() => {}
            Ok(f) => {
                return Err(format!(
                    "column '{}' is {} where {} is expected",
                    field.name(),
                    f.data_type(),
                    field.data_type()
                ));
            }
            Err(_) => return Err(format!("column '{}' is missing", field.name())),
        }
    }
    let column = |name: &str| batch.column_by_name(name).expect("checked above");
    let floats =
        |name: &str| -> Vec<f64> { column(name).as_primitive::<Float64Type>().values().to_vec() };
    let division = column("division")
        .as_primitive::<UInt32Type>()
        .values()
        .to_vec();
    let groups: Vec<String> = column("group")
        .as_string::<i32>()
        .iter()
        .map(|g| g.unwrap_or("").to_string())
        .collect();
    let motions = column("motion").as_string::<i32>();
    let d: Vec<Vec<f64>> = FLOATS[12..].iter().map(|n| floats(n)).collect();
    let mut motion = Vec::with_capacity(batch.num_rows());
    for (i, name) in motions.iter().enumerate() {
        motion.push(match name.unwrap_or("") {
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
            other => return Err(format!("row {i}: unknown motion '{other}'")),
        });
    }
    let e = ElementSet {
        x: floats("x"),
        z: floats("z"),
        phi: floats("phi"),
        vx: floats("vx"),
        vz: floats("vz"),
        omega: floats("omega"),
        step_dx: floats("step_dx"),
        step_dz: floats("step_dz"),
        step_dphi: floats("step_dphi"),
        radius: floats("radius"),
        mass: floats("mass"),
        inertia: floats("inertia"),
        division,
        motion,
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
