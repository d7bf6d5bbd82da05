//! The `divisions` table: one row per division, its material (every field of
//! [`Material::FIELDS`], SI units, and its `pore_shear` law), as the state tables carry it from
//! stage to stage.

use arrow_array::RecordBatch;

use super::{Columns, Table, TableBuilder, TableError};
use crate::kernel::{Material, PoreShear};

/// The `divisions` table: one row per division, its material.
pub fn divisions_table(materials: &[Material]) -> Table {
    let mut b = TableBuilder::new("divisions")
        .u32s("division", 0..materials.len() as u32)
        .unit("1");
    for (k, name) in Material::FIELDS.iter().enumerate() {
        b = b
            .f64s(name, materials.iter().map(|m| m.values()[k]))
            .unit(Material::UNITS[k])
            .meta("symbol", Material::SYMBOLS[k]);
    }
    b.strings(
        "pore_shear",
        materials.iter().map(|m| m.pore_shear.as_str()),
    )
    .build()
}

/// The materials back from a `divisions` table.
pub fn materials_from(batch: &RecordBatch) -> Result<Vec<Material>, TableError> {
    let c = Columns(batch);
    let cols: Vec<Vec<f64>> = Material::FIELDS
        .iter()
        .map(|n| c.f64s(n))
        .collect::<Result<_, _>>()?;
    let laws = c
        .strings("pore_shear")?
        .iter()
        .map(|name| {
            PoreShear::from_name(name)
                .ok_or_else(|| TableError::Invalid(format!("unknown pore_shear '{name}'")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((0..batch.num_rows())
        .map(|r| {
            let mut m = Material::from_values(std::array::from_fn(|k| cols[k][r]));
            m.pore_shear = laws[r];
            m
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn divisions_round_trip() {
        let m = Material::paper_table_6_1();
        let mut other = m;
        other.critical_strain = 1.05;
        other.pore_shear = PoreShear::PaperLiteral;
        let t = divisions_table(&[m, other]);
        assert_eq!(materials_from(&t.batch).unwrap(), vec![m, other]);
    }
}
