//! The gather list of (2.2.13): which pair slots each element sums, and the sum.
//!
//! Slot k < bonds is pore spring k; slot bonds + c is contact c. A slot holds its pair's
//! resultants once, [FX_i, FZ_i, M_i, M_j] ([`PairSlot`]): element i takes (FX, FZ, M_i),
//! element j (-FX, -FZ, M_j), Newton's third law. An entry is `4*slot + side`, side 0 when the
//! element is the pair's i, 1 when it is j: the index of the slot's FX in the slots as one
//! array of f64, plus the side, so that M_i or M_j is at the entry plus two. Each element sums its entries in list order (bonds
//! by index, then contacts by index), so the sums have the same bits on any thread count; j's
//! share is added as the negated force, the same bits as subtracting it.
//!
//! One slot of 32 bytes per pair, in place of a half-slot of 24 bytes for each of its two
//! elements, is a third less for the pair passes to write and the element pass to read: the
//! element pass of a model too large for the caches waits on that traffic.
//!
//! The list is checked once, when it is made ([`GatherList::new`]): its offsets rise from 0 to
//! the number of entries, and every entry names a side of a slot of the pair-force array it
//! was made for. The sum then reads the entries and the slots without a bounds check per
//! entry. In case P those checks and the range checks per element were a third of the sum's
//! instructions, and the sum about a seventh of a step.

/// The sign bit that side 0 (i) and side 1 (j) flip in FX and FZ (no entry has side 2 or 3).
const FLIP: [u64; 4] = [0, 1 << 63, 0, 0];

/// One pair's resultants [FX_i, FZ_i, M_i, M_j] (see `PairGeometry::resultants_split`): the
/// force on i and the moments on both; the force on j is the negated force on i.
pub type PairSlot = [f64; 4];

/// Which pair slots each element sums, in a fixed order (see the module's doc). Made only
/// by [`GatherList::new`], which checks what [`GatherList::sum_into`] relies on.
#[derive(Clone, Debug, PartialEq)]
pub struct GatherList {
    /// Entries of element e are `entries[offsets[e]..offsets[e + 1]]`.
    offsets: Vec<u32>,
    /// `4*slot + side`, each slot below `slots`, each side 0 or 1.
    entries: Vec<u32>,
    /// The length of the pair-force array the entries index.
    slots: usize,
}

impl Default for GatherList {
    /// The list of a model without elements.
    fn default() -> GatherList {
        GatherList::new(vec![0], Vec::new(), 0)
    }
}

impl GatherList {
    /// The list with `offsets` (one per element and one more) into `entries`, which index
    /// the sides of an array of `slots` slots.
    ///
    /// # Panics
    /// If the offsets do not start at 0, fall somewhere, or end elsewhere than at the number
    /// of entries, or an entry names a slot `slots` or past or a side past 1: a list the
    /// neighbour build cannot make.
    pub fn new(offsets: Vec<u32>, entries: Vec<u32>, slots: usize) -> GatherList {
        assert_eq!(
            offsets.first(),
            Some(&0),
            "the gather offsets must start at 0"
        );
        assert!(
            offsets.windows(2).all(|w| w[0] <= w[1]),
            "the gather offsets must not fall"
        );
        assert_eq!(
            offsets.last().map(|&o| o as usize),
            Some(entries.len()),
            "the gather offsets must end at the number of entries"
        );
        assert!(
            entries.iter().all(|&e| ((e >> 2) as usize) < slots),
            "a gather entry names a slot past the pair forces"
        );
        assert!(
            entries.iter().all(|&e| e & 3 <= 1),
            "a gather entry names a side other than i or j"
        );
        GatherList {
            offsets,
            entries,
            slots,
        }
    }

