//! `bond`: sets the pore springs (paper 2.4.1) on the elements of the stage it needs:
//! between elements of one division whose centres are within alpha*(ri + rj), rest length R0;
//! by default not between two support elements.

use serde::{Deserialize, Serialize};

use crate::kernel::PoreSpringSet;
use crate::stages::params::{StageParams, parse};
use crate::stages::{ParamError, StageError, StageInput, StageKind, StageOutput};
use crate::tables::elements;
use crate::tables::materials::{divisions_table, materials_from};
use crate::tables::state::pore_springs_table;
use crate::tables::summary::Figures;

/// Parameters of a `bond` stage.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BondParams {
    /// alpha for every division, overriding the materials' `bond_reach` (default: theirs).
    #[serde(default)]
    pub alpha: Option<f64>,
    /// Also bond two support elements to each other (default: false). Such a spring joins two
    /// elements whose motion is prescribed: it carries nothing into the model, and its cracks
    /// (a moved bottom row pulling at a held end column) are not fractures of the model.
    #[serde(default)]
    pub between_supports: bool,
}

impl StageParams for BondParams {
    fn check(&self) -> Result<(), ParamError> {
        match self.alpha {
            Some(a) if !(a.is_finite() && a > 1.0 && a < 10.0) => Err(ParamError::new(
                "alpha",
                format!("{a} must lie in (1, 10): alpha <= 1 sets no pore springs (2.4.1)"),
            )),
            _ => Ok(()),
        }
    }
}

/// The `bond` kind.
pub const KIND: StageKind = StageKind {
    name: "bond",
    version: 2,
    uses_seed: false,
    reads: &["elements", "divisions"],
    writes: &["elements", "divisions", "pore_springs", "summary"],
    fields: &["alpha", "between_supports"],
    dynamic: false,
    parse: parse::<BondParams>,
    run,
};

fn run(input: &StageInput) -> Result<StageOutput, StageError> {
    let p: &BondParams = input.params()?;
    let unreadable = |e: crate::tables::TableError| StageError::new(format!("bond: {e}"));
    let (e, groups) =
        elements::from_batch(&input.upstream_table("elements")?.batch).map_err(unreadable)?;
    let mut materials =
        materials_from(&input.upstream_table("divisions")?.batch).map_err(unreadable)?;
    if let Some(alpha) = p.alpha {
        for m in &mut materials {
            m.bond_reach = alpha;
        }
    }
    e.validate(materials.len())
        .map_err(|e| StageError::new(format!("bond: {e}")))?;
    let mut pores = PoreSpringSet::bond(&e, &materials);
    if !p.between_supports {
        let support = |k: u32| e.motion[k as usize].is_support();
        let (i, j) = (pores.i.clone(), pores.j.clone());
        pores.retain(|k| !(support(i[k]) && support(j[k])));
    }
    let free = e.motion.iter().filter(|m| !m.is_support()).count().max(1);
    let mut per_element = vec![0u32; e.len()];
    for k in 0..pores.len() {
        per_element[pores.i[k] as usize] += 1;
        per_element[pores.j[k] as usize] += 1;
    }
    let coordination = (0..e.len())
        .filter(|&i| !e.motion[i].is_support())
        .map(|i| per_element[i] as f64)
        .sum::<f64>()
        / free as f64;
    let groups: Vec<&str> = groups.iter().map(String::as_str).collect();
    let mut f = Figures::new();
    f.count("pore_springs", pores.len(), "pore springs set (2.4.1)")
        .key("{} pore springs");
    f.number(
        "mean_pore_springs_per_inner_element",
        coordination,
        "1",
        "pore springs per inner element: the bonded coordination number",
    )
    .key("{} per inner element")
    .digits(3);
    Ok(StageOutput::new(
        vec![
            elements::to_table(&e, &groups),
            divisions_table(&materials),
            pore_springs_table(&pores),
        ],
        f,
    ))
}
