//! Free flight and rigid translation: motion that must create no force.

mod common;

use common::{Fcc, bits, material, max_diff, max_norm, numerics};
use nalgebra::Vector3;
use softdyn_cell::{Cell, VerletList};
use softdyn_contact::{ContactModel, FullModel, Modes, NormalModel, PairState, Scheme};
use softdyn_integrator::{CellDrive, ParticleScheme, Particles, System};

const SCHEMES: [ParticleScheme; 2] = [ParticleScheme::Verlet, ParticleScheme::Gear];

/// One particle alone in a periodic box with a Lees-Edwards offset (and no shear rate) flies
/// at constant velocity: after `n` steps it sits at `wrap(x0 + v n dt)` (rounding of the `n`
/// additions only), crosses faces (including the offset y face), and never feels a force.
fn single_particle<M: ContactModel>(model: M, scheme: ParticleScheme) {
    let mut cell = Cell::new(4.0, 4.5, 3.5, 1.4).unwrap();
    cell.set_offset(1.7).unwrap();
    let x0 = Vector3::new(0.3, 4.3, 3.2);
    let v = Vector3::new(1.3, 2.1, -0.7);
    let w = Vector3::new(0.5, -3.0, 2.0);
    let mut p = Particles::spheres(vec![x0], vec![0.5], 0.1);
    p.velocity[0] = v;
    p.spin[0] = w;
    let dt = 1e-3;
    let mut s = System::new(
        model,
        p,
        cell.clone(),
        CellDrive::fixed(),
        numerics(scheme, Scheme::Explicit, dt, 0.1),
    )
    .unwrap();
    let steps = 3000;
    let mut crossed_y = false;
    let mut last_y = s.particles.position[0].y;
    for n in 1..=steps {
        s.step().unwrap();
        let y = s.particles.position[0].y;
        crossed_y |= y < last_y;
        last_y = y;
        if n % 500 == 0 {
            let mut expected = x0 + v * (n as f64 * dt);
            cell.wrap_position(&mut expected).unwrap();
            let err = cell.min_image(&expected, &s.particles.position[0]).l.norm();
            // n additions of v dt to coordinates of size ~L: n * eps * L.
            assert!(
                err <= 1e-15 * 4.5 * n as f64,
                "{scheme:?} step {n}: off by {err}"
            );
            assert_eq!(
                bits(s.forces()),
                bits(&[Vector3::zeros()]),
                "force on a lone particle"
            );
            assert_eq!(
                bits(s.torques()),
                bits(&[Vector3::zeros()]),
                "torque on a lone particle"
            );
            assert_eq!(
                s.particles.velocity[0], v,
                "velocity changed in free flight"
            );
            assert_eq!(s.particles.spin[0], w, "spin changed in free flight");
            assert_eq!(s.observables().pairs, 0);
            // One particle: its velocity is the mean, the kinetic stress vanishes.
            assert_eq!(s.observables().sigma.norm(), 0.0);
        }
    }
    assert!(crossed_y, "the test must cross the Lees-Edwards face");
}

#[test]
fn lone_particle_flies_straight_through_the_periodic_faces() {
    let m = material(1e-3, 1e-2);
    for scheme in SCHEMES {
        single_particle(NormalModel::new(m).unwrap(), scheme);
        single_particle(FullModel::new(m, Modes::ALL).unwrap(), scheme);
    }
}

