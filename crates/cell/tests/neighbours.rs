//! Verlet list on parry's BVH: exact agreement with brute force over all Lees-Edwards images,
//! the rebuild criterion, stale-list detection, and stable pair identities.

mod common;

use std::collections::HashMap;

use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use softdyn_cell::{
    Cell, CellError, NeighbourParams, PairId, VerletList, brute_force_pairs, match_pairs,
};

const CUTOFF: f64 = 0.25;
const SKIN: f64 = 0.1;
const REACH: f64 = 1.2 + CUTOFF + SKIN;

fn params() -> NeighbourParams {
    NeighbourParams::new(CUTOFF, SKIN).unwrap()
}

fn random_cell(rng: &mut Pcg64) -> Cell {
    // Sides from just above 2 reach (every pair near the single-image limit) to ~4 reach.
    let mut side = || {
        if rng.random_bool(0.25) {
            2.0 * REACH * (1.0 + 1e-9)
        } else {
            rng.random_range(2.0 * REACH + 1e-6..6.5)
        }
    };
    let (lx, h, lz) = (side(), side(), side());
    let mut cell = Cell::new(lx, h, lz, REACH).unwrap();
    cell.set_offset(common::awkward_offset(rng, lx)).unwrap();
    cell
}

#[test]
fn pair_set_equals_brute_force_over_all_images_exactly() {
    let mut rng = Pcg64::seed_from_u64(2024);
    let mut total = 0;
    let mut across_y = 0;
    for trial in 0..60 {
        let cell = random_cell(&mut rng);
        // Dense to dilute: up to ~phi 0.6 in the smallest boxes.
        let n = rng.random_range(2..=(0.9 * cell.volume()) as usize + 2);
        let radii = common::radii(&mut rng, n);
        let x = common::positions(&mut rng, &cell, n, 0.05);
        // Hand the list unwrapped copies (random lattice images): it must wrap them itself.
        let shifted: Vec<_> = x
            .iter()
            .map(|p| {
                let k = softdyn_cell::Image {
                    kx: rng.random_range(-2..=2),
                    ky: rng.random_range(-2..=2),
                    kz: rng.random_range(-2..=2),
                };
                p + cell.translation(k)
            })
            .collect();
        let list = VerletList::build(&cell, &shifted, &radii, params()).unwrap();
        let (expected, most) = common::all_images_pairs(&cell, &x, &radii, CUTOFF + SKIN);
        assert!(
            most <= 1,
            "trial {trial}: a pair has {most} images in reach"
        );
        assert_eq!(
            list.pairs(),
            expected.as_slice(),
            "trial {trial}: Lx {} H {} Lz {} s {} n {n}",
            cell.lx(),
            cell.h(),
            cell.lz(),
            cell.offset()
        );
        // Also the min-image brute force agrees (it is what the debug check uses).
        assert_eq!(
            brute_force_pairs(&cell, &x, &radii, CUTOFF + SKIN).unwrap(),
            expected
        );
        assert!(list.pairs().windows(2).all(|w| w[0] < w[1]));
        assert!(list.pairs().iter().all(|p| p.i < p.j));
        total += list.len();
        across_y += list
            .pairs()
            .iter()
            .filter(|p| cell.min_image(&x[p.i as usize], &x[p.j as usize]).image.ky != 0)
            .count();
        // Same input, same bits.
        let again = VerletList::build(&cell, &shifted, &radii, params()).unwrap();
        assert_eq!(again.pairs(), list.pairs());
    }
    // The test exercised the images it claims to.
    assert!(
        total > 5000 && across_y > 500,
        "{total} pairs, {across_y} across y"
    );
}

