//! The element pass: each element sums its pair slots in a fixed order (FX, FZ, M of 2.2.13),
//! adds its body forces and is advanced by the integrator (2.3). Elements are independent, so the
//! pass runs in parallel and gives the same bits for any thread count.

use rayon::prelude::*;

use super::element_block::Block;
#[cfg(target_arch = "x86_64")]
use super::element_lanes;
use super::element_shares::{StepConstants, free_shares};
use super::elements::{ElementSet, Motion};
use super::energy::{BLOCK, ElementEnergy};
use super::gather::{GatherList, PairSlot};
use super::integrators::advance;
use super::isa::Isa;
#[cfg(target_arch = "x86_64")]
use super::lanes::Avx;
use super::tasks::{MIN_ELEMENTS_PER_TASK, chunk_len};

impl ElementInputs<'_> {
    /// The constants an element's step reads (`element_shares`, `element_lanes`).
    #[inline(always)]
    fn constants(&self) -> StepConstants {
        StepConstants {
            dt: self.dt,
            global_damping: self.global_damping,
            gravity: self.gravity,
        }
    }
}

/// What the element pass reads besides the elements.
pub struct ElementInputs<'a> {
    /// The pair passes' slots: one per pair, [FX_i, FZ_i, M_i, M_j].
    pub pair_force: &'a [PairSlot],
    /// Which slots each element sums.
    pub gather: &'a GatherList,
    /// Positions at the last neighbour build.
    pub x_ref: &'a [f64],
    /// Positions at the last neighbour build.
    pub z_ref: &'a [f64],
    /// Time step, s.
    pub dt: f64,
    /// g, m/s^2 (used when GRAVITY).
    pub gravity: f64,
    /// eta, global viscous damping, 1/s (used when DAMPING).
    pub global_damping: f64,
    /// The instruction set of the inner loop (the same bits with any).
    pub isa: Isa,
    /// The threads the pass may split into (`tasks::PoolShare`; the same bits with any).
    pub threads: usize,
}

/// Sums, integrates, and returns the largest squared displacement since the last neighbour
/// build. `force` receives each element's pair resultant [FX, FZ, M] (the reactions, without
/// body forces). `ENERGY` true adds the elements' shares of the ledger into `sums`, one per
/// [`BLOCK`] of elements (see `energy.rs`).
///
/// Each task takes its elements a block at a time: first the block's sums (2.2.13) into `force`,
/// then the block's integration, which reads them back from the cache. Two short loops keep
/// their pointers in registers where one long loop spilled them.
pub fn element_pass<
    const PAPER: bool,
    const ROT: bool,
    const GRAVITY: bool,
    const DAMPING: bool,
    const ENERGY: bool,
>(
    input: &ElementInputs,
    elements: &mut ElementSet,
    force: &mut [[f64; 3]],
    sums: &mut [ElementEnergy],
) -> f64 {
    let ElementSet {
        x,
        z,
        phi,
        vx,
        vz,
        omega,
        step_dx,
        step_dz,
        step_dphi,
        radius: _,
        mass,
        inertia,
        division: _,
        motion,
    } = elements;
    let (motion, free) = motion.split_mut();
    let c = chunk_len(x.len(), MIN_ELEMENTS_PER_TASK, input.threads);
    #[cfg(target_arch = "x86_64")]
    let lanes = (input.isa == Isa::Avx2).then(Avx::detect).flatten();
    (
        (
            x.par_chunks_mut(c),
            z.par_chunks_mut(c),
            phi.par_chunks_mut(c),
        ),
        (
            vx.par_chunks_mut(c),
            vz.par_chunks_mut(c),
            omega.par_chunks_mut(c),
        ),
        step_dx.par_chunks_mut(c),
        step_dz.par_chunks_mut(c),
        step_dphi.par_chunks_mut(c),
        (motion.par_chunks_mut(c), free.par_chunks(c)),
        force.par_chunks_mut(c),
        sums.par_chunks_mut(c / BLOCK),
    )
        .into_par_iter()
        .enumerate()
        .map(
            |(
                chunk,
                ((xs, zs, phis), (vxs, vzs, omegas), sdx, sdz, sdphi, (motion, free), force, sums),
            )| {
                input.isa.run(
                    #[inline(always)]
                    || {
                        let first = chunk * c;
                        let n = xs.len();
                        let mut moved = 0.0f64;
                        for (b, start) in (0..n).step_by(BLOCK).enumerate() {
                            let r = start..n.min(start + BLOCK);
                            let at = first + r.start..first + r.end;
                            input.gather.sum_into(
                                at.start,
                                input.pair_force,
                                &mut force[r.clone()],
                            );
                            let block = Block {
                                x: &mut xs[r.clone()],
                                z: &mut zs[r.clone()],
                                phi: &mut phis[r.clone()],
                                vx: &mut vxs[r.clone()],
                                vz: &mut vzs[r.clone()],
                                omega: &mut omegas[r.clone()],
                                sdx: &mut sdx[r.clone()],
                                sdz: &mut sdz[r.clone()],
                                sdphi: &mut sdphi[r.clone()],
                                motion: &mut motion[r.clone()],
                                free: &free[r.clone()],
                                force: &force[r],
                                mass: &mass[at.clone()],
                                inertia: &inertia[at.clone()],
                                x_ref: &input.x_ref[at.clone()],
                                z_ref: &input.z_ref[at],
                            };
                            let (energy, m) = advance_block::<PAPER, ROT, GRAVITY, DAMPING, ENERGY>(
                                input,
                                block,
                                #[cfg(target_arch = "x86_64")]
                                lanes,
                            );
                            moved = moved.max(m);
                            if ENERGY {
                                sums[b] = energy;
                            }
                        }
                        moved
                    },
                )
            },
        )
        .reduce(|| 0.0, f64::max)
}

