//! The square lattice of equal discs of the paper's section 6 (and the kernel benchmark):
//! rows x columns, row 0 at the bottom, with support rows and end columns marked.

use super::elements::{ElementSet, Motion};
use super::material::Material;

/// Which elements of a lattice are supports (held fixed until a stage drives them).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LatticeSupports {
    /// The bottom row.
    pub bottom_row: bool,
    /// The top row.
    pub top_row: bool,
    /// The first and last column (between the rows).
    pub end_columns: bool,
}

impl LatticeSupports {
    /// The paper's fault model (6.1): top and bottom rows and both end columns.
    pub const PAPER: LatticeSupports = LatticeSupports {
        bottom_row: true,
        top_row: true,
        end_columns: true,
    };
}

/// A lattice and its element groups (indices, ascending).
#[derive(Clone, Debug, PartialEq)]
pub struct Lattice {
    /// The elements; element (row, column) has index row*columns + column.
    pub elements: ElementSet,
    /// The bottom row.
    pub bottom: Vec<u32>,
    /// The top row.
    pub top: Vec<u32>,
    /// The first column without the corners.
    pub left: Vec<u32>,
    /// The last column without the corners.
    pub right: Vec<u32>,
    /// The inner (free) elements.
    pub inner: Vec<u32>,
}

/// Discs of radius `radius` at centre spacing `spacing` on `rows` x `columns` points,
/// the first at (0, 0), all of division `division`.
pub fn square_lattice(
    rows: usize,
    columns: usize,
    radius: f64,
    spacing: f64,
    supports: LatticeSupports,
    division: u32,
    material: &Material,
) -> Lattice {
    let mut lattice = Lattice {
        elements: ElementSet::default(),
        bottom: Vec::new(),
        top: Vec::new(),
        left: Vec::new(),
        right: Vec::new(),
        inner: Vec::new(),
    };
    for row in 0..rows {
        for column in 0..columns {
            let (bottom, top) = (row == 0, row + 1 == rows);
            let (left, right) = (column == 0, column + 1 == columns);
            let support = (bottom && supports.bottom_row)
                || (top && supports.top_row)
                || ((left || right) && !bottom && !top && supports.end_columns);
            let motion = if support { Motion::FIXED } else { Motion::Free };
            let x = column as f64 * spacing;
            let z = row as f64 * spacing;
            let index = lattice
                .elements
                .push(x, z, radius, division, material, motion);
            let group = if bottom {
                &mut lattice.bottom
            } else if top {
                &mut lattice.top
            } else if left {
                &mut lattice.left
            } else if right {
                &mut lattice.right
            } else {
                &mut lattice.inner
            };
            group.push(index);
            if !support && (bottom || top || left || right) {
                lattice.inner.push(index);
            }
        }
    }
    lattice.inner.sort_unstable();
    lattice
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_fault_model_has_894_inner_and_606_support_elements() {
        let m = Material::paper_table_6_1();
        let l = square_lattice(5, 300, 2.5, 5.0, LatticeSupports::PAPER, 0, &m);
        let supports = l.elements.motion.iter().filter(|m| m.is_support()).count();
        assert_eq!(
            (l.elements.len(), supports, l.inner.len()),
            (1500, 606, 894)
        );
        assert_eq!(l.elements.x[299], 1495.0);
        assert_eq!(l.elements.z[1499], 20.0);
    }
}