#[test]
fn pair_across_the_top_face_survives_the_crossing() {
    let mut cell = Cell::new(6.0, 5.0, 5.0, REACH).unwrap();
    cell.set_offset(2.5).unwrap();
    cell.set_rates(0.5, 0.0).unwrap();
    let radii = vec![0.5, 0.5, 0.5];
    // i just below the top face; j near the bottom, right under the image of i shifted by +s:
    // the image of j one cell up sits at x_j + s, y_j + H.
    let mut x = vec![
        Vector3::new(4.0, 4.95, 2.0),
        Vector3::new(4.0 - 2.5 + 0.1, 0.9, 2.0),
        Vector3::new(1.0, 2.5, 4.0),
    ];
    let list = VerletList::build(&cell, &x, &radii, params()).unwrap();
    assert_eq!(list.pairs(), &[PairId::new(0, 1)]);
    let l0 = cell.min_image(&x[0], &x[1]);
    assert_eq!(l0.image.ky, 1);
    assert!((l0.l - Vector3::new(0.1, 0.95, 0.0)).amax() < 1e-12);
    // Particle 0 drifts up through the top face and is wrapped to the bottom.
    let step = Vector3::new(0.004, 0.012, 0.0);
    for _ in 0..5 {
        x[0] += step;
        cell.wrap_position(&mut x[0]).unwrap();
    }
    assert!(
        x[0].y < 0.1,
        "particle 0 has re-entered at the bottom: {:?}",
        x[0]
    );
    assert!(
        (x[0].x - (4.0 + 5.0 * step.x - 2.5)).abs() < 1e-12,
        "shifted by -s in x"
    );
    let l1 = cell.min_image(&x[0], &x[1]);
    assert_eq!(l1.image.ky, 0, "now the pair is inside the box");
    assert!(
        (l1.l - (l0.l - 5.0 * step)).amax() < 1e-12,
        "branch is continuous"
    );
    assert!(!list.needs_rebuild(&cell, &x));
    list.verify_against_brute_force(&cell, &x, &radii).unwrap();
    let rebuilt = VerletList::build(&cell, &x, &radii, params()).unwrap();
    assert_eq!(rebuilt.pairs(), list.pairs());
    // And back down through the bottom face: re-enters at the top shifted by +s.
    for _ in 0..5 {
        x[0] -= step;
        cell.wrap_position(&mut x[0]).unwrap();
    }
    assert!(
        x[0].y > 4.9 && (x[0].x - 4.0).abs() < 1e-12,
        "back at {:?}",
        x[0]
    );
    let l2 = cell.min_image(&x[0], &x[1]);
    assert_eq!(l2.image.ky, 1);
    assert!(
        (l2.l - l0.l).amax() < 1e-12,
        "branch is back where it started"
    );
    assert!(!list.needs_rebuild(&cell, &x));
    list.verify_against_brute_force(&cell, &x, &radii).unwrap();
}

#[test]
fn empty_and_single_particle_lists() {
    let cell = Cell::new(5.0, 5.0, 5.0, REACH).unwrap();
    let list = VerletList::build(&cell, &[], &[], params()).unwrap();
    assert!(list.is_empty() && !list.needs_rebuild(&cell, &[]));
    // One particle in a corner: its own images are out of reach (box > 2 reach).
    let x = [Vector3::new(0.0, 0.0, 0.0)];
    let list = VerletList::build(&cell, &x, &[0.6], params()).unwrap();
    assert!(list.is_empty());
    list.verify_against_brute_force(&cell, &x, &[0.6]).unwrap();
    // Two particles touching through the corner of the box (all three axes wrapped).
    let x = [Vector3::new(0.1, 0.1, 0.1), Vector3::new(4.8, 4.8, 4.8)];
    let list = VerletList::build(&cell, &x, &[0.5, 0.5], params()).unwrap();
    assert_eq!(list.pairs(), &[PairId::new(0, 1)]);
}

