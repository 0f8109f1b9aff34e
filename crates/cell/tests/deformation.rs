//! Homogeneous deformation of the cell: affine maps, lattice consistency, both velocity
//! conventions, and the precision of the offset and strain over a strain of 1000.

mod common;

use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use softdyn_cell::{Cell, CellError, Image, Side};

const REACH: f64 = 1.55;

/// `x` as `(m, e)` with `x = m 2^e` exactly (x > 0, finite).
fn dyadic(x: f64) -> (i128, i32) {
    let bits = x.to_bits();
    let exp = ((bits >> 52) & 0x7ff) as i32;
    let frac = (bits & ((1u64 << 52) - 1)) as i128;
    assert!(exp > 0 && x > 0.0);
    (frac | (1i128 << 52), exp - 1075)
}

/// `n * inc mod period`, computed exactly in integers and rounded once to f64.
fn exact_mod(n: i128, inc: f64, period: f64) -> f64 {
    let (mi, ei) = dyadic(inc);
    let (mp, ep) = dyadic(period);
    let e = ei.min(ep);
    let a = mi << (ei - e);
    let b = mp << (ep - e);
    let r = (n * a).rem_euclid(b);
    r as f64 * 2f64.powi(e)
}

#[test]
fn offset_and_strain_stay_exact_to_an_ulp_over_a_strain_of_1000() {
    // Non-dyadic sizes and rates: every step's increment has a rounding error.
    let mut cell = Cell::new(7.3, 5.1, 6.2, REACH).unwrap();
    let (gd, dt) = (0.37, 2.7027027e-3); // gamma_dot dt ~ 1e-3: 1e6 steps to gamma = 1000
    cell.set_rates(gd, 0.0).unwrap();
    let steps: i128 = 1_000_000;
    for _ in 0..steps {
        cell.deform(dt).unwrap();
    }
    // The cell adds fl(fl(gamma_dot H) dt) to s and fl(gamma_dot dt) to gamma each step.
    let ds = gd * cell.h() * dt;
    let s_exact = exact_mod(steps, ds, cell.lx());
    let (mg, eg) = dyadic(gd * dt);
    let gamma_exact = (steps * mg) as f64 * 2f64.powi(eg); // exact product, one rounding
    assert!((cell.strain() - 1000.0).abs() < 1e-3);
    let ulp_s = f64::EPSILON * cell.lx();
    assert!(
        (cell.offset() - s_exact).abs() <= 2.0 * ulp_s,
        "s = {} vs exact {} (error {:e}, ulp {:e})",
        cell.offset(),
        s_exact,
        cell.offset() - s_exact,
        ulp_s
    );
    assert!(
        (cell.strain() - gamma_exact).abs() <= 2.0 * f64::EPSILON * 1000.0,
        "gamma = {} vs exact {}",
        cell.strain(),
        gamma_exact
    );
    // A plain running sum of the same increments is measurably worse: the test can fail.
    let mut naive = 0.0_f64;
    for _ in 0..steps {
        naive = (naive + ds) % cell.lx();
    }
    assert!((naive - s_exact).abs() > 8.0 * ulp_s);
}

#[test]
fn deformation_maps_branches_affinely_and_the_old_lattice_onto_the_new() {
    let mut rng = Pcg64::seed_from_u64(11);
    for trial in 0..200 {
        let mut cell = Cell::new(
            rng.random_range(3.2..8.0),
            rng.random_range(3.5..8.0),
            rng.random_range(3.2..8.0),
            REACH,
        )
        .unwrap();
        cell.set_offset(common::awkward_offset(&mut rng, cell.lx()))
            .unwrap();
        cell.set_rates(rng.random_range(-3.0..3.0), rng.random_range(-2.0..2.0))
            .unwrap();
        let before = cell.clone();
        let dt = rng.random_range(0.0..0.02);
        let def = cell.deform(dt).unwrap();
        // The new cell: s' = s + gamma_dot H dt, H' = H + H_dot dt, gamma' = gamma + gamma_dot dt.
        assert!((cell.h() - (before.h() + before.h_dot() * dt)).abs() < 1e-14);
        let ds = (cell.offset() - before.offset() - before.gamma_dot() * before.h() * dt)
            .rem_euclid(cell.lx());
        assert!(
            ds.min(cell.lx() - ds) < 1e-12,
            "trial {trial}: offset moved wrongly"
        );
        assert!((cell.strain() - before.gamma_dot() * dt).abs() < 1e-15);
        let f = def.linear_map();
        // Points following the flow: X' = F X.
        let mut xs: Vec<_> = (0..20)
            .map(|_| {
                Vector3::new(
                    rng.random_range(0.0..before.lx()),
                    rng.random_range(0.0..before.h()),
                    rng.random_range(0.0..before.lz()),
                )
            })
            .collect();
        let old = xs.clone();
        def.apply_to_positions(&mut xs);
        for (x0, x1) in old.iter().zip(&xs) {
            // The map is the u_hom(X) dt of the old cell.
            let u = before.streaming_velocity(x0) * dt;
            assert!((x1 - x0 - u).amax() < 1e-13);
            // y stays in the new box, [0, H').
            assert!(x1.y >= 0.0 && x1.y < cell.h() + 1e-13);
            // A lattice image of the point maps to a lattice image of the image.
            let k = Image {
                kx: rng.random_range(-2..=2),
                ky: rng.random_range(-2..=2),
                kz: rng.random_range(-2..=2),
            };
            let mut a = def.apply_to_position(&(x0 + before.translation(k)));
            let mut b = *x1;
            cell.wrap_position(&mut a).unwrap();
            cell.wrap_position(&mut b).unwrap();
            let gap = cell.min_image(&a, &b).l.amax();
            assert!(gap < 1e-12, "trial {trial}: image of {x0:?} off by {gap}");
        }
        // Branches of nearby pairs map as l' = F l (same nearest image before and after).
        for i in 0..xs.len() {
            for j in 0..xs.len() {
                let l0 = before.min_image(&old[i], &old[j]).l;
                if l0.norm() > 1.5 {
                    continue;
                }
                let l1 = cell.min_image(&xs[i], &xs[j]).l;
                assert!(
                    (l1 - f * l0).amax() < 1e-12,
                    "l' = {l1:?}, F l = {:?}",
                    f * l0
                );
            }
        }
    }
}

