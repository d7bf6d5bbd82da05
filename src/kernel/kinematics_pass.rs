//! The packing pass: at the start of every step, the element arrays packed into one
//! [`Kinematics`] record per element, the record the pair passes read. Where the processor has
//! AVX2 four elements at a time: their columns transposed into four records
//! (`lanes::Avx::pack_kinematics`), the same products, so the same bits.

use rayon::prelude::*;

use super::elements::ElementSet;
use super::isa::Isa;
#[cfg(target_arch = "x86_64")]
use super::lanes::Avx;
use super::packing::Kinematics;
use super::tasks::{MIN_ELEMENTS_PER_TASK, chunk_len};

/// Packs the element arrays into `out` (see [`Kinematics`]), the loop compiled for `isa`, split
/// into tasks as the element pass is ([`chunk_len`]).
pub fn pack_kinematics(e: &ElementSet, out: &mut Vec<Kinematics>, isa: Isa, threads: usize) {
    out.resize(e.len(), Kinematics::default());
    let c = chunk_len(e.len(), MIN_ELEMENTS_PER_TASK, threads);
    // four elements at a time where the processor has AVX2
    #[cfg(target_arch = "x86_64")]
    let lanes = (isa == Isa::Avx2).then(Avx::detect).flatten();
    out.par_chunks_mut(c).enumerate().for_each(|(chunk, out)| {
        isa.run(
            #[inline(always)]
            || {
                let (first, n) = (chunk * c, out.len());
                let range = first..first + n;
                let (x, z, dx, dz) = (
                    &e.x[range.clone()],
                    &e.z[range.clone()],
                    &e.step_dx[range.clone()],
                    &e.step_dz[range.clone()],
                );
                let (dphi, radius, phi, division) = (
                    &e.step_dphi[range.clone()],
                    &e.radius[range.clone()],
                    &e.phi[range.clone()],
                    &e.division[range],
                );
                let mut start = 0;
                #[cfg(target_arch = "x86_64")]
                if let Some(avx) = lanes {
                    for (g, k) in out.chunks_exact_mut(4).enumerate() {
                        let l = 4 * g;
                        let columns = [
                            four(x, l),
                            four(z, l),
                            four(dx, l),
                            four(dz, l),
                            four(dphi, l),
                            four(radius, l),
                            four(phi, l),
                        ];
                        avx.pack_kinematics(
                            k.try_into().expect("four records"),
                            columns,
                            division[l..l + 4].try_into().expect("four divisions"),
                        );
                    }
                    start = n - n % 4;
                }
                for (l, k) in out.iter_mut().enumerate().skip(start) {
                    *k = Kinematics {
                        x: x[l],
                        z: z[l],
                        dx: dx[l],
                        dz: dz[l],
                        r_dphi: radius[l] * dphi[l],
                        radius: radius[l],
                        r_phi: radius[l] * phi[l],
                        division: division[l],
                    };
                }
            },
        )
    });
}

/// Values `l..l + 4` of `v`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn four(v: &[f64], l: usize) -> &[f64; 4] {
    v[l..l + 4].try_into().expect("four values")
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use crate::kernel::elements::Motion;
    use crate::kernel::material::Material;

    /// 1,031 elements (a task's last group of three), two divisions, every array of the
    /// record different: the records packed four at a time are those packed one at a time,
    /// field by field, on one task and on two.
    #[test]
    fn four_elements_at_a_time_pack_the_records_one_at_a_time_packs() {
        if !Isa::Avx2.available() {
            return; // nothing to compare on a processor without AVX2
        }
        let material = Material::paper_table_6_1();
        let mut e = ElementSet::default();
        let f = |k: usize, a: f64| ((k as f64 + a) * 0.618_033_988_75).fract() - 0.5;
        for k in 0..1_031 {
            e.push(
                100.0 * f(k, 0.1),
                50.0 * f(k, 0.2),
                2.5 + f(k, 0.3),
                (k % 2) as u32,
                &material,
                Motion::Free,
            );
            (e.phi[k], e.step_dx[k]) = (f(k, 0.4), 1e-3 * f(k, 0.5));
            (e.step_dz[k], e.step_dphi[k]) = (1e-3 * f(k, 0.6), 1e-4 * f(k, 0.7));
        }
        let mut one = Vec::new();
        pack_kinematics(&e, &mut one, Isa::Baseline, 1);
        assert_eq!(one[7].division, 1);
        assert_eq!(one[7].r_phi, e.radius[7] * e.phi[7]);
        for threads in [1, 2] {
            let mut four = Vec::new();
            pack_kinematics(&e, &mut four, Isa::Avx2, threads);
            for (k, (a, b)) in one.iter().zip(&four).enumerate() {
                let bits = |r: &Kinematics| {
                    [r.x, r.z, r.dx, r.dz, r.r_dphi, r.radius, r.r_phi].map(f64::to_bits)
                };
                assert_eq!(bits(a), bits(b), "element {k}, {threads} thread(s)");
                assert_eq!(a.division, b.division, "element {k}, {threads} thread(s)");
            }
        }
    }
}
