//! The other state tables: `divisions` (each division's material), `pore_springs` (pair, rest
//! configuration, state, cause, histories) and `contacts` (the neighbour list with its
//! tangential history). With `elements` they carry a model from one stage to the next.

use std::sync::Arc;

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, UInt32Type, UInt64Type};
use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array};
use arrow_schema::{DataType, Field, Schema};

use super::tables::Table;
use crate::kernel::neighbours::ContactList;
use crate::kernel::{BreakCause, Material, PoreSpringSet, PoreState, Snapshot, StrengthScale};

/// The `divisions` table: one row per division, its material.
pub fn divisions_table(materials: &[Material]) -> Table {
    let mut fields = vec![Field::new("division", DataType::UInt32, false)];
    fields.extend(
        Material::FIELDS
            .iter()
            .map(|n| Field::new(*n, DataType::Float64, false)),
    );
    let mut columns: Vec<ArrayRef> = vec![Arc::new(UInt32Array::from_iter_values(
        0..materials.len() as u32,
    ))];
    for k in 0..13 {
        columns.push(Arc::new(Float64Array::from_iter_values(
            materials.iter().map(|m| m.values()[k]),
        )));
    }
    let batch = RecordBatch::try_new(Arc::new(Schema::new(fields)), columns).expect("schema");
    Table::new("divisions", batch)
}

fn floats(batch: &RecordBatch, name: &str) -> Result<Vec<f64>, String> {
    let c = batch
        .column_by_name(name)
        .ok_or_else(|| format!("column '{name}' is missing"))?;
    if c.data_type() != &DataType::Float64 {
        return Err(format!(
            "column '{name}' is {} where Float64 is expected",
            c.data_type()
        ));
    }
    Ok(c.as_primitive::<Float64Type>().values().to_vec())
}

fn u32s(batch: &RecordBatch, name: &str) -> Result<Vec<u32>, String> {
    let c = batch
        .column_by_name(name)
        .ok_or_else(|| format!("column '{name}' is missing"))?;
    if c.data_type() != &DataType::UInt32 {
        return Err(format!(
            "column '{name}' is {} where UInt32 is expected",
            c.data_type()
        ));
    }
    Ok(c.as_primitive::<UInt32Type>().values().to_vec())
}

/// The materials back from a `divisions` table.
pub fn materials_from(batch: &RecordBatch) -> Result<Vec<Material>, String> {
    let cols: Vec<Vec<f64>> = Material::FIELDS
        .iter()
        .map(|n| floats(batch, n))
        .collect::<Result<_, _>>()?;
    Ok((0..batch.num_rows())
        .map(|r| Material::from_values(std::array::from_fn(|k| cols[k][r])))
        .collect())
}

/// The `pore_springs` table: i, j, rest_length, rest_dx, rest_dz, rest_rotation, state
/// (`intact`/`cracked`), cause (`tension`/`shear`/empty), broken_at_step (u64::MAX while
/// intact), break_normal_force, break_shear_force, cracked_shear_force, contact_shear_force,
/// and the strength factors cohesion_factor, friction_factor, strain_factor (1 = the division's).
pub fn pore_springs_table(p: &PoreSpringSet) -> Table {
    let factor = |get: fn(&StrengthScale) -> f64| -> Vec<f64> {
        (0..p.len()).map(|k| get(&p.strength_of(k))).collect()
    };
    let state = |s: &PoreState| match s {
        PoreState::Intact => "intact",
        PoreState::Cracked => "cracked",
    };
    let cause = |c: &Option<BreakCause>| c.map(|c| c.as_str()).unwrap_or("");
    let f = |name: &str, v: &Vec<f64>| {
        (
            Field::new(name, DataType::Float64, false),
            Arc::new(Float64Array::from(v.clone())) as ArrayRef,
        )
    };
    let columns: Vec<(Field, ArrayRef)> = vec![
        (
            Field::new("i", DataType::UInt32, false),
            Arc::new(UInt32Array::from(p.i.clone())),
        ),
        (
            Field::new("j", DataType::UInt32, false),
            Arc::new(UInt32Array::from(p.j.clone())),
        ),
        f("rest_length", &p.rest_length),
        f("rest_dx", &p.rest_dx),
        f("rest_dz", &p.rest_dz),
        f("rest_rotation", &p.rest_rotation),
        (
            Field::new("state", DataType::Utf8, false),
            Arc::new(StringArray::from_iter_values(p.state.iter().map(state))),
        ),
        (
            Field::new("cause", DataType::Utf8, false),
            Arc::new(StringArray::from_iter_values(p.cause.iter().map(cause))),
        ),
        (
            Field::new("broken_at_step", DataType::UInt64, false),
            Arc::new(UInt64Array::from(p.broken_at_step.clone())),
        ),
        f("break_normal_force", &p.break_normal_force),
        f("break_shear_force", &p.break_shear_force),
        f("cracked_shear_force", &p.cracked_shear_force),
        f("contact_shear_force", &p.contact_shear_force),
        f("cohesion_factor", &factor(|s| s.cohesion)),
        f("friction_factor", &factor(|s| s.friction)),
        f("strain_factor", &factor(|s| s.strain)),
    ];
    let (fields, arrays): (Vec<Field>, Vec<ArrayRef>) = columns.into_iter().unzip();
    let batch = RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays).expect("schema");
    Table::new("pore_springs", batch)
}

