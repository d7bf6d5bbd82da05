//! Four f64 lanes computed side by side in one AVX register, for the passes' inner loops:
//! [`F4`] holds one value of four pairs, [`M4`] one yes/no of each.
//!
//! Every operation is the IEEE operation of each lane on its own (`+`, `-`, `*`, `/`, `sqrt`,
//! the ordered comparisons), so a lane's result has the bits the same expression gives on one
//! f64. No operation fuses or reorders: code written on lanes gives each lane the bits the
//! scalar code gives, provided it writes the same expressions in the same order (a branch of
//! the scalar code becomes [`M4::select`] of both sides).
//!
//! Soundness: the instructions need AVX. A lane value can only be made through an [`Avx`],
//! and an [`Avx`] only where the processor has AVX2 ([`Avx::detect`]), so no operation on
//! lanes runs on a processor without it. The operations are `#[inline(always)]`: inside a loop
//! compiled for AVX2 (`isa.rs`) each is one instruction.

use std::arch::x86_64::*;

use super::packing::{BondRest, Kinematics};
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// Proof that this processor runs AVX2: what makes lane values.
#[derive(Clone, Copy, Debug)]
pub struct Avx(());

impl Avx {
    /// `Some` where the processor has AVX2.
    #[inline(always)]
    pub fn detect() -> Option<Avx> {
        std::arch::is_x86_feature_detected!("avx2").then_some(Avx(()))
    }

    /// Every lane `v`.
    #[inline(always)]
    pub fn splat(self, v: f64) -> F4 {
        // SAFETY (here and below): `self` exists only where the processor has AVX2.
        F4(unsafe { _mm256_set1_pd(v) })
    }

    /// Lane l is `f(l)`.
    #[inline(always)]
    pub fn lanes(self, mut f: impl FnMut(usize) -> f64) -> F4 {
        let (a, b, c, d) = (f(0), f(1), f(2), f(3));
        F4(unsafe { _mm256_set_pd(d, c, b, a) })
    }

    /// The f64 fields [x, z, dx, dz, r_dphi, radius, r_phi] of four kinematics records, each
    /// as lanes (lane l from record l): two 32-byte loads per record, of bytes 0..32 and 24..56
    /// (whole f64 fields both, asserted below), transposed, in place of 28 scalar loads and
    /// their inserts. The same values, so the same bits.
    #[inline(always)]
    pub fn kinematics(self, k: [&Kinematics; 4]) -> [F4; 7] {
        // SAFETY: each pointer comes from a reference to a whole record, and both loads lie
        // in its first 56 bytes, which are seven f64 fields (the asserts after this impl).
        let (head, tail) = unsafe {
            let at = k.map(|r| (r as *const Kinematics).cast::<f64>());
            (
                transpose(self, at.map(|p| _mm256_loadu_pd(p))),
                transpose(self, at.map(|p| _mm256_loadu_pd(p.add(3)))),
            )
        };
        let ([x, z, dx, dz], [_, r_dphi, radius, r_phi]) = (head, tail);
        [x, z, dx, dz, r_dphi, radius, r_phi]
    }

    /// The f64 fields [length, dx, dz, rotation] of four pore springs' rest data, as lanes: one
    /// 32-byte load per spring, of bytes 8..40 (whole f64 fields, asserted below), transposed.
    #[inline(always)]
    pub fn bond_rest(self, b: [&BondRest; 4]) -> [F4; 4] {
        // SAFETY: each pointer comes from a reference to a whole record, and the load lies in
        // its bytes 8..40, four f64 fields (the asserts after this impl).
        unsafe {
            let at = b.map(|r| (r as *const BondRest).cast::<u8>().add(8).cast::<f64>());
            transpose(self, at.map(|p| _mm256_loadu_pd(p)))
        }
    }

