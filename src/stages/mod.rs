//! Stage kinds. A stage reads its typed parameters and its upstream tables, drives the kernel,
//! and hands back tables and its figures. It never sees cache paths, and nothing here imports
//! the pipeline: the pipeline calls the kinds through their one [`REGISTRY`].
//!
//! - [`fault`]: the section-6/7 experiments on the fault lattice (lattice, rupture, second
//!   crack, crack swarm, and what they share: incitation, barriers, the rupture front);
//! - [`crust`]: the section-4/5 experiments on the crust assembly (packing, compression, shear
//!   box, fracture by beta);
//! - [`shared`]: what both use: the scene and its energy ledger and guards, damping to rest,
//!   bonding, press and pre-shear, the critical parameters, the fracture demand;
//! - [`report`]: the experiments' figures beside the paper's;
//! - [`collect`]: the summaries of many stages (a matrix) as one table;
//! - [`figures`]: the paper's figures drawn from a stage's tables;
//! - [`params`]: parameters, their shared groups and their resolution.

pub mod calibrate;
pub mod collect;
pub mod crust;
pub mod fault;
pub mod figures;
pub mod params;
pub mod plan;
pub mod report;
pub mod shared;

use crate::tables::Table;
use crate::tables::summary::Figures;

pub use params::{ParamError, Params, Resolver};

/// How a kind parses its parameters (kind and needs removed) against the pipeline's defaults
/// and materials.
pub type ParseFn = fn(serde_yaml::Value, &Resolver) -> Result<Box<dyn Params>, ParamError>;

/// How a kind runs.
pub type RunFn = fn(&StageInput) -> Result<StageOutput, StageError>;

/// A stage kind.
pub struct StageKind {
    /// The name pipeline files use (`kind: lattice`).
    pub name: &'static str,
    /// Bumped when the kind's meaning changes; part of the cache key.
    pub version: u32,
    /// Whether the stage draws random numbers (then its derived seed is part of its key).
    pub uses_seed: bool,
    /// Whether its results name the stages it needs (a `collect` table's `stage` column): then
    /// their names are part of its parameters, so a renamed upstream reruns it.
    pub names_upstream: bool,
    /// Tables it reads from the stages it needs.
    pub reads: &'static [&'static str],
    /// Tables it writes (`summary` among them: its figures).
    pub writes: &'static [&'static str],
    /// The pictures drawn from its tables ([`figures::FIGURES`]), in its results folder's
    /// `figures/` as PNG and SVG.
    pub figures: &'static [&'static str],
    /// Its own parameter fields, for suggestions.
    pub fields: &'static [&'static str],
    /// Whether it integrates a model in time (then the [`params::Integration`] fields are
    /// its parameters too).
    pub dynamic: bool,
    /// Parses, resolves and checks its parameters (kind and needs removed).
    pub parse: ParseFn,
    /// Plans it before anything runs: the model it hands on and the work it does
    /// ([`plan`]).
    pub plan: plan::PlanFn,
    /// Runs it.
    pub run: RunFn,
}

impl StageKind {
    /// Every parameter field it accepts: its own, then the integration group's.
    pub fn all_fields(&self) -> Vec<&'static str> {
        let mut out = self.fields.to_vec();
        if self.dynamic {
            out.extend(params::integration::FIELDS);
        }
        out
    }
}

impl std::fmt::Debug for StageKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "StageKind({} v{})", self.name, self.version)
    }
}

/// Every stage kind.
pub static REGISTRY: &[StageKind] = &[
    fault::lattice::KIND,
    crust::packing::KIND,
    shared::bond::KIND,
    shared::drive::PRESS,
    shared::drive::PRESHEAR,
    shared::critical::KIND,
    fault::rupture::KIND,
    fault::second_crack::KIND,
    fault::crack_swarm::KIND,
    fault::wave_speed::KIND,
    report::KIND,
    collect::KIND,
    calibrate::KIND,
    crust::compress::KIND,
    crust::shear_box::KIND,
    crust::fracture_by_beta::KIND,
];

/// The kind called `name`.
pub fn kind(name: &str) -> Option<&'static StageKind> {
    REGISTRY.iter().find(|k| k.name == name)
}