/// Integrates a block (2.3) from its pair resultants; returns the block's share of the ledger
/// and its largest squared displacement since the last neighbour build. With `lanes`, four
/// free elements at a time (`element_lanes.rs`: the same expressions, so the same bits, and the
/// ledger's shares added one element after another as here).
#[inline(always)]
fn advance_block<
    const PAPER: bool,
    const ROT: bool,
    const GRAVITY: bool,
    const DAMPING: bool,
    const ENERGY: bool,
>(
    input: &ElementInputs,
    b: Block,
    #[cfg(target_arch = "x86_64")] lanes: Option<Avx>,
) -> (ElementEnergy, f64) {
    let mut b = b.cut();
    let n = b.x.len();
    let mut acc = ElementEnergy::default();
    let mut moved = 0.0f64;
    let mut l = 0;
    #[cfg(target_arch = "x86_64")]
    if let Some(avx) = lanes {
        while l + 4 <= n {
            if b.four_free(l) {
                element_lanes::four::<PAPER, ROT, GRAVITY, DAMPING, ENERGY>(
                    avx,
                    input.constants(),
                    &mut b,
                    l,
                    &mut acc,
                    &mut moved,
                );
            } else {
                for l in l..l + 4 {
                    one::<PAPER, ROT, GRAVITY, DAMPING, ENERGY>(
                        input, &mut b, l, &mut acc, &mut moved,
                    );
                }
            }
            l += 4;
        }
    }
    for l in l..n {
        one::<PAPER, ROT, GRAVITY, DAMPING, ENERGY>(input, &mut b, l, &mut acc, &mut moved);
    }
    (acc, moved)
}

/// Element `l`'s step (2.3): its motion, the ledger's shares into `acc`, its squared
/// displacement since the last neighbour build into `moved`.
#[inline(always)]
fn one<
    const PAPER: bool,
    const ROT: bool,
    const GRAVITY: bool,
    const DAMPING: bool,
    const ENERGY: bool,
