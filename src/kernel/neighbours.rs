//! Neighbour lists: the contact list with a Verlet skin, found with the cell grid
//! (`cell_grid.rs`), and the gather list the element pass walks. A rebuild is O(N) on the
//! dense grid (O(N log N) on the sorted cells that replace it for a sprawling model); between
//! rebuilds a step is O(N). The list holds every pair closer than
//! ri + rj + skin and is rebuilt when an element has moved more than half the skin since the
//! last build, so no contact can form unseen (contacts between elements that were never
//! neighbours form on their own).
//!
//! Where elements cross half the skin in a few steps (the slipping elements of a rupture, at
//! 300 m/s, cross half a skin of a tenth of a radius in four), a scene may let the skin grow
//! (`SceneConfig::skin_max`): each rebuild that motion triggers sizes the next skin for
//! [`SKIN_STEPS`] steps at the pace the fastest element moved ([`Neighbours::adapt_skin`]),
//! and a slower model brings it back down. Only the list's length changes: a pair farther apart
//! than its radii adds no force.
//!
//! Pairs joined by a pore spring are not in the contact list: the pore-spring pass evaluates
//! their element contact together with the pore spring, from one distance computation.

use super::cell_grid::candidate_pairs;
use super::elements::ElementSet;
use super::gather::GatherList;
use super::pore_springs::PoreSpringSet;

/// The steps the fastest element should take to cross half the skin, where the skin may grow.
pub const SKIN_STEPS: f64 = 32.0;

/// Element contacts between pairs without a pore spring, with their tangential history.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ContactList {
    /// First element (i < j); the list is sorted by (i, j).
    pub i: Vec<u32>,
    /// Second element.
    pub j: Vec<u32>,
    /// f_es, the elastic shear force of the element spring (2.2.10a), N. History: it lives
    /// while the pair is in contact and is zero when apart (2.2.11a).
    pub shear_force: Vec<f64>,
}

impl ContactList {
    /// Number of pairs in the list (in contact or within the skin).
    pub fn len(&self) -> usize {
        self.i.len()
    }

    /// Whether the list is empty.
    pub fn is_empty(&self) -> bool {
        self.i.is_empty()
    }
}

/// The neighbour state of a model: contact list, gather list and the skin bookkeeping.
#[derive(Clone, Debug, Default)]
pub struct Neighbours {
    /// Verlet skin, m.
    pub skin: f64,
    /// Contact candidates.
    pub contacts: ContactList,
    /// Per-element slots to sum.
    pub gather: GatherList,
    /// Positions at the last build.
    pub x_ref: Vec<f64>,
    /// Positions at the last build.
    pub z_ref: Vec<f64>,
    /// Pore-spring partners of each element, sorted (CSR): offsets.
    bonded_offsets: Vec<u32>,
    /// Pore-spring partners of each element, sorted (CSR): partners.
    bonded: Vec<u32>,
    /// Number of builds so far.
    pub builds: u64,
    /// The step at which the list was last built.
    pub built_at: u64,
}

impl Neighbours {
    /// A neighbour state for these elements and pore springs; call [`Neighbours::rebuild`].
    pub fn new(elements: &ElementSet, pores: &PoreSpringSet, skin: f64) -> Neighbours {
        let n = elements.len();
        let mut count = vec![0u32; n + 1];
        for k in 0..pores.len() {
            count[pores.i[k] as usize + 1] += 1;
            count[pores.j[k] as usize + 1] += 1;
        }
        for e in 0..n {
            count[e + 1] += count[e];
        }
        let mut fill = count.clone();
        let mut bonded = vec![0u32; count[n] as usize];
        for k in 0..pores.len() {
            let (a, b) = (pores.i[k] as usize, pores.j[k] as usize);
            bonded[fill[a] as usize] = b as u32;
            fill[a] += 1;
            bonded[fill[b] as usize] = a as u32;
            fill[b] += 1;
        }
        for e in 0..n {
            bonded[count[e] as usize..count[e + 1] as usize].sort_unstable();
        }
        Neighbours {
            skin,
            bonded_offsets: count,
            bonded,
            ..Neighbours::default()
        }
    }