/// A stage that failed while running (exit code 1).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct StageError {
    /// What went wrong.
    pub message: String,
    /// The last good state, when a guard stopped the stage: the runner writes it to the
    /// diagnostic folder (never to the cache).
    pub diagnostic: Option<Vec<Table>>,
}

impl StageError {
    /// A failure with this message.
    pub fn new(message: impl Into<String>) -> StageError {
        StageError {
            message: message.into(),
            diagnostic: None,
        }
    }
}

/// Where a long stage is: `done` of `total` in its own unit (steps, trials), and what it is
/// doing in simulated time (`damping to rest, t = 0.31 s / at most 0.80 s`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Tick<'a> {
    /// Units done.
    pub done: u64,
    /// Units it plans at most.
    pub total: u64,
    /// What it is doing ("" when it says nothing).
    pub phase: &'a str,
    /// Simulated time into the phase, s.
    pub time_s: Option<f64>,
    /// The phase's simulated time at most, s.
    pub until_s: Option<f64>,
}

impl<'a> Tick<'a> {
    /// `done` of `total` units.
    pub fn units(done: u64, total: u64) -> Tick<'a> {
        Tick {
            done,
            total,
            ..Tick::default()
        }
    }

    /// The same tick in phase `phase`, `time` s into it of at most `until` s.
    pub fn at(self, phase: &'a str, time: f64, until: f64) -> Tick<'a> {
        Tick {
            phase,
            time_s: Some(time),
            until_s: Some(until),
            ..self
        }
    }

    /// The same tick in phase `phase`, with no simulated time.
    pub fn doing(self, phase: &'a str) -> Tick<'a> {
        Tick { phase, ..self }
    }

    /// This tick as `offset + done * share / total` of `total_all` (a phase inside a stage).
    pub fn within(self, offset: u64, share: u64, total_all: u64) -> Tick<'a> {
        Tick {
            done: offset + self.done * share / self.total.max(1),
            total: total_all,
            ..self
        }
    }
}

/// Progress of a long stage.
pub type ProgressFn<'a> = &'a (dyn Fn(Tick) + Sync);

/// What a stage is given.
pub struct StageInput<'a> {
    /// Its parameters, resolved (materials as values, defaults filled in).
    pub params: &'a dyn Params,
    /// The seed derived for this stage.
    pub seed: u64,
    /// The upstream stages' tables, by stage name, in `needs` order.
    pub upstream: Vec<(&'a str, &'a [Table])>,
    /// Reports progress of a long stage.
    pub progress: ProgressFn<'a>,
    /// The stage's share of the rayon pool it runs on (the pipeline counts the stages on it).
    pub pool_share: crate::kernel::PoolShare,
}

impl StageInput<'_> {
    /// The parameters as the kind's own type.
    pub fn params<P: 'static>(&self) -> Result<&P, StageError> {
        self.params.as_any().downcast_ref::<P>().ok_or_else(|| {
            StageError::new(format!(
                "the stage was given parameters of another kind (expected {})",
                std::any::type_name::<P>()
            ))
        })
    }

    /// A dynamic stage's parameters: the integration group and the kind's own.
    pub fn dynamic<P: 'static>(&self) -> Result<(&params::Integration, &P), StageError> {
        let d = self.params::<params::Dynamic<P>>()?;
        Ok((&d.integration, &d.params))
    }

    /// The first table called `name` among the upstream stages' tables.
    pub fn upstream_table(&self, name: &str) -> Result<&Table, StageError> {
        self.upstream
            .iter()
            .find_map(|(_, tables)| Table::find(tables, name))
            .ok_or_else(|| StageError::new(format!("no stage it needs wrote a '{name}' table")))
    }
}

/// What a stage hands back.
pub struct StageOutput {
    /// Its tables, but for `summary`, which the runner makes from `figures`.
    pub tables: Vec<Table>,
    /// Its figures: the `summary` table, the run table's key figure and the manifest's list.
    pub figures: Figures,
    /// Text documents (name, contents) written beside its tables, such as a report's
    /// `summary.md`; `results/<pipeline>/<name>` links to each.
    pub documents: Vec<(String, String)>,
}

impl StageOutput {
    /// Tables and figures, no documents.
    pub fn new(tables: Vec<Table>, figures: Figures) -> StageOutput {
        StageOutput {
            tables,
            figures,
            documents: Vec::new(),
        }
    }
}