/// Random packings, random small moves and cell deformations: whenever the O(N) criterion
/// says the list is still valid, the O(N^2) brute force must agree; pairs just outside the
/// list are pushed towards each other by as much as the criterion allows.
#[test]
fn rebuild_criterion_is_safe_under_adversarial_moves_and_deformation() {
    let mut rng = Pcg64::seed_from_u64(77);
    let mut kept = 0;
    let mut rebuilt = 0;
    let mut tightest = f64::INFINITY;
    for _trial in 0..80 {
        let mut cell = random_cell(&mut rng);
        let n = rng.random_range(20..=(0.8 * cell.volume()) as usize + 20);
        let radii = common::radii(&mut rng, n);
        let mut x = common::positions(&mut rng, &cell, n, 0.05);
        let list = VerletList::build(&cell, &x, &radii, params()).unwrap();
        // Deform the cell a little (shear and height), particles following it.
        let mut h_dot: f64 = rng.random_range(-0.5..0.5);
        if cell.h() * 0.98 <= 2.0 * REACH {
            h_dot = h_dot.abs();
        }
        cell.set_rates(rng.random_range(-1.0..1.0), h_dot).unwrap();
        let dt = rng.random_range(0.0..0.04);
        let def = cell.deform(dt).unwrap();
        def.apply_to_positions(&mut x);
        // Close pairs just outside the list, each particle by up to 0.6 skin.
        for _ in 0..(n / 2) {
            let i = rng.random_range(0..n);
            let j = rng.random_range(0..n);
            if i == j || list.pairs().binary_search(&PairId::new(i, j)).is_ok() {
                continue;
            }
            let l = cell.min_image(&x[i], &x[j]).l;
            if l.norm() > radii[i] + radii[j] + CUTOFF + 2.0 * SKIN {
                continue;
            }
            let push = l.normalize() * rng.random_range(0.0..0.6 * SKIN);
            x[i] += push;
            x[j] -= push;
        }
        for p in x.iter_mut() {
            cell.wrap_position(p).unwrap();
        }
        if list.needs_rebuild(&cell, &x) {
            rebuilt += 1;
        } else {
            kept += 1;
            tightest = tightest.min(list.displacement_budget(&cell, &x));
            list.verify_against_brute_force(&cell, &x, &radii)
                .unwrap_or_else(|e| panic!("criterion kept a stale list: {e}"));
        }
    }
    assert!(kept > 10 && rebuilt > 10, "kept {kept}, rebuilt {rebuilt}");
    eprintln!("kept {kept}, rebuilt {rebuilt}, tightest budget {tightest}");
    // Some kept lists were used right at the edge of the criterion.
    assert!(tightest < 0.1 * SKIN, "closest kept budget {tightest}");
}

#[test]
fn stale_list_is_caught_by_the_brute_force_check() {
    let cell = Cell::new(8.0, 8.0, 8.0, REACH).unwrap();
    let radii = vec![0.5; 3];
    let mut x = vec![
        Vector3::new(1.0, 4.0, 4.0),
        Vector3::new(2.0 + CUTOFF + SKIN + 0.02, 4.0, 4.0),
        Vector3::new(6.0, 6.0, 6.0),
    ];
    let list = VerletList::build(&cell, &x, &radii, params()).unwrap();
    assert!(list.is_empty());
    // Each moves by 0.9 skin towards the other: the pair is now within the cut-off.
    x[0].x += 0.9 * SKIN;
    x[1].x -= 0.9 * SKIN;
    assert!(list.needs_rebuild(&cell, &x));
    let err = list
        .verify_against_brute_force(&cell, &x, &radii)
        .unwrap_err();
    assert!(
        matches!(err, CellError::StaleList { i: 0, j: 1, .. }),
        "{err:?}"
    );
    assert!(err.to_string().contains("pair (0, 1)"), "{err}");
}

/// Pure shear, no particle motion relative to the flow: the criterion must ask for a rebuild
/// before a pair on the compressional diagonal enters the cut-off, and the brute force must
/// catch the list if it is kept anyway.
#[test]
fn shear_alone_invalidates_the_list_before_any_pair_is_missed() {
    let mut cell = Cell::new(10.0, 10.0, 10.0, REACH).unwrap();
    let radii = vec![0.5, 0.5];
    // Along (1, -1, 0): shear x' = x + gamma y compresses this direction.
    let dist = 1.0 + CUTOFF + SKIN + 0.02;
    let dir = Vector3::new(1.0, -1.0, 0.0).normalize();
    let mut x = vec![
        Vector3::new(5.0, 5.0, 5.0),
        Vector3::new(5.0, 5.0, 5.0) + dir * dist,
    ];
    let list = VerletList::build(&cell, &x, &radii, params()).unwrap();
    assert!(list.is_empty());
    cell.set_rates(1.0, 0.0).unwrap();
    let mut first_flag = None;
    let mut first_miss = None;
    for step in 0..2000 {
        let def = cell.deform(1e-4).unwrap();
        def.apply_to_positions(&mut x);
        if first_flag.is_none() && list.needs_rebuild(&cell, &x) {
            first_flag = Some(step);
        }
        if first_miss.is_none() && list.verify_against_brute_force(&cell, &x, &radii).is_err() {
            first_miss = Some(step);
        }
    }
    let (flag, miss) = (
        first_flag.unwrap(),
        first_miss.expect("pair must enter the cut-off"),
    );
    assert!(
        flag < miss,
        "criterion at step {flag}, first missed pair at step {miss}"
    );
}