#[test]
fn absolute_velocities_carried_by_the_deformation_keep_their_peculiar_part() {
    let mut rng = Pcg64::seed_from_u64(5);
    let mut cell = Cell::new(6.0, 7.0, 5.0, REACH).unwrap();
    cell.set_rates(0.8, -0.3).unwrap();
    for _ in 0..100 {
        let before = cell.clone();
        let def = cell.deform(0.01).unwrap();
        let mut x = Vector3::new(
            rng.random_range(0.0..6.0),
            rng.random_range(0.0..before.h()),
            rng.random_range(0.0..5.0),
        );
        let vp = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let mut v = before.absolute_velocity(&x, &vp);
        def.apply_to_position_and_velocity(&mut x, &mut v);
        assert!((cell.peculiar_velocity(&x, &v) - vp).amax() < 1e-14);
    }
    // Changing the rates with rebasing keeps peculiar velocities as well.
    let xs = vec![Vector3::new(1.0, 2.0, 3.0), Vector3::new(4.0, 6.5, 0.5)];
    let vp = vec![Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.0, 0.4, -0.1)];
    let mut vs: Vec<_> = xs
        .iter()
        .zip(&vp)
        .map(|(x, v)| cell.absolute_velocity(x, v))
        .collect();
    cell.set_rates_rebasing(-1.5, 0.2, &xs, &mut vs).unwrap();
    for ((x, v), p) in xs.iter().zip(&vs).zip(&vp) {
        assert!((cell.peculiar_velocity(x, v) - p).amax() < 1e-15);
    }
}

/// The same motion (constant peculiar velocities in steady shear) stored both ways:
/// peculiar: X = F X + v' dt, wrap_position; absolute: X += V dt, V_x += gamma_dot V_y dt (the
/// caller's dynamics for constant v'), wrap_position_and_velocity. Particles cross every face
/// many times; positions and velocities must agree throughout.
#[test]
fn peculiar_and_absolute_conventions_agree_across_many_face_crossings() {
    let mut rng = Pcg64::seed_from_u64(3);
    let mut cell = Cell::new(5.0, 4.0, 4.5, REACH).unwrap();
    cell.set_offset(1.3).unwrap();
    cell.set_rates(0.7, 0.0).unwrap();
    let n = 40;
    let vp: Vec<Vector3<f64>> = (0..n)
        .map(|_| {
            Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            )
        })
        .collect();
    let mut xp = common::positions(&mut rng, &cell, n, 0.01);
    let mut xa = xp.clone();
    let mut va: Vec<_> = xa
        .iter()
        .zip(&vp)
        .map(|(x, v)| cell.absolute_velocity(x, v))
        .collect();
    let dt = 0.01;
    let mut crossings = 0;
    for _ in 0..3000 {
        let def = cell.deform(dt).unwrap();
        for i in 0..n {
            xp[i] = def.apply_to_position(&xp[i]) + vp[i] * dt;
            cell.wrap_position(&mut xp[i]).unwrap();
            xa[i] += va[i] * dt;
            va[i].x += cell.gamma_dot() * va[i].y * dt;
            let k = cell
                .wrap_position_and_velocity(&mut xa[i], &mut va[i])
                .unwrap();
            crossings += k.ky.unsigned_abs();
        }
    }
    assert!(crossings > 100, "only {crossings} crossings of the y faces");
    for i in 0..n {
        let gap = cell.min_image(&xp[i], &xa[i]).l.amax();
        assert!(gap < 1e-9, "particle {i}: positions differ by {gap}");
        let dv = (cell.peculiar_velocity(&xa[i], &va[i]) - vp[i]).amax();
        assert!(dv < 1e-9, "particle {i}: peculiar velocity off by {dv}");
    }
}

#[test]
fn deform_refuses_to_shrink_the_height_below_twice_the_reach() {
    let mut cell = Cell::new(5.0, 3.2, 5.0, REACH).unwrap();
    cell.set_rates(0.1, -1.0).unwrap();
    let before = cell.clone();
    let err = cell.deform(0.2).unwrap_err();
    assert!(matches!(err, CellError::BoxTooSmall { side: Side::Y, .. }));
    assert!(err.to_string().contains("H (gradient, y)"), "{err}");
    assert_eq!(cell, before, "a refused step must leave the cell unchanged");
    assert!(cell.deform(f64::NAN).is_err());
    assert!(cell.deform(0.01).is_ok());
}
