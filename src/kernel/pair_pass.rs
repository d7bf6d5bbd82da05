//! The pair pass: every pore-spring pair and every contact candidate evaluated once, in
//! parallel, each writing its own slot of the pair-force buffer. Nothing is summed here, so the
//! pass is deterministic for any thread count; `element_pass.rs` sums each element's slots in a
//! fixed order.
//!
//! Each pass is specialised at compile time on the per-pair effects (friction, contact
//! dashpots, pore springs, pore dashpots, rotation): a disabled effect is not in the loop that
//! runs. [`dispatch!`] picks the specialisation once per step.

use rayon::prelude::*;

use super::contact_law::{PairGeometry, element_contact};
use super::elements::ElementSet;
use super::material::ContactConstants;
use super::neighbours::ContactList;
use super::pore_law::{PoreConstants, pore_spring, shear_offset};
use super::pore_springs::PoreSpringSet;

/// Pairs per rayon task: large enough that task overhead stays small against the work.
pub const MIN_PAIRS_PER_TASK: usize = 2048;

/// Calls `f::<b1, b2, ...>(args)` with the runtime booleans turned into const generics.
macro_rules! dispatch {
    ($f:ident [$($done:tt)*]; []; $args:tt) => { $f::<$($done)*> $args };
    ($f:ident [$($done:tt)*]; [$head:expr $(, $rest:expr)*]; $args:tt) => {
        if $head {
            dispatch!($f [$($done)* true,]; [$($rest),*]; $args)
        } else {
            dispatch!($f [$($done)* false,]; [$($rest),*]; $args)
        }
    };
}
pub(crate) use dispatch;

/// What the pair passes read.
pub struct PairInputs<'a> {
    /// Element state at time t, with the last step's increments.
    pub elements: &'a ElementSet,
    /// Contact constants for each (division a, division b): index a*divisions + b.
    pub contact_table: &'a [ContactConstants],
    /// Pore constants of each division.
    pub pore_table: &'a [PoreConstants],
    /// Number of divisions.
    pub divisions: usize,
    /// 1/dt, s^-1.
    pub rate: f64,
    /// The step being computed (for break records).
    pub step: u64,
}

#[inline(always)]
fn geometry<const ROT: bool>(e: &ElementSet, i: usize, j: usize) -> PairGeometry {
    let rotation = if ROT {
        e.radius[i] * e.step_dphi[i] + e.radius[j] * e.step_dphi[j]
    } else {
        0.0
    };
    PairGeometry::new(
        e.x[j] - e.x[i],
        e.z[j] - e.z[i],
        e.step_dx[i] - e.step_dx[j],
        e.step_dz[i] - e.step_dz[j],
        rotation,
    )
}

/// Pore-spring pairs: the element contact of the bonded pair and its pore spring from one
/// geometry. Writes `out[k]` = [FX_i, FZ_i, M_i, M_j] and returns the number of pore springs
/// that cracked in this step.
pub fn bond_pass<
    const FRICTION: bool,
    const CONTACT_DASHPOT: bool,
    const PORE: bool,
    const PORE_DASHPOT: bool,
    const ROT: bool,
>(
    input: &PairInputs,
    pores: &mut PoreSpringSet,
    out: &mut [[f64; 4]],
) -> u32 {
    let PoreSpringSet {
        i: pi,
        j: pj,
        rest_length,
        rest_dx,
        rest_dz,
        rest_rotation,
        state,
        cause,
        broken_at_step,
        break_normal_force,
        break_shear_force,
        cracked_shear_force,
        contact_shear_force,
    } = pores;
    let e = input.elements;
    (
        state.par_iter_mut(),
        cause.par_iter_mut(),
        broken_at_step.par_iter_mut(),
        break_normal_force.par_iter_mut(),
        break_shear_force.par_iter_mut(),
        cracked_shear_force.par_iter_mut(),
        contact_shear_force.par_iter_mut(),
        out.par_iter_mut(),
    )
        .into_par_iter()
        .enumerate()
        .with_min_len(MIN_PAIRS_PER_TASK)
        .map(
            |(k, (state, cause, at, break_normal, break_shear, cracked, contact_shear, out))| {
                let (i, j) = (pi[k] as usize, pj[k] as usize);
                let g = geometry::<ROT>(e, i, j);
                let (ri, rj) = (e.radius[i], e.radius[j]);
                let division = e.division[i] as usize;
                let contact = &input.contact_table[division * input.divisions + division];
                let (mut normal, mut shear) = element_contact::<FRICTION, CONTACT_DASHPOT>(
                    &g,
                    ri + rj - g.distance,
                    contact,
                    input.rate,
                    contact_shear,
                );
                let mut broke = 0;
                if PORE {
                    let rotation = if ROT {
                        ri * e.phi[i] + rj * e.phi[j] - rest_rotation[k]
                    } else {
                        0.0
                    };
                    let offset = shear_offset(&g, rest_dx[k], rest_dz[k], rotation);
                    let response = pore_spring::<PORE_DASHPOT>(
                        &g,
                        rest_length[k],
                        offset,
                        &input.pore_table[division],
                        input.rate,
                        state,
                        cracked,
                    );
                    normal += response.normal;
                    shear += response.shear;
                    if let Some((why, fpn, fps)) = response.broke {
                        *cause = Some(why);
                        *at = input.step;
                        *break_normal = fpn;
                        *break_shear = fps;
                        broke = 1;
                    }
                }
                *out = g.resultants(normal, shear, ri, rj);
                broke
            },
        )
        .sum()
}

/// Contact candidates without a pore spring. Writes `out[c]` = [FX_i, FZ_i, M_i, M_j].
pub fn contact_pass<const FRICTION: bool, const CONTACT_DASHPOT: bool, const ROT: bool>(
    input: &PairInputs,
    contacts: &mut ContactList,
    out: &mut [[f64; 4]],
) {
    let ContactList { i: ci, j: cj, shear_force } = contacts;
    let e = input.elements;
    (shear_force.par_iter_mut(), out.par_iter_mut())
        .into_par_iter()
        .enumerate()
        .with_min_len(MIN_PAIRS_PER_TASK)
        .for_each(|(c, (history, out))| {
            let (i, j) = (ci[c] as usize, cj[c] as usize);
            let g = geometry::<ROT>(e, i, j);
            let (ri, rj) = (e.radius[i], e.radius[j]);
            let table = e.division[i] as usize * input.divisions + e.division[j] as usize;
            let (normal, shear) = element_contact::<FRICTION, CONTACT_DASHPOT>(
                &g,
                ri + rj - g.distance,
                &input.contact_table[table],
                input.rate,
                history,
            );
            *out = g.resultants(normal, shear, ri, rj);
        });
}