    /// The skin of the next build, after the fastest element moved `moved` (m) from its place
    /// at the last build in `steps` steps: twice what it would cross in [`SKIN_STEPS`] steps at
    /// that pace, within `floor..=cap` (m; `floor <= cap`). A function of the model's motion
    /// alone, so the same for any thread count.
    pub fn adapt_skin(&mut self, moved: f64, steps: u64, floor: f64, cap: f64) {
        let pace = moved / steps.max(1) as f64;
        self.skin = (2.0 * SKIN_STEPS * pace).max(floor).min(cap);
    }

    fn is_bonded(&self, i: u32, j: u32) -> bool {
        let (a, b) = (
            self.bonded_offsets[i as usize] as usize,
            self.bonded_offsets[i as usize + 1] as usize,
        );
        self.bonded[a..b].binary_search(&j).is_ok()
    }

    /// Restores a saved contact list and the positions of its build, exactly as they were (no
    /// search), so that a continued simulation is bit-identical to one that never stopped.
    pub fn restore(
        &mut self,
        contacts: ContactList,
        x_ref: Vec<f64>,
        z_ref: Vec<f64>,
        pores: &PoreSpringSet,
        builds: u64,
    ) {
        let n = x_ref.len();
        self.contacts = contacts;
        self.build_gather(n, pores);
        self.x_ref = x_ref;
        self.z_ref = z_ref;
        self.builds = builds;
    }

    /// Rebuilds the contact list (keeping the shear history of pairs still listed) and the
    /// gather list.
    pub fn rebuild(&mut self, elements: &ElementSet, pores: &PoreSpringSet) {
        let skin = self.skin;
        let pairs = candidate_pairs(elements, |ri, rj| ri + rj + skin);
        let old = std::mem::take(&mut self.contacts);
        let mut fresh = ContactList::default();
        let mut o = 0usize;
        for (i, j) in pairs {
            if self.is_bonded(i, j) {
                continue;
            }
            // Both lists are sorted by (i, j): a linear merge carries the history over.
            while o < old.len() && (old.i[o], old.j[o]) < (i, j) {
                o += 1;
            }
            let history = if o < old.len() && (old.i[o], old.j[o]) == (i, j) {
                old.shear_force[o]
            } else {
                0.0
            };
            fresh.i.push(i);
            fresh.j.push(j);
            fresh.shear_force.push(history);
        }
        self.contacts = fresh;
        self.build_gather(elements.len(), pores);
        self.x_ref.clone_from(&elements.x);
        self.z_ref.clone_from(&elements.z);
        self.builds += 1;
    }

    fn build_gather(&mut self, n: usize, pores: &PoreSpringSet) {
        let mut offsets = vec![0u32; n + 1];
        let pairs = || {
            (pores.i.iter().zip(&pores.j))
                .chain(self.contacts.i.iter().zip(&self.contacts.j))
                .enumerate()
        };
        for (_, (&i, &j)) in pairs() {
            offsets[i as usize + 1] += 1;
            offsets[j as usize + 1] += 1;
        }
        for e in 0..n {
            offsets[e + 1] += offsets[e];
        }
        let mut fill = offsets.clone();
        let mut entries = vec![0u32; offsets[n] as usize];
        for (slot, (&i, &j)) in pairs() {
            let at = u32::try_from(4 * slot).expect("fewer than 2^30 pairs");
            entries[fill[i as usize] as usize] = at;
            fill[i as usize] += 1;
            entries[fill[j as usize] as usize] = at | 1;
            fill[j as usize] += 1;
        }
        let slots = pores.len() + self.contacts.len();
        self.gather = GatherList::new(offsets, entries, slots);
    }
}
