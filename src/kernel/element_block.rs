//! One block of a task's elements as the element pass integrates it (`element_pass.rs`, and
//! four at a time `element_lanes.rs`): a slice of each state array, all of the block's length.

use super::elements::Motion;

/// One block of a task's elements: every slice has the block's length.
pub(super) struct Block<'a> {
    pub(super) x: &'a mut [f64],
    pub(super) z: &'a mut [f64],
    pub(super) phi: &'a mut [f64],
    pub(super) vx: &'a mut [f64],
    pub(super) vz: &'a mut [f64],
    pub(super) omega: &'a mut [f64],
    pub(super) sdx: &'a mut [f64],
    pub(super) sdz: &'a mut [f64],
    pub(super) sdphi: &'a mut [f64],
    pub(super) motion: &'a mut [Motion],
    /// 1 for a free element, 0 for another (`elements::Motions`).
    pub(super) free: &'a [u8],
    pub(super) force: &'a [[f64; 3]],
    pub(super) mass: &'a [f64],
    pub(super) inertia: &'a [f64],
    pub(super) x_ref: &'a [f64],
    pub(super) z_ref: &'a [f64],
}

impl<'a> Block<'a> {
    /// Whether elements `l..l + 4` are all free: their four bytes in one load.
    #[inline(always)]
    pub(super) fn four_free(&self, l: usize) -> bool {
        let bytes: [u8; 4] = self.free[l..l + 4].try_into().expect("four bytes");
        u32::from_ne_bytes(bytes) == 0x0101_0101
    }

    /// Every slice cut to the block's length, so that a loop's indices below it need no checks.
    #[inline(always)]
    pub(super) fn cut(self) -> Block<'a> {
        let n = self.x.len();
        Block {
            x: &mut self.x[..n],
            z: &mut self.z[..n],
            phi: &mut self.phi[..n],
            vx: &mut self.vx[..n],
            vz: &mut self.vz[..n],
            omega: &mut self.omega[..n],
            sdx: &mut self.sdx[..n],
            sdz: &mut self.sdz[..n],
            sdphi: &mut self.sdphi[..n],
            motion: &mut self.motion[..n],
            free: &self.free[..n],
            force: &self.force[..n],
            mass: &self.mass[..n],
            inertia: &self.inertia[..n],
            x_ref: &self.x_ref[..n],
            z_ref: &self.z_ref[..n],
        }
    }
}