/// The pore springs back from their table.
pub fn pore_springs_from(batch: &RecordBatch) -> Result<PoreSpringSet, String> {
    let strings = |name: &str| -> Result<Vec<String>, String> {
        let c = batch
            .column_by_name(name)
            .ok_or_else(|| format!("column '{name}' is missing"))?;
        if c.data_type() != &DataType::Utf8 {
            return Err(format!(
                "column '{name}' is {} where Utf8 is expected",
                c.data_type()
            ));
        }
        Ok(c.as_string::<i32>()
            .iter()
            .map(|s| s.unwrap_or("").to_string())
            .collect())
    };
    let state = strings("state")?
        .iter()
        .map(|s| match s.as_str() {
            "intact" => Ok(PoreState::Intact),
            "cracked" => Ok(PoreState::Cracked),
            other => Err(format!("unknown pore-spring state '{other}'")),
        })
        .collect::<Result<Vec<_>, _>>()?;
    let cause = strings("cause")?
        .iter()
        .map(|s| match s.as_str() {
            "" => Ok(None),
            "tension" => Ok(Some(BreakCause::Tension)),
            "shear" => Ok(Some(BreakCause::Shear)),
            "incited" => Ok(Some(BreakCause::Incited)),
            other => Err(format!("unknown break cause '{other}'")),
        })
        .collect::<Result<Vec<_>, _>>()?;
    let broken = batch
        .column_by_name("broken_at_step")
        .ok_or("column 'broken_at_step' is missing")?;
    if broken.data_type() != &DataType::UInt64 {
        return Err("column 'broken_at_step' must be UInt64".into());
    }
    let (cohesion, friction, strain) = (
        floats(batch, "cohesion_factor")?,
        floats(batch, "friction_factor")?,
        floats(batch, "strain_factor")?,
    );
    let strength: Vec<StrengthScale> = (0..batch.num_rows())
        .map(|k| StrengthScale {
            cohesion: cohesion[k],
            friction: friction[k],
            strain: strain[k],
        })
        .collect();
    for (k, s) in strength.iter().enumerate() {
        s.validate().map_err(|e| format!("pore spring {k}: {e}"))?;
    }
    let strength = if strength.iter().all(StrengthScale::is_same) {
        Vec::new()
    } else {
        strength
    };
    Ok(PoreSpringSet {
        strength,
        i: u32s(batch, "i")?,
        j: u32s(batch, "j")?,
        rest_length: floats(batch, "rest_length")?,
        rest_dx: floats(batch, "rest_dx")?,
        rest_dz: floats(batch, "rest_dz")?,
        rest_rotation: floats(batch, "rest_rotation")?,
        state,
        cause,
        broken_at_step: broken.as_primitive::<UInt64Type>().values().to_vec(),
        break_normal_force: floats(batch, "break_normal_force")?,
        break_shear_force: floats(batch, "break_shear_force")?,
        cracked_shear_force: floats(batch, "cracked_shear_force")?,
        contact_shear_force: floats(batch, "contact_shear_force")?,
    })
}

/// The `contacts` table: i, j, shear_force (the element springs' tangential history).
pub fn contacts_table(c: &ContactList) -> Table {
    let schema = Schema::new(vec![
        Field::new("i", DataType::UInt32, false),
        Field::new("j", DataType::UInt32, false),
        Field::new("shear_force", DataType::Float64, false),
    ]);
    let columns: Vec<ArrayRef> = vec![
        Arc::new(UInt32Array::from(c.i.clone())),
        Arc::new(UInt32Array::from(c.j.clone())),
        Arc::new(Float64Array::from(c.shear_force.clone())),
    ];
    Table::new(
        "contacts",
        RecordBatch::try_new(Arc::new(schema), columns).expect("schema"),
    )
}