>(
    input: &ElementInputs,
    b: &mut Block,
    l: usize,
    acc: &mut ElementEnergy,
    moved: &mut f64,
) {
    let (dt, eta) = (input.dt, if DAMPING { input.global_damping } else { 0.0 });
    let Block {
        x,
        z,
        phi,
        vx,
        vz,
        omega,
        sdx,
        sdz,
        sdphi,
        motion,
        free: _,
        force,
        mass,
        inertia,
        x_ref,
        z_ref,
    } = b;
    let [mut fx, mut fz, moment] = force[l];
    // The ledger's view of the step before it is taken.
    let (vx_old, vz_old, omega_old) = (vx[l], vz[l], omega[l]);
    let (sdx_old, sdz_old, sdphi_old) = (sdx[l], sdz[l], sdphi[l]);
    match &mut motion[l] {
        Motion::Prescribed { vx: px, vz: pz } => {
            if ENERGY {
                // The support pushes the model with -F (the reaction F is the model's force
                // on it), over the trapezoidal displacement.
                acc.before.support_work += -0.5 * (fx * sdx_old + fz * sdz_old);
                acc.after.support_work += -0.5 * (fx * *px + fz * *pz) * dt;
            }
            vx[l] = *px;
            vz[l] = *pz;
            omega[l] = 0.0;
            sdx[l] = *px * dt;
            sdz[l] = *pz * dt;
            sdphi[l] = 0.0;
        }
        m @ (Motion::Free | Motion::Anchored(_)) => {
            let mut anchor_damping = None;
            if let Motion::Anchored(a) = m {
                let (ux, uz) = (x[l] - a.x, z[l] - a.z);
                let (cx, cz) = (a.damping * (vx[l] - a.vx), a.damping * (vz[l] - a.vz));
                fx -= a.stiffness * ux + cx;
                fz -= a.stiffness * uz + cz;
                if ENERGY {
                    acc.anchor_strain += 0.5 * a.stiffness * (ux * ux + uz * uz);
                    let w = -0.5 * a.stiffness * (ux * a.vx + uz * a.vz) * dt;
                    acc.before.anchor_work += w;
                    acc.after.anchor_work += w;
                    anchor_damping = Some((cx, cz, a.vx, a.vz));
                }
                a.x += a.vx * dt;
                a.z += a.vz * dt;
            }
            let m = mass[l];
            if GRAVITY {
                fz -= m * input.gravity; // (2.2.13b)
            }
            (vx[l], sdx[l]) = advance::<PAPER, DAMPING>(vx[l], fx / m, eta, dt);
            (vz[l], sdz[l]) = advance::<PAPER, DAMPING>(vz[l], fz / m, eta, dt);
            if ROT {
                let alpha = moment / inertia[l];
                (omega[l], sdphi[l]) = advance::<PAPER, DAMPING>(omega[l], alpha, eta, dt);
            }
            if ENERGY {
                let new = (vx[l], vz[l], omega[l], sdx[l], sdz[l], sdphi[l]);
                let old = (vx_old, vz_old, omega_old, sdx_old, sdz_old, sdphi_old);
                let body = (m, inertia[l], anchor_damping);
                free_shares::<f64, PAPER, ROT, GRAVITY, DAMPING>(
                    input.constants(),
                    |c| c,
                    body,
                    old,
                    new,
                )
                .add_to(acc);
            }
        }
    }
    // (2.3.5)
    x[l] += sdx[l];
    z[l] += sdz[l];
    if ROT {
        phi[l] += sdphi[l];
    }
    let (ux, uz) = (x[l] - x_ref[l], z[l] - z_ref[l]);
    *moved = moved.max(ux * ux + uz * uz);
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use crate::kernel::elements::Anchor;
    use crate::kernel::material::Material;

    /// 1,037 elements (a last block of 13, a last group of one), most free and some supports
    /// and anchored elements among them, some of them changed after they were added, with
    /// random state and pair slots.
    fn scene() -> (ElementSet, Vec<PairSlot>, GatherList) {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut r = move || {
            // splitmix64, to [-1, 1)
            seed = seed.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = seed;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        };
        let material = Material::paper_table_6_1();
        let mut e = ElementSet::default();
        for k in 0..1_037 {
            let motion = match k % 23 {
                5 => Motion::Prescribed { vx: r(), vz: r() },
                17 => Motion::Anchored(Anchor {
                    x: 10.0 * r(),
                    z: 10.0 * r(),
                    vx: r(),
                    vz: r(),
                    stiffness: 1e9,
                    damping: 1e5 * (1.0 + r()),
                }),
                _ => Motion::Free,
            };
            e.push(100.0 * r(), 50.0 * r(), 2.5 + r(), 0, &material, motion);
        }
        // changed after the push, as a stage changes its supports: free to prescribed and
        // back (the lanes read the motions' bytes, the scalar code the motions)
        for k in 0..e.len() {
            match k % 46 {
                11 => e.motion.set(k, Motion::Prescribed { vx: r(), vz: r() }),
                5 => e.motion.set(k, Motion::Free),
                _ => {}
            }
        }
        for k in 0..e.len() {
            (e.phi[k], e.vx[k], e.vz[k], e.omega[k]) = (r(), 10.0 * r(), 10.0 * r(), r());
            (e.step_dx[k], e.step_dz[k], e.step_dphi[k]) = (1e-3 * r(), 1e-3 * r(), 1e-4 * r());
        }
        let slots: Vec<PairSlot> = (0..1_500)
            .map(|_| [1e8 * r(), 1e8 * r(), 1e7 * r(), 1e7 * r()])
            .collect();
        let (mut offsets, mut entries) = (vec![0], Vec::new());
        for _ in 0..e.len() {
            for _ in 0..((r() + 1.0) * 3.5) as usize {
                // a slot of the 1,500 and a side
                let half = ((r() + 1.0) * 1_499.9) as u32;
                entries.push(4 * (half >> 1) + (half & 1));
            }
            offsets.push(entries.len() as u32);
        }
        (e, slots, GatherList::new(offsets, entries, 1_500))
    }

    type Outcome = (ElementSet, Vec<[f64; 3]>, Vec<ElementEnergy>, f64);

    fn pass<const PAPER: bool, const ROT: bool, const GRAVITY: bool, const DAMPING: bool>(
        isa: Isa,
        energy: bool,
    ) -> Outcome {
        let (mut e, slots, gather) = scene();
        let x_ref: Vec<f64> = e.x.iter().map(|x| x - 0.01).collect();
        let z_ref: Vec<f64> = e.z.iter().map(|z| z + 0.02).collect();
        let input = ElementInputs {
            pair_force: &slots,
            gather: &gather,
            x_ref: &x_ref,
            z_ref: &z_ref,
            dt: 1e-4,
            gravity: 9.81,
            global_damping: 3.0,
            isa,
            threads: 2,
        };
        let mut force = vec![[0.0; 3]; e.len()];
        let mut sums = vec![ElementEnergy::default(); e.len().div_ceil(BLOCK)];
        let moved = if energy {
            element_pass::<PAPER, ROT, GRAVITY, DAMPING, true>(
                &input, &mut e, &mut force, &mut sums,
            )
        } else {
            element_pass::<PAPER, ROT, GRAVITY, DAMPING, false>(
                &input, &mut e, &mut force, &mut sums,
            )
        };
        (e, force, sums, moved)
    }

    fn same(what: &str, a: &Outcome, b: &Outcome) {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let (ea, eb) = (&a.0, &b.0);
        for (name, p, q) in [
            ("x", &ea.x, &eb.x),
            ("z", &ea.z, &eb.z),
            ("phi", &ea.phi, &eb.phi),
            ("vx", &ea.vx, &eb.vx),
            ("vz", &ea.vz, &eb.vz),
            ("omega", &ea.omega, &eb.omega),
            ("step_dx", &ea.step_dx, &eb.step_dx),
            ("step_dz", &ea.step_dz, &eb.step_dz),
            ("step_dphi", &ea.step_dphi, &eb.step_dphi),
        ] {
            assert_eq!(bits(p), bits(q), "{what}: {name}");
        }
        assert_eq!(ea.motion, eb.motion, "{what}: anchors");
        assert_eq!(
            bits(&a.1.concat()),
            bits(&b.1.concat()),
            "{what}: resultants"
        );
        assert_eq!(format!("{:?}", a.2), format!("{:?}", b.2), "{what}: ledger");
        assert_eq!(a.3.to_bits(), b.3.to_bits(), "{what}: displacement");
    }

    #[test]
    fn four_free_elements_in_lanes_have_the_bits_of_one_at_a_time_in_every_variant() {
        if !Isa::Avx2.available() {
            return; // nothing to compare on a processor without AVX2
        }
        macro_rules! each {
            ($($p:literal $r:literal $g:literal $d:literal),*) => {$(
                for energy in [false, true] {
                    let what = format!("paper {} rot {} gravity {} damping {} energy {energy}",
                        $p, $r, $g, $d);
                    let one = pass::<$p, $r, $g, $d>(Isa::Baseline, energy);
                    let lanes = pass::<$p, $r, $g, $d>(Isa::Avx2, energy);
                    same(&what, &one, &lanes);
                    // the step did something to compare: every element moved
                    assert!(one.0.x.iter().zip(&scene().0.x).all(|(a, b)| a != b), "{what}");
                }
            )*};
        }
        each!(
            false false false false, false false false true, false false true false,
            false false true true, false true false false, false true false true,
            false true true false, false true true true, true false false false,
            true false false true, true false true false, true false true true,
            true true false false, true true false true, true true true false,
            true true true true
        );
    }
}
