//! The intact pore spring's shear law (`kernel::pore_law::shear_strain`): with the default,
//! conservative law its forces and moments are the exact gradient of the energy it books,
//! 1/2 k_pn (L - R)^2 + 1/2 k_ps s^2; dragged and turned through large angles and brought back
//! it returns the work put in; it conserves linear and angular momentum. The paper-literal law
//! does not, by a measured amount.

use edem_pipe::kernel::contact_law::PairGeometry;
use edem_pipe::kernel::energy::PairEnergy;
use edem_pipe::kernel::pore_law::{PoreConstants, pore_spring, shear_strain};
use edem_pipe::kernel::{PoreShear, PoreState};

/// A bond set between discs of radii 0.6 and 0.9 m at (0, 0) and (2, 0): L = 2 m, longer than
/// r_i + r_j = 1.5 m, so that the rotation term's lever L/(r_i + r_j) is tested too.
const RADII: (f64, f64) = (0.6, 0.9);
const REST: (f64, f64) = (2.0, 0.0);

fn constants(law: PoreShear) -> PoreConstants {
    PoreConstants {
        normal_stiffness: 3e8,
        shear_stiffness: 2e8,
        critical_strain: 10.0,
        cohesion: 1e30,
        friction: 0.5,
        shear_law: law,
        ..PoreConstants::default()
    }
}

/// A configuration: (x_i, z_i, phi_i, x_j, z_j, phi_j).
type Pose = [f64; 6];

/// The energy the law books and the resultants [FX_i, FZ_i, M_i, M_j] (the force on j is the
/// negated force on i).
fn respond(pose: &Pose, law: PoreShear) -> (f64, [f64; 4]) {
    let [xi, zi, phi_i, xj, zj, phi_j] = *pose;
    let (ri, rj) = RADII;
    let g = PairGeometry::new(xj - xi, zj - zi, 0.0, 0.0, 0.0);
    let rotation = ri * phi_i + rj * phi_j;
    let strain = shear_strain(&g, REST.0, REST.1, 2.0, rotation, ri + rj, law);
    let (mut state, mut history, mut energy) = (PoreState::Intact, 0.0, PairEnergy::default());
    let c = constants(law);
    let r = pore_spring::<false, true>(
        &g,
        2.0,
        &strain,
        &c,
        1.0,
        &mut state,
        &mut history,
        &mut energy,
        (0.0, 0.0),
    );
    assert_eq!(state, PoreState::Intact);
    (
        energy.pore_strain,
        g.resultants_split(r.normal, r.shear, r.moment_shear, ri, rj),
    )
}

/// The generalised force on each coordinate of the pose (x_i, z_i, phi_i, x_j, z_j, phi_j).
fn generalised(pose: &Pose, law: PoreShear) -> [f64; 6] {
    let (_, r) = respond(pose, law);
    [r[0], r[1], r[2], -r[0], -r[1], r[3]]
}

/// Poses of a bond stretched 3% and turned by up to 0.5 rad, the discs rotated differently.
fn poses() -> Vec<Pose> {
    let mut out = Vec::new();
    for k in 0..12 {
        let theta = -0.5 + k as f64 / 11.0;
        let r = 2.06 - 0.01 * k as f64;
        out.push([
            0.1 * k as f64,
            -0.05,
            0.2 - 0.03 * k as f64,
            0.1 * k as f64 + r * theta.cos(),
            -0.05 + r * theta.sin(),
            0.4 * theta + 0.01 * k as f64,
        ]);
    }
    out
}

#[test]
fn its_forces_and_moments_are_the_gradient_of_the_energy_it_books() {
    for pose in poses() {
        let force = generalised(&pose, PoreShear::Conservative);
        let scale = force.iter().map(|f| f.abs()).fold(0.0, f64::max);
        for q in 0..6 {
            let h = 1e-6;
            let (mut up, mut down) = (pose, pose);
            up[q] += h;
            down[q] -= h;
            let slope = (respond(&up, PoreShear::Conservative).0
                - respond(&down, PoreShear::Conservative).0)
                / (2.0 * h);
            assert!(
                (force[q] + slope).abs() <= 1e-6 * scale,
                "coordinate {q} of {pose:?}: force {} against -dE/dq {}",
                force[q],
                -slope
            );
        }
    }
}

#[test]
fn it_conserves_linear_and_angular_momentum() {
    for pose in poses() {
        let [xi, zi, _, xj, zj, _] = pose;
        let f = generalised(&pose, PoreShear::Conservative);
        let scale = f.iter().map(|v| v.abs()).fold(0.0, f64::max) * 3.0;
        assert_eq!(f[0], -f[3]);
        assert_eq!(f[1], -f[4]);
        // torque about the origin: x_i x F_i + x_j x F_j + M_i + M_j
        let torque = xi * f[1] - zi * f[0] + xj * f[4] - zj * f[3] + f[2] + f[5];
        assert!(
            torque.abs() <= 1e-12 * scale,
            "{pose:?}: net torque {torque:e} of {scale:e}"
        );
    }
    // the literal law puts a net torque on a turned bond
    let turned = poses()[0];
    let f = generalised(&turned, PoreShear::PaperLiteral);
    let [xi, zi, _, xj, zj, _] = turned;
    let torque = xi * f[1] - zi * f[0] + xj * f[4] - zj * f[3] + f[2] + f[5];
    assert!(torque.abs() > 1e3, "the literal law's net torque {torque}");
}

/// The work of the spring's forces along a closed path of poses through `steps` straight
/// pieces (midpoint rule on each), against the largest energy on the way.
fn loop_work(path: &[Pose], steps: usize, law: PoreShear) -> (f64, f64) {
    let (mut work, mut largest) = (0.0, 0.0f64);
    for leg in path.windows(2) {
        for k in 0..steps {
            let at = |t: f64| -> Pose {
                std::array::from_fn(|q| leg[0][q] + t * (leg[1][q] - leg[0][q]))
            };
            let (a, b) = (
                at(k as f64 / steps as f64),
                at((k + 1) as f64 / steps as f64),
            );
            let mid = at((k as f64 + 0.5) / steps as f64);
            let force = generalised(&mid, law);
            work += (0..6).map(|q| force[q] * (b[q] - a[q])).sum::<f64>();
            largest = largest.max(respond(&mid, law).0);
        }
    }
    (work, largest)
}

#[test]
fn dragged_and_turned_half_a_radian_and_brought_back_it_returns_the_work_put_in() {
    // j dragged out, swung 0.5 rad about i, both discs spun, then back by another way
    let start: Pose = [0.0, 0.0, 0.0, 2.0, 0.0, 0.0];
    let path = [
        start,
        [0.0, 0.0, 0.1, 2.05, 0.0, -0.2],
        [0.0, 0.0, 0.3, 2.05 * 0.5f64.cos(), 2.05 * 0.5f64.sin(), 0.5],
        [
            0.2,
            -0.1,
            0.1,
            0.2 + 1.98 * 0.3f64.cos(),
            -0.1 + 1.98 * 0.3f64.sin(),
            0.2,
        ],
        start,
    ];
    let (work, largest) = loop_work(&path, 20_000, PoreShear::Conservative);
    assert!(
        work.abs() <= 1e-9 * largest,
        "a closed path put in {work:e} J net, of {largest:e} J stored on the way"
    );
    // the literal law does work on the same loop: energy from nowhere (or into nowhere)
    let (literal, largest) = loop_work(&path, 20_000, PoreShear::PaperLiteral);
    assert!(
        literal.abs() > 1e-3 * largest,
        "the literal law's loop work {literal:e} of {largest:e}"
    );
}
