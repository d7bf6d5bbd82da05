//! The state tables besides `elements` and `divisions`: `pore_springs` (pair, rest
//! configuration, state, cause, histories), `contacts` (the neighbour list with its tangential
//! history), `clock` and `neighbour_reference`. With `elements` and `divisions` they carry a
//! model from one stage to the next, and continue it bit for bit.

use arrow_array::RecordBatch;

use super::materials::{divisions_table, materials_from};
use super::{Columns, Table, TableBuilder, TableError};
use crate::kernel::neighbours::ContactList;
use crate::kernel::pore_springs::NEVER;
use crate::kernel::{BreakCause, PoreSpringSet, PoreState, Snapshot, StrengthScale};

/// The `pore_springs` table: i, j, rest_length, rest_dx, rest_dz, rest_rotation, state
/// (`intact`/`cracked`), cause (`tension`/`shear`/`incited`), broken_at_step,
/// break_normal_force_n, break_shear_force_n (cause, step and break forces null while intact),
/// cracked_shear_force, contact_shear_force, and the strength factors cohesion_factor,
/// friction_factor, strain_factor (1 = the division's).
pub fn pore_springs_table(p: &PoreSpringSet) -> Table {
    let factor = |get: fn(&StrengthScale) -> f64| (0..p.len()).map(move |k| get(&p.strength_of(k)));
    let state = |s: &PoreState| match s {
        PoreState::Intact => "intact",
        PoreState::Cracked => "cracked",
    };
    let broken = |k: usize| p.broken_at_step[k] != NEVER;
    let at_break = |v: &[f64]| {
        (0..p.len())
            .map(|k| broken(k).then_some(v[k]))
            .collect::<Vec<_>>()
    };
    TableBuilder::new("pore_springs")
        .u32s("i", p.i.iter().copied())
        .unit("1")
        .u32s("j", p.j.iter().copied())
        .unit("1")
        .f64s("rest_length", p.rest_length.iter().copied())
        .unit("m")
        .f64s("rest_dx", p.rest_dx.iter().copied())
        .unit("m")
        .f64s("rest_dz", p.rest_dz.iter().copied())
        .unit("m")
        .f64s("rest_rotation", p.rest_rotation.iter().copied())
        .unit("rad")
        .strings("state", p.state.iter().map(state))
        .opt_strings("cause", p.cause.iter().map(|c| c.map(|c| c.as_str())))
        .opt_u64s(
            "broken_at_step",
            (0..p.len()).map(|k| broken(k).then_some(p.broken_at_step[k])),
        )
        .unit("1")
        .opt_f64s("break_normal_force_n", at_break(&p.break_normal_force))
        .unit("N")
        .opt_f64s("break_shear_force_n", at_break(&p.break_shear_force))
        .unit("N")
        .f64s("cracked_shear_force", p.cracked_shear_force.iter().copied())
        .unit("N")
        .f64s("contact_shear_force", p.contact_shear_force.iter().copied())
        .unit("N")
        .f64s("cohesion_factor", factor(|s| s.cohesion))
        .unit("1")
        .f64s("friction_factor", factor(|s| s.friction))
        .unit("1")
        .f64s("strain_factor", factor(|s| s.strain))
        .unit("1")
        .build()
}

/// The cause a table names (`""` while intact).
pub fn cause_from(word: &str) -> Result<Option<BreakCause>, TableError> {
    match word {
        "" => Ok(None),
        "tension" => Ok(Some(BreakCause::Tension)),
        "shear" => Ok(Some(BreakCause::Shear)),
        "incited" => Ok(Some(BreakCause::Incited)),
        other => Err(TableError::Invalid(format!(
            "unknown break cause '{other}'"
        ))),
    }
}

/// The pore springs back from their table.
pub fn pore_springs_from(batch: &RecordBatch) -> Result<PoreSpringSet, TableError> {
    let c = Columns(batch);
    let state = c
        .strings("state")?
        .iter()
        .map(|s| match s.as_str() {
            "intact" => Ok(PoreState::Intact),
            "cracked" => Ok(PoreState::Cracked),
            other => Err(TableError::Invalid(format!(
                "unknown pore-spring state '{other}'"
            ))),
        })
        .collect::<Result<Vec<_>, _>>()?;
    let cause = c
        .opt_strings("cause")?
        .iter()
        .map(|s| cause_from(s.as_deref().unwrap_or("")))
        .collect::<Result<Vec<_>, _>>()?;
    let broken_at_step: Vec<u64> = c
        .opt_u64s("broken_at_step")?
        .into_iter()
        .map(|s| s.unwrap_or(NEVER))
        .collect();
    let at_break = |name: &str| -> Result<Vec<f64>, TableError> {
        Ok(c.opt_f64s(name)?
            .into_iter()
            .map(|v| v.unwrap_or(0.0))
            .collect())
    };
    let (cohesion, friction, strain) = (
        c.f64s("cohesion_factor")?,
        c.f64s("friction_factor")?,
        c.f64s("strain_factor")?,
    );
    let strength: Vec<StrengthScale> = (0..batch.num_rows())
        .map(|k| StrengthScale {
            cohesion: cohesion[k],
            friction: friction[k],
            strain: strain[k],
        })
        .collect();
    for (k, s) in strength.iter().enumerate() {
        s.validate()
            .map_err(|e| TableError::Invalid(format!("pore spring {k}: {e}")))?;
    }
    let strength = if strength.iter().all(StrengthScale::is_same) {
        Vec::new()
    } else {
        strength
    };
    Ok(PoreSpringSet {
        strength,
        i: c.u32s("i")?,
        j: c.u32s("j")?,
        rest_length: c.f64s("rest_length")?,
        rest_dx: c.f64s("rest_dx")?,
        rest_dz: c.f64s("rest_dz")?,
        rest_rotation: c.f64s("rest_rotation")?,
        state,
        cause,
        broken_at_step,
        break_normal_force: at_break("break_normal_force_n")?,
        break_shear_force: at_break("break_shear_force_n")?,
        cracked_shear_force: c.f64s("cracked_shear_force")?,
        contact_shear_force: c.f64s("contact_shear_force")?,
    })
}