    /// Four kinematics records from four elements' arrays `[x, z, dx, dz, dphi, radius, phi]`
    /// and divisions (`kinematics_pass::pack_kinematics`, the same products, so the same bits): the
    /// columns transposed into the records' two 32-byte halves, eight stores in place of 32
    /// scalar ones. The four bytes after the division are written as zero.
    #[inline(always)]
    pub fn pack_kinematics(
        self,
        out: &mut [Kinematics; 4],
        f: [&[f64; 4]; 7],
        division: &[u32; 4],
    ) {
        let [x, z, dx, dz, dphi, radius, phi] = f;
        let (x, z, dx, dz) = (self.load(x), self.load(z), self.load(dx), self.load(dz));
        let (dphi, radius, phi) = (self.load(dphi), self.load(radius), self.load(phi));
        // SAFETY: the division load reads the 16 bytes of `division`; each record's stores
        // lie in its 64 bytes: seven f64 fields, the u32 division and its four bytes of
        // padding (the asserts after this impl).
        unsafe {
            let division = _mm256_castsi256_pd(_mm256_cvtepu32_epi64(_mm_loadu_si128(
                division.as_ptr().cast(),
            )));
            let head = transpose(self, [x.0, z.0, dx.0, dz.0]);
            let tail = transpose(
                self,
                [(radius * dphi).0, radius.0, (radius * phi).0, division],
            );
            for (l, record) in out.iter_mut().enumerate() {
                let at = (record as *mut Kinematics).cast::<f64>();
                _mm256_storeu_pd(at, head[l].0);
                _mm256_storeu_pd(at.add(4), tail[l].0);
            }
        }
    }

    /// Four fields of four pairs, `rows[f][l]`, as four records `[l][f]`: the transposition
    /// of [`Avx::bond_rest`]'s loads, for four 32-byte stores.
    #[inline(always)]
    pub fn by_pair(self, rows: [F4; 4]) -> [[f64; 4]; 4] {
        transpose(self, rows.map(|r| r.0)).map(F4::to_array)
    }

    /// Lane l is `v[l]`: one 32-byte load.
    #[inline(always)]
    pub fn load(self, v: &[f64; 4]) -> F4 {
        // SAFETY: the reference is to four f64, the 32 bytes the load reads.
        F4(unsafe { _mm256_loadu_pd(v.as_ptr()) })
    }

    /// Every lane `v`.
    #[inline(always)]
    pub fn mask(self, v: bool) -> M4 {
        let bits = if v { -1i64 } else { 0 };
        M4(unsafe { _mm256_castsi256_pd(_mm256_set1_epi64x(bits)) })
    }

    /// Lane l is `f(l)`.
    #[inline(always)]
    pub fn mask_of(self, mut f: impl FnMut(usize) -> bool) -> M4 {
        let mut bits = |l| if f(l) { -1i64 } else { 0 };
        let (a, b, c, d) = (bits(0), bits(1), bits(2), bits(3));
        M4(unsafe { _mm256_castsi256_pd(_mm256_set_epi64x(d, c, b, a)) })
    }
}

/// Rows [r_l0, r_l1, r_l2, r_l3] of four records to the four columns, lane l from row l.
#[inline(always)]
fn transpose(_: Avx, rows: [__m256d; 4]) -> [F4; 4] {
    // SAFETY: an `Avx` exists, so the processor has AVX.
    unsafe {
        let (a, b) = (
            _mm256_unpacklo_pd(rows[0], rows[1]),
            _mm256_unpacklo_pd(rows[2], rows[3]),
        );
        let (c, d) = (
            _mm256_unpackhi_pd(rows[0], rows[1]),
            _mm256_unpackhi_pd(rows[2], rows[3]),
        );
        [
            F4(_mm256_permute2f128_pd::<0x20>(a, b)),
            F4(_mm256_permute2f128_pd::<0x20>(c, d)),
            F4(_mm256_permute2f128_pd::<0x31>(a, b)),
            F4(_mm256_permute2f128_pd::<0x31>(c, d)),
        ]
    }
}

// The layouts `Avx::kinematics` and `Avx::bond_rest` read: f64 fields one after the other.
const _: () = {
    use std::mem::offset_of;
    assert!(offset_of!(Kinematics, x) == 0 && offset_of!(Kinematics, z) == 8);
    assert!(offset_of!(Kinematics, dx) == 16 && offset_of!(Kinematics, dz) == 24);
    assert!(offset_of!(Kinematics, r_dphi) == 32 && offset_of!(Kinematics, radius) == 40);
    assert!(offset_of!(Kinematics, r_phi) == 48 && size_of::<Kinematics>() >= 56);
    // and `Avx::pack_kinematics` writes: the division at 56, little-endian, in 64 bytes
    assert!(offset_of!(Kinematics, division) == 56 && size_of::<Kinematics>() == 64);
    assert!(cfg!(target_endian = "little"));
    assert!(offset_of!(BondRest, length) == 8 && offset_of!(BondRest, dx) == 16);
    assert!(offset_of!(BondRest, dz) == 24 && offset_of!(BondRest, rotation) == 32);
    assert!(size_of::<BondRest>() >= 40);
};

