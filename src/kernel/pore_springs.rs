//! Pore springs: the breakable springs between elements that make a DEM assembly a continuum
//! (paper 2.4, 2.5). This file holds their state and how they are set; their force law and
//! fracture criteria are in `pore_law.rs`.

use super::cell_grid::candidate_pairs;
use super::elements::ElementSet;
use super::material::Material;
use super::pore_law::{BreakCause, PoreState};
use super::strength::StrengthScale;

/// One pore spring breaking: a crack (paper 2.4.2). Forces are those of the intact spring in
/// the step it broke (elastic parts, compression positive).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BreakEvent {
    /// Simulated time of the step in which it broke, s.
    pub time: f64,
    /// The step (the number of steps taken before it).
    pub step: u64,
    /// Index of the pore spring.
    pub pore_spring: u32,
    /// The elements it joined.
    pub i: u32,
    /// The elements it joined.
    pub j: u32,
    /// Midpoint of the two centres, m.
    pub x: f64,
    /// Midpoint of the two centres, m.
    pub z: f64,
    /// Why it broke.
    pub cause: BreakCause,
    /// f_pn at the break, N, compression positive (2.5.4).
    pub normal_force: f64,
    /// f_ps at the break, N, signed (2.5.5).
    pub shear_force: f64,
}

/// Marks a pore spring that has not broken.
pub const NEVER: u64 = u64::MAX;

/// All pore springs of a model, one array per quantity. Index k is pore spring k throughout.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PoreSpringSet {
    /// First element (i < j).
    pub i: Vec<u32>,
    /// Second element.
    pub j: Vec<u32>,
    /// L_ij = R0_ij, the rest length (2.4.3), m.
    pub rest_length: Vec<f64>,
    /// The vector from i to j when the spring was set (the paper's d, Fig. 2.5.1), m.
    pub rest_dx: Vec<f64>,
    /// The vector from i to j when the spring was set, m.
    pub rest_dz: Vec<f64>,
    /// r_i*phi_i + r_j*phi_j when the spring was set, m: rotation is measured from there (2.5.3).
    pub rest_rotation: Vec<f64>,
    /// State 1 or 2.
    pub state: Vec<PoreState>,
    /// Why it cracked; `None` while intact.
    pub cause: Vec<Option<BreakCause>>,
    /// Step in which it cracked, [`NEVER`] while intact.
    pub broken_at_step: Vec<u64>,
    /// Elastic normal force at the break, N (for the break event).
    pub break_normal_force: Vec<f64>,
    /// Elastic shear force at the break, N (for the break event).
    pub break_shear_force: Vec<f64>,
    /// Shear force history of the cracked spring (frictional), N; unused while intact.
    pub cracked_shear_force: Vec<f64>,
    /// Shear history f_es of the element contact between the two bonded elements, N
    /// (2.2.10a); a bonded pair's contact is evaluated with its pore spring.
    pub contact_shear_force: Vec<f64>,
    /// Each spring's strength relative to its division's (see `strength.rs`); empty when every
    /// spring has its division's strength, else one per spring.
    pub strength: Vec<StrengthScale>,
}

impl PoreSpringSet {
    /// Number of pore springs.
    pub fn len(&self) -> usize {
        self.i.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.i.is_empty()
    }

    /// Number of intact pore springs.
    pub fn intact_count(&self) -> usize {
        self.state
            .iter()
            .filter(|s| **s == PoreState::Intact)
            .count()
    }

    /// Adds an intact pore spring between i and j at their current configuration (2.4.3).
    pub fn push(&mut self, elements: &ElementSet, i: u32, j: u32) {
        let (a, b) = if i < j { (i, j) } else { (j, i) };
        let (ia, ib) = (a as usize, b as usize);
        let dx = elements.x[ib] - elements.x[ia];
        let dz = elements.z[ib] - elements.z[ia];
        self.i.push(a);
        self.j.push(b);
        self.rest_length.push((dx * dx + dz * dz).sqrt());
        self.rest_dx.push(dx);
        self.rest_dz.push(dz);
        self.rest_rotation
            .push(elements.radius[ia] * elements.phi[ia] + elements.radius[ib] * elements.phi[ib]);
        self.state.push(PoreState::Intact);
        self.cause.push(None);
        self.broken_at_step.push(NEVER);
        self.break_normal_force.push(0.0);
        self.break_shear_force.push(0.0);
        self.cracked_shear_force.push(0.0);
        self.contact_shear_force.push(0.0);
        if !self.strength.is_empty() {
            self.strength.push(StrengthScale::SAME);
        }
    }

    /// Pore spring k's strength relative to its division's.
    pub fn strength_of(&self, k: usize) -> StrengthScale {
        self.strength.get(k).copied().unwrap_or(StrengthScale::SAME)
    }