/// The `contacts` table: i, j, shear_force (the element springs' tangential history, N).
pub fn contacts_table(c: &ContactList) -> Table {
    TableBuilder::new("contacts")
        .u32s("i", c.i.iter().copied())
        .unit("1")
        .u32s("j", c.j.iter().copied())
        .unit("1")
        .f64s("shear_force", c.shear_force.iter().copied())
        .unit("N")
        .build()
}

/// The contact list back from its table.
pub fn contacts_from(batch: &RecordBatch) -> Result<ContactList, TableError> {
    let c = Columns(batch);
    Ok(ContactList {
        i: c.u32s("i")?,
        j: c.u32s("j")?,
        shear_force: c.f64s("shear_force")?,
    })
}

/// The `clock` table: one row with the step count, the neighbour builds, whether the next
/// step rebuilds, the list's skin (null: the configuration's, for a model never built) and the
/// step of its last build; and the `neighbour_reference` table: each element's position at the last
/// build. With elements, divisions, pore_springs and contacts they make a [`Snapshot`].
pub fn snapshot_tables(s: &Snapshot, groups: &[&str]) -> Vec<Table> {
    vec![
        super::elements::to_table(&s.elements, groups),
        divisions_table(&s.materials),
        pore_springs_table(&s.pore_springs),
        contacts_table(&s.contacts),
        TableBuilder::new("clock")
            .u64s("step", [s.step])
            .unit("1")
            .u64s("builds", [s.builds])
            .unit("1")
            .bools("needs_rebuild", [s.needs_rebuild])
            .opt_f64s("list_skin", [s.skin])
            .unit("m")
            .u64s("list_built_at", [s.built_at])
            .unit("1")
            .build(),
        TableBuilder::new("neighbour_reference")
            .f64s("list_x", s.list_x.iter().copied())
            .unit("m")
            .f64s("list_z", s.list_z.iter().copied())
            .unit("m")
            .build(),
    ]
}

/// A snapshot back from its tables (found by name), and the elements' groups.
pub fn snapshot_from(tables: &[Table]) -> Result<(Snapshot, Vec<String>), TableError> {
    let find = |name: &str| {
        Table::find(tables, name)
            .map(|t| &t.batch)
            .ok_or_else(|| TableError::NoTable(name.to_string()))
    };
    let (elements, groups) = super::elements::from_batch(find("elements")?)?;
    let clock = Columns(find("clock")?);
    let one = |values: Vec<u64>, name: &str| {
        values
            .first()
            .copied()
            .ok_or_else(|| TableError::Invalid(format!("clock: '{name}' must be one UInt64")))
    };
    let reference = Columns(find("neighbour_reference")?);
    let needs_rebuild = clock
        .bools("needs_rebuild")?
        .first()
        .copied()
        .ok_or_else(|| TableError::Invalid("clock: 'needs_rebuild' must be one Boolean".into()))?;
    Ok((
        Snapshot {
            elements,
            pore_springs: pore_springs_from(find("pore_springs")?)?,
            materials: materials_from(find("divisions")?)?,
            contacts: contacts_from(find("contacts")?)?,
            list_x: reference.f64s("list_x")?,
            list_z: reference.f64s("list_z")?,
            step: one(clock.u64s("step")?, "step")?,
            builds: one(clock.u64s("builds")?, "builds")?,
            needs_rebuild,
            skin: clock
                .opt_f64s("list_skin")?
                .first()
                .copied()
                .ok_or_else(|| {
                    TableError::Invalid("clock: 'list_skin' must be one Float64 (or null)".into())
                })?,
            built_at: one(clock.u64s("list_built_at")?, "list_built_at")?,
        },
        groups,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::{ElementSet, Motion};

    #[test]
    fn pore_springs_and_contacts_round_trip() {
        let m = crate::kernel::Material::paper_table_6_1();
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
