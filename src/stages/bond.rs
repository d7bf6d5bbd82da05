//! `bond`: sets the pore springs (paper 2.4.1) on the elements of the stage it needs:
//! between elements of one division whose centres are within alpha*(ri + rj), rest length R0;
//! by default not between two support elements.

use serde::{Deserialize, Serialize};

use super::{
    CheckParams, ParamError, StageError, StageInput, StageKind, StageOutput, parse_params,
    resolved, upstream_table,
};
use crate::kernel::PoreSpringSet;
use crate::pipeline::element_table;
use crate::pipeline::state_tables::{divisions_table, materials_from, pore_springs_table};
use crate::pipeline::tables::{Figure, summary};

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

impl CheckParams for BondParams {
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
    parse: parse_params::<BondParams>,
    run,
};

fn run(input: &StageInput) -> Result<StageOutput, StageError> {
    let p: BondParams = resolved(input)?;
    let elements = upstream_table(input, "elements")?;
    let divisions = upstream_table(input, "divisions")?;
    let (e, groups) = element_table::from_batch(&elements.batch).map_err(StageError::new)?;
    let mut materials = materials_from(&divisions.batch).map_err(StageError::new)?;
    if let Some(alpha) = p.alpha {
        for m in &mut materials {
            m.bond_reach = alpha;
        }
    }
    e.validate(materials.len()).map_err(StageError::new)?;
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
    let summary = summary(&[
        ("pore_springs", Figure::Count(pores.len() as i64)),
        (
            "mean_pore_springs_per_inner_element",
            Figure::Number(coordination),
        ),
    ]);
    Ok(StageOutput {
        documents: Vec::new(),
        key_figure: format!(
            "{} pore springs, {coordination:.2} per inner element",
            pores.len()
        ),
        tables: vec![
            element_table::to_table(&e, &groups),
            divisions_table(&materials),
            pore_springs_table(&pores),
            summary,
        ],
    })
}
