//! The gather list of (2.2.13): which pair half-slots each element sums, and the sum.
//!
//! Slot k < bonds is pore spring k; slot bonds + c is contact c. Each slot has two halves, the
//! force on i and the force on j: an entry is the half-slot `2*slot + side`, side 0 when the
//! element is the pair's i, 1 when it is j. Each element sums its entries in list order (bonds
//! by index, then contacts by index), so the sums have the same bits on any thread count.
//!
//! The list is checked once, when it is made ([`GatherList::new`]): its offsets rise from 0 to
//! the number of entries, and every entry names a half-slot of the pair-force array it was made
//! for. The sum then reads the entries and the half-slots without a bounds check per entry. In
//! case P those checks and the range checks per element were a third of the sum's
//! instructions, and the sum about a seventh of a step.

/// Which pair half-slots each element sums, in a fixed order (see the module's doc). Made only
/// by [`GatherList::new`], which checks what [`GatherList::sum_into`] relies on.
#[derive(Clone, Debug, PartialEq)]
pub struct GatherList {
    /// Entries of element e are `entries[offsets[e]..offsets[e + 1]]`.
    offsets: Vec<u32>,
    /// Half-slot indices, each below `half_slots`.
    entries: Vec<u32>,
    /// The length of the pair-force array the entries index.
    half_slots: usize,
}

impl Default for GatherList {
    /// The list of a model without elements.
    fn default() -> GatherList {
        GatherList::new(vec![0], Vec::new(), 0)
    }
}

impl GatherList {
    /// The list with `offsets` (one per element and one more) into `entries`, which index an
    /// array of `half_slots` half-slots.
    ///
    /// # Panics
    /// If the offsets do not start at 0, fall somewhere, or end elsewhere than at the number
    /// of entries, or an entry is `half_slots` or more: a list the neighbour build cannot make.
    pub fn new(offsets: Vec<u32>, entries: Vec<u32>, half_slots: usize) -> GatherList {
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
            entries.iter().all(|&e| (e as usize) < half_slots),
            "a gather entry names a half-slot past the pair forces"
        );
        GatherList {
            offsets,
            entries,
            half_slots,
        }
    }

    /// (2.2.13): for the elements `first..first + out.len()`, each one's half-slots of `slots`
    /// summed in list order, into `out`.
    ///
    /// # Panics
    /// If `slots` is not the pair-force array the list was made for (its length differs), or
    /// the elements run past the list's.
    #[inline(always)]
    pub fn sum_into(&self, first: usize, slots: &[[f64; 3]], out: &mut [[f64; 3]]) {
        assert_eq!(
            slots.len(),
            self.half_slots,
            "the gather list was made for another pair-force array"
        );
        let offsets = &self.offsets[first..first + out.len() + 1];
        let mut start = offsets[0] as usize;
        for (o, &end) in out.iter_mut().zip(&offsets[1..]) {
            let end = end as usize;
            // SAFETY: `new` checked that the offsets never fall and end at entries.len(), so
            // start <= end <= entries.len().
            let mine = unsafe { self.entries.get_unchecked(start..end) };
            let (mut fx, mut fz, mut moment) = (0.0, 0.0, 0.0);
            for &half in mine {
                // SAFETY: `new` checked every entry < half_slots, and half_slots ==
                // slots.len() (asserted above).
                let f = unsafe { slots.get_unchecked(half as usize) };
                fx += f[0];
                fz += f[1];
                moment += f[2];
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
    fn each_element_sums_its_half_slots_in_list_order() {
        let slots = [
            [1.0, 2.0, 3.0],
            [10.0, 20.0, 30.0],
            [1.0, 0.25, 0.125],
            [1e16, -1.0, 0.0],
            [-1e16, 4.0, 0.0],
        ];
        // element 0: half-slots 1 and 0; element 1: none; element 2: 2, 3, 4
        let g = GatherList::new(vec![0, 2, 2, 5], vec![1, 0, 2, 3, 4], 5);
        let mut out = [[f64::NAN; 3]; 3];
        g.sum_into(0, &slots, &mut out);
        assert_eq!(out[0], [11.0, 22.0, 33.0]);
        assert_eq!(out[1], [0.0, 0.0, 0.0]);
        // in list order 1 + 1e16 rounds to 1e16 and the 1 is lost; in another it would not be
        let in_order = ((0.0 + 1.0) + 1e16) + -1e16;
        assert_eq!(in_order, 0.0);
        assert_eq!(((0.0 + 1e16) + -1e16) + 1.0, 1.0);
        assert_eq!(out[2], [in_order, ((0.25 + -1.0) + 4.0), 0.125]);
        let mut last = [[f64::NAN; 3]; 1];
        g.sum_into(2, &slots, &mut last);
        assert_eq!(last[0], out[2]);
    }

    #[test]
    #[should_panic(expected = "past the pair forces")]
    fn an_entry_past_the_pair_forces_is_refused_when_the_list_is_made() {
        GatherList::new(vec![0, 1], vec![4], 4);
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
        let g = GatherList::new(vec![0, 1], vec![3], 4);
        g.sum_into(0, &[[0.0; 3]; 3], &mut [[0.0; 3]; 1]);
    }
}