/// A whole interacting packing translated rigidly (every `v'` equal to `c`, fast enough to
/// cross the faces, the cell fixed with a Lees-Edwards offset) evolves exactly as the same
/// packing at rest seen from a moving frame: the pair forces, gaps and branch vectors match
/// the static run to rounding, and every particle is displaced by `c t` relative to it.
///
/// Tolerances: the two runs differ only by rounding (`x + c dt` is rounded at every step, and
/// so is `c + dv`). Positions of size `L` carry at most `4 eps L` per step, and the stiffest
/// spring `k <= E sqrt(d (cutoff + |delta|)) ~ 510` turns that into a force error at most
/// `k steps 4 eps L ~ 5e-10` after 400 steps. A spurious relative velocity of order `c`
/// would instead change a force by `k c dt ~ 0.1` in a single step.
fn translation<M: ContactModel>(model: M, scheme: ParticleScheme) {
    let spec = Fcc::dense(7);
    let (p, mut cell) = spec.build();
    // A Lees-Edwards offset the lattice is compatible with: one FCC cell length, half of Lx.
    cell.set_offset(spec.a_nn * std::f64::consts::SQRT_2)
        .unwrap();
    let dt = 0.2 * model.material().maxwell_time();
    let num = numerics(scheme, Scheme::Explicit, dt, 0.1);
    let c = Vector3::new(30.0, -45.0, 20.0);
    let mut moving_p = p.clone();
    for v in moving_p.velocity.iter_mut() {
        *v = c;
    }
    let mut rest = System::new(model, p, cell.clone(), CellDrive::fixed(), num).unwrap();
    let mut moving = System::new(model, moving_p, cell.clone(), CellDrive::fixed(), num).unwrap();
    assert!(rest.observables().pairs > 100, "the packing must interact");
    let steps = 400;
    rest.run(steps).unwrap();
    moving.run(steps).unwrap();
    let t = rest.time();
    // Displacement c t = (0.25, -0.38, 0.17) d: particles cross every face.
    let f_scale = max_norm(rest.forces());
    assert!(f_scale > 1e-4, "forces at rest must be sizeable: {f_scale}");
    let l_max = cell.lengths().max();
    let k_max = model.material().young * (1.0f64 * 0.26).sqrt();
    let f_tol = k_max * steps as f64 * 4.0 * f64::EPSILON * l_max;
    let df = max_diff(rest.forces(), moving.forces());
    assert!(
        df <= f_tol,
        "{scheme:?}: translation changed the forces by {df:e} (bound {f_tol:e}, scale {f_scale:e})"
    );
    let rp = rest.pairs();
    let mp = moving.pairs();
    assert_eq!(rp.len(), mp.len());
    for (a, b) in rp.iter().zip(&mp) {
        assert_eq!(a.id, b.id);
        let (ga, gb) = (a.state.gap(), b.state.gap());
        assert!((ga - gb).abs() <= 1e-12 * ga, "gap {ga} vs {gb}");
        let (i, j) = a.id.indices();
        let la = cell_branch(&rest, i, j);
        let lb = cell_branch(&moving, i, j);
        assert!((la - lb).norm() <= 1e-12, "branch {la} vs {lb}");
    }
    for i in 0..rest.particles.len() {
        let shifted = rest.particles.position[i] + c * t;
        let d = moving
            .cell()
            .min_image(&shifted, &moving.particles.position[i])
            .l
            .norm();
        assert!(
            d <= 1e-12,
            "particle {i} is off the translated position by {d}"
        );
        let dv = moving.particles.velocity[i] - c - rest.particles.velocity[i];
        assert!(
            dv.norm() <= 1e-9 * c.norm(),
            "velocity {i} off by {}",
            dv.norm()
        );
    }
    // Contact stress: each pair's f (x) l is off by at most f_tol |l|, |l| < 1.3.
    let (sa, sb) = (rest.observables().sigma, moving.observables().sigma);
    let s_tol = rp.len() as f64 * f_tol * 1.3 / cell.volume();
    assert!(
        (sa - sb).norm() <= s_tol,
        "stress {sa} vs {sb} (bound {s_tol:e})"
    );
}

fn cell_branch<M: ContactModel>(s: &System<M>, i: usize, j: usize) -> Vector3<f64> {
    s.cell()
        .min_image(&s.particles.position[i], &s.particles.position[j])
        .l
}

#[test]
fn rigid_translation_of_a_packing_creates_no_force() {
    let m = material(1e-3, 1e-2);
    for scheme in SCHEMES {
        translation(NormalModel::new(m).unwrap(), scheme);
        translation(FullModel::new(m, Modes::ALL).unwrap(), scheme);
    }
}

/// The exact version: a dilute packing whose pairs are all candidates (within cut-off + skin)
/// but none within the cut-off keeps exactly zero forces and exact velocities while it is
/// translated across the faces, in both schemes and models.
#[test]
fn translated_candidates_outside_the_cutoff_stay_exactly_force_free() {
    let m = material(1e-3, 1e-2);
    let mut spec = Fcc::small(3);
    spec.a_nn = 1.36; // gaps in [0.30, 0.42]: beyond the cut-off 0.25, within cut-off + skin
    spec.skin = 0.2;
    let (mut p, cell) = spec.build();
    let c = Vector3::new(3.0, 2.0, -1.0);
    for v in p.velocity.iter_mut() {
        *v = c;
    }
    for scheme in SCHEMES {
        let num = numerics(scheme, Scheme::Explicit, 1e-3, spec.skin);
        let list = VerletList::build(&cell, &p.position, &p.radius, num.neighbours).unwrap();
        assert_eq!(
            list.len(),
            6 * p.len(),
            "every nearest neighbour must be a candidate"
        );
        let mut s = System::new(
            NormalModel::new(m).unwrap(),
            p.clone(),
            cell.clone(),
            CellDrive::fixed(),
            num,
        )
        .unwrap();
        s.run(500).unwrap();
        assert_eq!(s.observables().pairs, 0);
        assert!(s.forces().iter().all(|f| *f == Vector3::zeros()));
        assert!(s.particles.velocity.iter().all(|v| *v == c));
        let mut f = System::new(
            FullModel::new(m, Modes::ALL).unwrap(),
            p.clone(),
            cell.clone(),
            CellDrive::fixed(),
            num,
        )
        .unwrap();
        f.run(500).unwrap();
        assert!(
            f.forces()
                .iter()
                .chain(f.torques())
                .all(|f| *f == Vector3::zeros())
        );
        assert_eq!(s.particles.position, f.particles.position);
    }
}