    /// (2.2.13): for the elements `first..first + out.len()`, each one's sides of `slots`
    /// summed in list order, into `out`.
    ///
    /// # Panics
    /// If `slots` is not the pair-force array the list was made for (its length differs), or
    /// the elements run past the list's.
    #[inline(always)]
    pub fn sum_into(&self, first: usize, slots: &[PairSlot], out: &mut [[f64; 3]]) {
        assert_eq!(
            slots.len(),
            self.slots,
            "the gather list was made for another pair-force array"
        );
        let flat = slots.as_flattened();
        let offsets = &self.offsets[first..first + out.len() + 1];
        let mut start = offsets[0] as usize;
        for (o, &end) in out.iter_mut().zip(&offsets[1..]) {
            let end = end as usize;
            // SAFETY: `new` checked that the offsets never fall and end at entries.len(), so
            // start <= end <= entries.len().
            let mine = unsafe { self.entries.get_unchecked(start..end) };
            let (mut fx, mut fz, mut moment) = (0.0, 0.0, 0.0);
            for &entry in mine {
                let (e, side) = (entry as usize, (entry & 3) as usize);
                let force = e & !3;
                // SAFETY: `new` checked every entry's slot < self.slots and side <= 1, and
                // self.slots * 4 == flat.len() (asserted above): force + 1 and e + 2 (side 0)
                // or e + 2 = force + 3 (side 1) lie within the slot.
                let (f0, f1, m) = unsafe {
                    (
                        *flat.get_unchecked(force),
                        *flat.get_unchecked(force + 1),
                        *flat.get_unchecked(e + 2),
                    )
                };
                // j's share: the force's sign bits flipped, exactly its negation
                let flip = FLIP[side];
                fx += f64::from_bits(f0.to_bits() ^ flip);
                fz += f64::from_bits(f1.to_bits() ^ flip);
                moment += m;
            }
            *o = [fx, fz, moment];
            start = end;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_element_sums_its_sides_of_the_slots_in_list_order() {
        let slots = [
            [1.0, 2.0, 3.0, 5.0],
            [10.0, 20.0, 30.0, 50.0],
            [1.0, 0.25, 0.125, 7.0],
            [-1e16, 1.0, 0.5, 0.0],
        ];
        // element 0: slot 0 as j (1) and slot 1 as i (4); element 1: none; element 2: slot 2
        // as i (8), slot 3 as j (13), slot 3 as i (12)
        let g = GatherList::new(vec![0, 2, 2, 5], vec![1, 4, 8, 13, 12], 4);
        let mut out = [[f64::NAN; 3]; 3];
        g.sum_into(0, &slots, &mut out);
        // j takes the negated force and M_j
        assert_eq!(out[0], [-1.0 + 10.0, -2.0 + 20.0, 5.0 + 30.0]);
        assert_eq!(out[1], [0.0, 0.0, 0.0]);
        // in list order 1 + 1e16 rounds to 1e16 and the 1 is lost; in another it would not be
        let in_order = ((0.0 + 1.0) + 1e16) + -1e16;
        assert_eq!(in_order, 0.0);
        assert_eq!(((0.0 + 1e16) + -1e16) + 1.0, 1.0);
        assert_eq!(
            out[2],
            [in_order, ((0.25 - 1.0) + 1.0), (0.125 + 0.0) + 0.5]
        );
        let mut last = [[f64::NAN; 3]; 1];
        g.sum_into(2, &slots, &mut last);
        assert_eq!(last[0], out[2]);
    }

    #[test]
    fn js_share_has_the_bits_of_subtracting_the_force_signed_zeros_and_all() {
        // (0 + a) then j's side of f: the bits of (0 + a) - f, for each sign of zero, a
        // rounding case and a plain one
        let g = GatherList::new(vec![0, 2], vec![4, 1], 2);
        for (a, f) in [
            (0.0, 0.0),
            (-0.0, 0.0),
            (0.0, -0.0),
            (-0.0, -0.0),
            (1.0, 1e-17),
            (1.0, 0.25),
        ] {
            let mut out = [[f64::NAN; 3]; 1];
            g.sum_into(0, &[[f, f, 9.0, f], [a, a, a, 9.0]], &mut out);
            let want = ((0.0 + a) - f).to_bits();
            assert_eq!(out[0][0].to_bits(), want, "{a} {f}");
            assert_eq!(out[0][1].to_bits(), want, "{a} {f}");
            assert_eq!(out[0][2].to_bits(), ((0.0 + a) + f).to_bits(), "{a} {f}");
        }
    }

    #[test]
    #[should_panic(expected = "past the pair forces")]
    fn an_entry_past_the_pair_forces_is_refused_when_the_list_is_made() {
        GatherList::new(vec![0, 1], vec![16], 4);
    }

    #[test]
    #[should_panic(expected = "a side other than i or j")]
    fn an_entry_with_a_side_past_j_is_refused_when_the_list_is_made() {
        GatherList::new(vec![0, 1], vec![2], 4);
    }

    #[test]
    #[should_panic(expected = "must not fall")]
    fn falling_offsets_are_refused() {
        GatherList::new(vec![0, 2, 1, 2], vec![0, 1], 4);
    }

    #[test]
    #[should_panic(expected = "end at the number of entries")]
    fn offsets_that_end_short_of_the_entries_are_refused() {
        GatherList::new(vec![0, 1], vec![0, 1], 4);
    }

    #[test]
    #[should_panic(expected = "another pair-force array")]
    fn a_sum_over_another_pair_force_array_is_refused() {
        let g = GatherList::new(vec![0, 1], vec![12], 4);
        g.sum_into(0, &[[0.0; 4]; 3], &mut [[0.0; 3]; 1]);
    }
}