/// Four f64 lanes.
#[derive(Clone, Copy, Debug)]
pub struct F4(__m256d);

/// Four yes/no lanes (all bits set or none).
#[derive(Clone, Copy, Debug)]
pub struct M4(__m256d);

macro_rules! compare {
    ($(#[$doc:meta])* $name:ident, $predicate:ident) => {
        $(#[$doc])*
        #[inline(always)]
        pub fn $name(self, o: F4) -> M4 {
            M4(unsafe { _mm256_cmp_pd::<$predicate>(self.0, o.0) })
        }
    };
}

impl F4 {
    /// The four lanes.
    #[inline(always)]
    pub fn to_array(self) -> [f64; 4] {
        let mut out = [0.0; 4];
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
        out
    }

    /// Writes lane l to `out[l]`: one 32-byte store.
    #[inline(always)]
    pub fn store(self, out: &mut [f64; 4]) {
        // SAFETY: the reference is to four f64, the 32 bytes the store writes.
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
    }

    /// The square root of each lane.
    #[inline(always)]
    pub fn sqrt(self) -> F4 {
        F4(unsafe { _mm256_sqrt_pd(self.0) })
    }

    /// Each lane rounded toward zero (`f64::trunc`; for a lane in [0, 2^53), the `as` cast to
    /// an integer and back).
    #[inline(always)]
    pub fn trunc(self) -> F4 {
        F4(unsafe { _mm256_round_pd::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(self.0) })
    }

    /// |lane|.
    #[inline(always)]
    pub fn abs(self) -> F4 {
        F4(unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0) })
    }

    /// |lane| with the sign of `sign`'s lane (`f64::copysign`).
    #[inline(always)]
    pub fn copysign(self, sign: F4) -> F4 {
        unsafe {
            let s = _mm256_set1_pd(-0.0);
            F4(_mm256_or_pd(
                _mm256_andnot_pd(s, self.0),
                _mm256_and_pd(s, sign.0),
            ))
        }
    }

    compare!(
        /// lane < o (false where either is NaN).
        lt, _CMP_LT_OQ
    );
    compare!(
        /// lane <= o (false where either is NaN).
        le, _CMP_LE_OQ
    );
    compare!(
        /// lane > o (false where either is NaN).
        gt, _CMP_GT_OQ
    );
    compare!(
        /// lane >= o (false where either is NaN).
        ge, _CMP_GE_OQ
    );
    compare!(
        /// lane != o (true where either is NaN).
        ne, _CMP_NEQ_UQ
    );
}

impl M4 {
    /// Lane by lane, `yes` where this is true and `no` where it is false.
    #[inline(always)]
    pub fn select(self, yes: F4, no: F4) -> F4 {
        F4(unsafe { _mm256_blendv_pd(no.0, yes.0, self.0) })
    }

    /// Whether every lane is true.
    #[inline(always)]
    pub fn all(self) -> bool {
        unsafe { _mm256_movemask_pd(self.0) == 0b1111 }
    }

    /// Whether some lane is true.
    #[inline(always)]
    pub fn any(self) -> bool {
        unsafe { _mm256_movemask_pd(self.0) != 0 }
    }
}

macro_rules! lane_op {
    ($type:ident, $trait:ident, $method:ident, $intrinsic:ident) => {
        impl $trait for $type {
            type Output = $type;
            #[inline(always)]
            fn $method(self, o: $type) -> $type {
                $type(unsafe { $intrinsic(self.0, o.0) })
            }
        }
    };
}
lane_op!(F4, Add, add, _mm256_add_pd);
lane_op!(F4, Sub, sub, _mm256_sub_pd);
lane_op!(F4, Mul, mul, _mm256_mul_pd);
lane_op!(F4, Div, div, _mm256_div_pd);
lane_op!(M4, BitAnd, bitand, _mm256_and_pd);
lane_op!(M4, BitOr, bitor, _mm256_or_pd);