/// The contact list back from its table.
pub fn contacts_from(batch: &RecordBatch) -> Result<ContactList, String> {
    Ok(ContactList {
        i: u32s(batch, "i")?,
        j: u32s(batch, "j")?,
        shear_force: floats(batch, "shear_force")?,
    })
}

/// The `clock` table: one row with the step count, the neighbour builds and whether the next
/// step rebuilds; and the `neighbour_reference` table: each element's position at the last
/// build. With elements, divisions, pore_springs and contacts they make a [`Snapshot`].
pub fn snapshot_tables(s: &Snapshot, groups: &[&str]) -> Vec<Table> {
    let clock = Schema::new(vec![
        Field::new("step", DataType::UInt64, false),
        Field::new("builds", DataType::UInt64, false),
        Field::new("needs_rebuild", DataType::Boolean, false),
    ]);
    let clock = RecordBatch::try_new(
        Arc::new(clock),
        vec![
            Arc::new(UInt64Array::from(vec![s.step])),
            Arc::new(UInt64Array::from(vec![s.builds])),
            Arc::new(arrow_array::BooleanArray::from(vec![s.needs_rebuild])),
        ],
    )
    .expect("schema");
    let reference = Schema::new(vec![
        Field::new("list_x", DataType::Float64, false),
        Field::new("list_z", DataType::Float64, false),
    ]);
    let reference = RecordBatch::try_new(
        Arc::new(reference),
        vec![
            Arc::new(Float64Array::from(s.list_x.clone())),
            Arc::new(Float64Array::from(s.list_z.clone())),
        ],
    )
    .expect("schema");
    vec![
        super::element_table::to_table(&s.elements, groups),
        divisions_table(&s.materials),
        pore_springs_table(&s.pore_springs),
        contacts_table(&s.contacts),
        Table::new("clock", clock),
        Table::new("neighbour_reference", reference),
    ]
}

/// A snapshot back from its tables (found by name), and the elements' groups.
pub fn snapshot_from(tables: &[Table]) -> Result<(Snapshot, Vec<String>), String> {
    let find = |name: &str| {
        tables
            .iter()
            .find(|t| t.name == name)
            .map(|t| &t.batch)
            .ok_or_else(|| format!("no '{name}' table"))
    };
    let (elements, groups) = super::element_table::from_batch(find("elements")?)?;
    let clock = find("clock")?;
    let reference = find("neighbour_reference")?;
    let u64_at = |name: &str| -> Result<u64, String> {
        let c = clock
            .column_by_name(name)
            .ok_or_else(|| format!("clock: no '{name}'"))?;
        if c.data_type() != &DataType::UInt64 || c.is_empty() {
            return Err(format!("clock: '{name}' must be one UInt64"));
        }
        Ok(c.as_primitive::<UInt64Type>().value(0))
    };
    let needs = clock
        .column_by_name("needs_rebuild")
        .ok_or("clock: no 'needs_rebuild'")?;
    let needs_rebuild = needs
        .as_boolean_opt()
        .ok_or("clock: 'needs_rebuild' must be Boolean")?
        .value(0);
    Ok((
        Snapshot {
            elements,
            pore_springs: pore_springs_from(find("pore_springs")?)?,
            materials: materials_from(find("divisions")?)?,
            contacts: contacts_from(find("contacts")?)?,
            list_x: floats(reference, "list_x")?,
            list_z: floats(reference, "list_z")?,
            step: u64_at("step")?,
            builds: u64_at("builds")?,
            needs_rebuild,
        },
        groups,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::{ElementSet, Motion};

    #[test]
    fn divisions_pore_springs_and_contacts_round_trip() {
        let m = Material::paper_table_6_1();
        assert_eq!(
            materials_from(&divisions_table(&[m]).batch).unwrap(),
            vec![m]
        );
        let mut e = ElementSet::default();
        e.push(0.0, 0.0, 1.0, 0, &m, Motion::Free);
        e.push(2.0, 0.0, 1.0, 0, &m, Motion::Free);
        let mut p = PoreSpringSet::bond(&e, &[m]);
        p.crack(0, BreakCause::Shear, 7);
        p.cracked_shear_force[0] = -3.5;
        assert_eq!(pore_springs_from(&pore_springs_table(&p).batch).unwrap(), p);
        p.set_strength(
            0,
            StrengthScale {
                cohesion: 1.3,
                ..StrengthScale::SAME
            },
        );
        assert_eq!(pore_springs_from(&pore_springs_table(&p).batch).unwrap(), p);
        let c = ContactList {
            i: vec![0],
            j: vec![1],
            shear_force: vec![1.25],
        };
        assert_eq!(contacts_from(&contacts_table(&c).batch).unwrap(), c);
    }
}