#[test]
fn match_pairs_carries_every_surviving_pair_once() {
    let mut rng = Pcg64::seed_from_u64(9);
    let cell = Cell::new(6.0, 6.0, 6.0, REACH).unwrap();
    let n = 150;
    let radii = common::radii(&mut rng, n);
    let mut x = common::positions(&mut rng, &cell, n, 0.05);
    let old = VerletList::build(&cell, &x, &radii, params()).unwrap();
    for p in x.iter_mut() {
        *p += Vector3::new(
            rng.random_range(-0.2..0.2),
            rng.random_range(-0.2..0.2),
            rng.random_range(-0.2..0.2),
        );
        cell.wrap_position(p).unwrap();
    }
    let new = VerletList::build(&cell, &x, &radii, params()).unwrap();
    let map = match_pairs(old.pairs(), new.pairs());
    let index: HashMap<PairId, usize> = old
        .pairs()
        .iter()
        .enumerate()
        .map(|(k, p)| (*p, k))
        .collect();
    assert_eq!(map.len(), new.len());
    let mut seen = vec![false; old.len()];
    let (mut carried, mut fresh) = (0, 0);
    for (p, m) in new.pairs().iter().zip(&map) {
        assert_eq!(*m, index.get(p).copied(), "pair {p:?}");
        if let Some(k) = *m {
            assert!(!seen[k], "old pair {k} carried twice");
            seen[k] = true;
            carried += 1;
        } else {
            fresh += 1;
        }
    }
    assert!(
        carried > 100 && fresh > 10,
        "carried {carried}, fresh {fresh}"
    );
}

#[test]
fn bad_inputs_are_refused_with_clear_errors() {
    let cell = Cell::new(5.0, 5.0, 5.0, REACH).unwrap();
    let x = vec![Vector3::new(1.0, 1.0, 1.0), Vector3::new(2.0, 2.0, 2.0)];
    let err = VerletList::build(&cell, &x, &[0.5], params()).unwrap_err();
    assert!(matches!(
        err,
        CellError::LengthMismatch {
            positions: 2,
            radii: 1
        }
    ));
    let err = VerletList::build(&cell, &x, &[0.5, -0.1], params()).unwrap_err();
    assert!(
        err.to_string().contains("particle 1 has radius -0.1"),
        "{err}"
    );
    // Largest diameter 1.4 + 0.25 + 0.1 exceeds the cell's reach of 1.55.
    let err = VerletList::build(&cell, &x, &[0.7, 0.5], params()).unwrap_err();
    assert!(matches!(err, CellError::ReachExceedsCell { .. }), "{err:?}");
    let bad = vec![Vector3::new(1.0, f64::NAN, 1.0), x[1]];
    assert!(matches!(
        VerletList::build(&cell, &bad, &[0.5, 0.5], params()),
        Err(CellError::BadPosition { index: Some(0), .. })
    ));
    assert!(NeighbourParams::new(0.25, 0.0).is_err());
    let literal = NeighbourParams {
        cutoff: 0.25,
        skin: -0.1,
    };
    assert!(matches!(
        VerletList::build(&cell, &x, &[0.5, 0.5], literal),
        Err(CellError::NotPositive { what: "skin", .. })
    ));
    assert!(NeighbourParams::new(-0.1, 0.1).is_err());
    let list = VerletList::build(&cell, &x, &[0.5, 0.5], params()).unwrap();
    assert!(
        list.needs_rebuild(&cell, &x[..1]),
        "a different count must force a rebuild"
    );
    assert!(matches!(
        list.verify_against_brute_force(&cell, &x[..1], &[0.5]),
        Err(CellError::ListSizeMismatch { list: 2, given: 1 })
    ));
    assert!(list.needs_rebuild(&cell, &bad));
}
