//! `lattice`: the paper's section-6 geometry, rows x columns of equal discs on a square
//! lattice, with support rows and end columns marked (paper 6.1).

use serde::{Deserialize, Serialize};

use crate::kernel::{LatticeSupports, square_lattice};
use crate::stages::params::{MaterialParam, StageParams, count, parse, positive};
use crate::stages::plan::{
    LatticeShape, ModelShape, Plan, PlanInput, Work, check_discs, model_memory,
};
use crate::stages::{ParamError, StageError, StageInput, StageKind, StageOutput};
use crate::tables::elements;
use crate::tables::materials::divisions_table;
use crate::tables::summary::Figures;

/// Parameters of a `lattice` stage.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LatticeParams {
    /// The material (a pipeline material's name, or inline).
    pub material: MaterialParam,
    /// Rows (the paper: 5).
    pub rows: usize,
    /// Columns (the paper: 300).
    pub columns: usize,
    /// Disc radius, m (the paper: 2.5).
    pub radius: f64,
    /// Centre spacing, m (default: 2 x radius, touching neighbours).
    #[serde(default)]
    pub spacing: Option<f64>,
    /// The bottom row is a support (default: true).
    #[serde(default = "yes")]
    pub support_bottom: bool,
    /// The top row is a support (default: true).
    #[serde(default = "yes")]
    pub support_top: bool,
    /// The end columns are supports (default: true).
    #[serde(default = "yes")]
    pub support_end_columns: bool,
}

fn yes() -> bool {
    true
}

/// Most elements a lattice stage makes: beyond this a typo, not a model.
pub const MAX_ELEMENTS: usize = 20_000_000;

impl StageParams for LatticeParams {
    fn material(&mut self) -> Option<&mut MaterialParam> {
        Some(&mut self.material)
    }

    fn check(&self) -> Result<(), ParamError> {
        count("rows", self.rows, MAX_ELEMENTS)?;
        count("columns", self.columns, MAX_ELEMENTS)?;
        if self.rows.saturating_mul(self.columns) > MAX_ELEMENTS {
            return Err(ParamError::new(
                "columns",
                format!(
                    "rows x columns = {} is more than {MAX_ELEMENTS} elements",
                    self.rows as u128 * self.columns as u128
                ),
            ));
        }
        positive("radius", self.radius)?;
        if let Some(s) = self.spacing {
            positive("spacing", s)?;
        }
        Ok(())
    }
}

/// The `lattice` kind.
pub const KIND: StageKind = StageKind {
    name: "lattice",
    version: 1,
    uses_seed: false,
    names_upstream: false,
    reads: &[],
    writes: &["elements", "divisions", "summary"],
    figures: &[],
    fields: &[
        "material",
        "rows",
        "columns",
        "radius",
        "spacing",
        "support_bottom",
        "support_top",
        "support_end_columns",
    ],
    dynamic: false,
    parse: parse::<LatticeParams>,
    plan,
    run,
};

/// The groups of a lattice's elements.
pub const GROUPS: &[&str] = &["inner", "bottom", "top", "left", "right"];

/// The lattice's shape: rows x columns discs, their derived values checked.
fn plan(input: &PlanInput) -> Result<Plan, ParamError> {
    let p: &LatticeParams = input.params()?;
    let material = p.material.resolved()?;
    let spacing = p.spacing.unwrap_or(2.0 * p.radius);
    let min_mass = check_discs("radius", &material, p.radius)?;
    let x = (0.0, p.columns.saturating_sub(1) as f64 * spacing);
    let z = (0.0, p.rows.saturating_sub(1) as f64 * spacing);
    if !(x.1.is_finite() && z.1.is_finite()) {
        let field = if p.spacing.is_some() {
            "spacing"
        } else {
            "radius"
        };
        return Err(ParamError::new(
            field,
            format!("the lattice would span {} x {} m", x.1, z.1),
        ));
    }
    let elements = p.rows as u64 * p.columns as u64;
    let supports = LatticeSupports {
        bottom_row: p.support_bottom,
        top_row: p.support_top,
        end_columns: p.support_end_columns,
    };
    let lattice = LatticeShape {
        rows: p.rows,
        columns: p.columns,
        radius: p.radius,
        spacing,
        supports,
    };
    Ok(Plan {
        model: Some(ModelShape {
            elements,
            pore_springs: 0,
            pore_springs_exact: true,
            groups: GROUPS,
            x,
            z,
            spacing,
            material,
            min_mass,
            min_radius: p.radius,
            disc_area: elements as f64 * std::f64::consts::PI * p.radius * p.radius,
            lattice: Some(lattice),
        }),
        work: Work::model(
            model_memory(elements, 2 * elements),
            if p.rows > p.columns {
                "rows"
            } else {
                "columns"
            },
        ),
    })
}

fn run(input: &StageInput) -> Result<StageOutput, StageError> {
    let p: &LatticeParams = input.params()?;
    let material = *p
        .material
        .get()
        .ok_or_else(|| StageError::new("lattice: its material was not resolved"))?;
    let spacing = p.spacing.unwrap_or(2.0 * p.radius);
    let supports = LatticeSupports {
        bottom_row: p.support_bottom,
        top_row: p.support_top,
        end_columns: p.support_end_columns,
    };
    let lattice = square_lattice(p.rows, p.columns, p.radius, spacing, supports, 0, &material);
    let n = lattice.elements.len();
    let mut groups = vec!["inner"; n];
    for (name, members) in [
        ("bottom", &lattice.bottom),
        ("top", &lattice.top),
        ("left", &lattice.left),
        ("right", &lattice.right),
    ] {
        for &m in members {
            groups[m as usize] = name;
        }
    }
    let supports = lattice
        .elements
        .motion
        .iter()
        .filter(|m| m.is_support())
        .count();
    let mut f = Figures::new();
    f.count("elements", n, "elements of the lattice")
        .key("{} elements");
    f.count("inner_elements", n - supports, "elements that move freely")
        .key("{} inner");
    f.count(
        "support_elements",
        supports,
        "elements of the support rows and columns",
    )
    .key("{} support");
    f.number(
        "width_m",
        (p.columns - 1) as f64 * spacing + 2.0 * p.radius,
        "m",
        "outer width of the lattice",
    );
    f.number(
        "height_m",
        (p.rows - 1) as f64 * spacing + 2.0 * p.radius,
        "m",
        "outer height of the lattice",
    );
    f.number(
        "element_mass_kg",
        material.disc_mass(p.radius),
        "kg",
        "mass of one disc (per metre of depth: density in kg/m^2)",
    );
    Ok(StageOutput::new(
        vec![
            elements::to_table(&lattice.elements, &groups),
            divisions_table(&[material]),
        ],
        f,
    ))
}