    /// Sets pore spring k's strength relative to its division's.
    pub fn set_strength(&mut self, k: usize, scale: StrengthScale) {
        if self.strength.is_empty() {
            if scale.is_same() {
                return;
            }
            self.strength = vec![StrengthScale::SAME; self.len()];
        }
        self.strength[k] = scale;
    }

    /// Sets pore springs between every pair of elements of the same division whose centres are
    /// within alpha*(ri + rj) (2.4.1, 2.4.2), with rest length R0 (2.4.3). Pairs come out sorted
    /// by (i, j), so the set does not depend on thread count.
    pub fn bond(elements: &ElementSet, materials: &[Material]) -> PoreSpringSet {
        let max_reach = materials.iter().map(|m| m.bond_reach).fold(0.0, f64::max);
        let mut set = PoreSpringSet::default();
        if max_reach <= 1.0 {
            return set;
        }
        let pairs = candidate_pairs(elements, |ri, rj| max_reach * (ri + rj));
        for (i, j) in pairs {
            let (iu, ju) = (i as usize, j as usize);
            let division = elements.division[iu];
            if division != elements.division[ju] {
                continue;
            }
            let alpha = materials[division as usize].bond_reach;
            let dx = elements.x[ju] - elements.x[iu];
            let dz = elements.z[ju] - elements.z[iu];
            let reach = alpha * (elements.radius[iu] + elements.radius[ju]);
            if alpha > 1.0 && (dx * dx + dz * dz).sqrt() <= reach {
                set.push(elements, i, j);
            }
        }
        set
    }

    /// Keeps only the pore springs for which `keep(k)` holds, in order.
    pub fn retain(&mut self, keep: impl Fn(usize) -> bool) {
        let kept: Vec<usize> = (0..self.len()).filter(|&k| keep(k)).collect();
        fn pick<T: Copy>(v: &[T], kept: &[usize]) -> Vec<T> {
            kept.iter().map(|&k| v[k]).collect()
        }
        *self = PoreSpringSet {
            i: pick(&self.i, &kept),
            j: pick(&self.j, &kept),
            rest_length: pick(&self.rest_length, &kept),
            rest_dx: pick(&self.rest_dx, &kept),
            rest_dz: pick(&self.rest_dz, &kept),
            rest_rotation: pick(&self.rest_rotation, &kept),
            state: pick(&self.state, &kept),
            cause: pick(&self.cause, &kept),
            broken_at_step: pick(&self.broken_at_step, &kept),
            break_normal_force: pick(&self.break_normal_force, &kept),
            break_shear_force: pick(&self.break_shear_force, &kept),
            cracked_shear_force: pick(&self.cracked_shear_force, &kept),
            contact_shear_force: pick(&self.contact_shear_force, &kept),
            strength: if self.strength.is_empty() {
                Vec::new()
            } else {
                pick(&self.strength, &kept)
            },
        };
    }

    /// Marks pore spring k cracked with the given cause, as a stage that incites a rupture does
    /// (paper 6.3.1: "instantaneously breaking a few pore springs"). Returns false if it was
    /// cracked already.
    pub fn crack(&mut self, k: usize, cause: BreakCause, step: u64) -> bool {
        if self.state[k] == PoreState::Cracked {
            return false;
        }
        self.state[k] = PoreState::Cracked;
        self.cause[k] = Some(cause);
        self.broken_at_step[k] = step;
        self.cracked_shear_force[k] = 0.0;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::elements::Motion;

    #[test]
    fn bonds_only_pairs_within_alpha_of_the_same_division() {
        let m = Material::paper_table_6_1();
        let mut other = m;
        other.bond_reach = 1.1;
        let mut e = ElementSet::default();
        e.push(0.0, 0.0, 1.0, 0, &m, Motion::Free);
        e.push(2.15, 0.0, 1.0, 0, &m, Motion::Free); // 2.15 <= 2.2: bonded
        e.push(4.4, 0.0, 1.0, 0, &m, Motion::Free); // 2.25 from the previous: not bonded
        e.push(2.15, 2.0, 1.0, 1, &other, Motion::Free); // other division: never bonded
        let set = PoreSpringSet::bond(&e, &[m, other]);
        assert_eq!(set.i, vec![0]);
        assert_eq!(set.j, vec![1]);
        assert!((set.rest_length[0] - 2.15).abs() < 1e-12);
        assert_eq!(set.state[0], PoreState::Intact);
    }

    #[test]
    fn alpha_at_most_one_sets_no_pore_springs() {
        let mut m = Material::paper_table_6_1();
        m.bond_reach = 1.0;
        let mut e = ElementSet::default();
        e.push(0.0, 0.0, 1.0, 0, &m, Motion::Free);
        e.push(1.9, 0.0, 1.0, 0, &m, Motion::Free);
        assert!(PoreSpringSet::bond(&e, &[m]).is_empty());
    }
}
