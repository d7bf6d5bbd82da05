//! `bond`: sets the pore springs (paper 2.4.1) on the elements of the stage it needs:
//! between elements of one division whose centres are within alpha*(ri + rj), rest length R0;
//! by default not between two support elements.

use serde::{Deserialize, Serialize};

use crate::kernel::{ElementSet, Material, PoreSpringSet, square_lattice};
use crate::stages::params::{StageParams, parse};
use crate::stages::plan::{Plan, PlanInput, Work, model_memory};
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
    names_upstream: false,
    reads: &["elements", "divisions"],
    writes: &["elements", "divisions", "pore_springs", "summary"],
    figures: &[],
    fields: &["alpha", "between_supports"],
    dynamic: false,
    parse: parse::<BondParams>,
    plan,
    run,
};

/// The pore springs of a bond stage: 2.4.1's rule, then none between two support elements
/// unless `between_supports`.
fn bonded(e: &ElementSet, materials: &[Material], between_supports: bool) -> PoreSpringSet {
    let mut pores = PoreSpringSet::bond(e, materials);
    if !between_supports {
        let support = |k: u32| e.motion[k as usize].is_support();
        let (i, j) = (pores.i.clone(), pores.j.clone());
        pores.retain(|k| !(support(i[k]) && support(j[k])));
    }
    pores
}

/// Lattices up to this many elements are bonded while planning, to count their pore springs
/// exactly (a few milliseconds); larger models get an upper bound.
const EXACT_UP_TO: u64 = 1_000_000;

/// The model with its pore springs: counted exactly on a lattice (rebuilt and bonded by the
/// same functions `run` uses), bounded above by three per element (a hexagonal packing's
/// coordination of six) on a packing.
fn plan(input: &PlanInput) -> Result<Plan, ParamError> {
    let p: &BondParams = input.params()?;
    let mut model = input.model()?.clone();
    let mut material = model.material;
    if let Some(alpha) = p.alpha {
        material.bond_reach = alpha;
    }
    model.material = material;
    match model.lattice {
        Some(l) if model.elements <= EXACT_UP_TO => {
            let lattice = square_lattice(
                l.rows, l.columns, l.radius, l.spacing, l.supports, 0, &material,
            );
            let pores = bonded(&lattice.elements, &[material], p.between_supports);
            model.pore_springs = pores.len() as u64;
            model.pore_springs_exact = true;
        }
        _ => {
            model.pore_springs = model.elements.saturating_mul(3);
            model.pore_springs_exact = false;
        }
    }
    let memory = model_memory(model.elements, model.pore_springs);
    Ok(Plan {
        model: Some(model),
        work: Work::model(memory, "alpha"),
    })
}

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
    let pores = bonded(&e, &materials, p.between_supports);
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