impl Neg for F4 {
    type Output = F4;
    #[inline(always)]
    fn neg(self) -> F4 {
        F4(unsafe { _mm256_xor_pd(_mm256_set1_pd(-0.0), self.0) })
    }
}

impl Not for M4 {
    type Output = M4;
    #[inline(always)]
    fn not(self) -> M4 {
        M4(unsafe { _mm256_xor_pd(_mm256_castsi256_pd(_mm256_set1_epi64x(-1)), self.0) })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_transposed_loads_put_each_records_fields_in_its_lane() {
        let Some(avx) = Avx::detect() else {
            return; // nothing to check on a processor without AVX2
        };
        let v = |l: usize, f: usize| (10 * l + f) as f64 + 0.5;
        let kin: Vec<Kinematics> = (0..4)
            .map(|l| Kinematics {
                x: v(l, 0),
                z: v(l, 1),
                dx: v(l, 2),
                dz: v(l, 3),
                r_dphi: v(l, 4),
                radius: v(l, 5),
                r_phi: v(l, 6),
                division: 7,
            })
            .collect();
        let got = avx.kinematics(std::array::from_fn(|l| &kin[l]));
        for (f, lanes) in got.iter().enumerate() {
            assert_eq!(
                lanes.to_array(),
                std::array::from_fn(|l| v(l, f)),
                "field {f}"
            );
        }
        let rest: Vec<BondRest> = (0..4)
            .map(|l| BondRest {
                i: 1,
                j: 2,
                length: v(l, 0),
                dx: v(l, 1),
                dz: v(l, 2),
                rotation: v(l, 3),
            })
            .collect();
        let got = avx.bond_rest(std::array::from_fn(|l| &rest[l]));
        for (f, lanes) in got.iter().enumerate() {
            assert_eq!(
                lanes.to_array(),
                std::array::from_fn(|l| v(l, f)),
                "rest field {f}"
            );
        }
    }

    #[test]
    fn each_lane_is_the_scalar_operation_and_select_picks_by_lane() {
        let Some(avx) = Avx::detect() else {
            return; // nothing to check on a processor without AVX2
        };
        let (x, y) = ([1.0, -2.5, 3.0e-300, f64::NAN], [3.0, 0.1, 7.0, 1.0]);
        let (a, b) = (avx.lanes(|l| x[l]), avx.lanes(|l| y[l]));
        // each lane of `lanes` has the bits of `scalar` on that lane's x and y
        let same_bits = |what: &str, lanes: F4, scalar: fn(f64, f64) -> f64| {
            let got = lanes.to_array();
            for l in 0..4 {
                let want = scalar(x[l], y[l]);
                assert_eq!(got[l].to_bits(), want.to_bits(), "{what}, lane {l}");
            }
        };
        same_bits("arithmetic", (a / b + a * b - b).sqrt(), |x, y| {
            (x / y + x * y - y).sqrt()
        });
        same_bits("trunc", (a * b).trunc(), |x, y| (x * y).trunc());
        same_bits("abs, copysign", (-a).abs().copysign(b), |x, y| {
            (-x).abs().copysign(y)
        });
        let lt = a.lt(b);
        assert_eq!(lt.select(a, b).to_array()[..3], [1.0, -2.5, 3.0e-300]);
        assert_eq!(lt.select(a, b).to_array()[3], 1.0, "NaN compares false");
        assert!(a.ne(b).select(a, b).to_array()[3].is_nan(), "NaN differs");
        assert!(
            !lt.all()
                && (lt | !lt).all()
                && (lt & avx.mask(true)).select(a, b).to_array()[0] == 1.0
        );
        assert!(!avx.mask(false).all());
        let odd = avx.mask_of(|l| l % 2 == 1);
        assert_eq!(odd.select(a, b).to_array()[..3], [3.0, -2.5, 7.0]);
        assert!(odd.any() && !odd.all() && !avx.mask(false).any());
        assert!(avx.mask_of(|l| l == 3).any() && !avx.mask_of(|_| false).any());
    }
}
