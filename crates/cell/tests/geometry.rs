//! Geometry of the Lees-Edwards cell: wrapping, minimum image, image velocities, validation.

mod common;

use nalgebra::Vector3;
use proptest::prelude::*;
use softdyn_cell::{Cell, CellError, Image, Side};

const REACH: f64 = 1.55; // d_max 1.2 + cutoff 0.25 + skin 0.1

fn cell_from(lx: f64, h: f64, lz: f64, s: f64, gd: f64, hd: f64) -> Cell {
    let mut c = Cell::new(lx, h, lz, REACH).unwrap();
    c.set_offset(s).unwrap();
    c.set_rates(gd, hd).unwrap();
    c
}

/// Side lengths just above the limit up to a few reaches.
fn side() -> impl Strategy<Value = f64> {
    (2.0 * REACH + 1e-9)..(6.0 * REACH)
}

/// Offsets in units of Lx: awkward ones (0, 1/2, 1, far outside) and uniform ones.
fn offset_fraction() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(0.5),
        Just(1.0),
        Just(-0.5),
        (0.5 - 1e-9)..(0.5 + 1e-9),
        -1e-12..1e-12,
        -7.0..7.0,
        1e3..1e4,
    ]
}

fn point() -> impl Strategy<Value = Vector3<f64>> {
    // Fractions of the box, in and out of it (three boxes either side).
    (-3.0..4.0, -3.0..4.0, -3.0..4.0).prop_map(|(a, b, c)| Vector3::new(a, b, c))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// l is antisymmetric, inside half the box on every axis, and is X_j + T(image) - X_i.
    #[test]
    fn min_image_is_antisymmetric_within_half_box_and_a_lattice_image(
        lx in side(), h in side(), lz in side(), sf in offset_fraction(),
        fi in point(), fj in point(),
    ) {
        let cell = cell_from(lx, h, lz, sf * lx, 0.0, 0.0);
        let box_ = cell.lengths();
        let xi = fi.component_mul(&box_);
        let xj = fj.component_mul(&box_);
        let a = cell.min_image(&xi, &xj);
        let b = cell.min_image(&xj, &xi);
        prop_assert_eq!(a.l, -b.l);
        prop_assert!(a.l.x.abs() <= 0.5 * lx && a.l.y.abs() <= 0.5 * h && a.l.z.abs() <= 0.5 * lz,
            "l = {:?} exceeds half of ({lx}, {h}, {lz})", a.l);
        let direct = xj + cell.translation(a.image) - xi;
        prop_assert!((direct - a.l).amax() <= 1e-9 * (1.0 + xi.amax() + xj.amax()),
            "l = {:?} but X_j + T(k) - X_i = {:?}", a.l, direct);
    }

    /// Within reach, the minimum image is the nearest of all lattice images.
    #[test]
    fn min_image_is_the_nearest_image_within_reach(
        lx in side(), h in side(), lz in side(), sf in offset_fraction(),
        fi in (0.0..1.0, 0.0..1.0, 0.0..1.0), dl in (-1.0..1.0, -1.0..1.0, -1.0..1.0),
    ) {
        let mut cell = cell_from(lx, h, lz, sf * lx, 0.0, 0.0);
        let xi = Vector3::new(fi.0 * lx, fi.1 * h, fi.2 * lz);
        let mut xj = xi + Vector3::new(dl.0, dl.1, dl.2) * (REACH / 3f64.sqrt());
        cell.wrap_position(&mut xj).unwrap();
        let l = cell.min_image(&xi, &xj).l;
        let s = cell.offset();
        let mut best = f64::INFINITY;
        for ky in -1..=1 { for kz in -1..=1 { for kx in -2..=2 {
            let t = Vector3::new(kx as f64 * lx + ky as f64 * s, ky as f64 * h, kz as f64 * lz);
            best = best.min((xj + t - xi).norm());
        }}}
        prop_assert!((l.norm() - best).abs() <= 1e-9, "|l| = {} but nearest image at {}", l.norm(), best);
        // And it is the displacement we made.
        prop_assert!((l - Vector3::new(dl.0, dl.1, dl.2) * (REACH / 3f64.sqrt())).amax() <= 1e-9);
        cell.set_offset(0.0).unwrap();
    }

    /// Wrapping lands in the box, applies exactly the returned lattice translation, and is
    /// idempotent; the absolute-velocity variant shifts V by image_velocity, which leaves the
    /// peculiar velocity unchanged.
    #[test]
    fn wrap_is_a_lattice_translation_into_the_box(
        lx in side(), h in side(), lz in side(), sf in offset_fraction(),
        f in point(), gd in -2.0..2.0, hd in -0.5..0.5, v in (-1.0..1.0, -1.0..1.0, -1.0..1.0),
    ) {
        let cell = cell_from(lx, h, lz, sf * lx, gd, hd);
        let x0 = f.component_mul(&cell.lengths());
        let v0 = Vector3::new(v.0, v.1, v.2);
        let (mut x, mut vv) = (x0, v0);
        let image = cell.wrap_position_and_velocity(&mut x, &mut vv).unwrap();
        prop_assert!(x.x >= 0.0 && x.x < lx && x.y >= 0.0 && x.y < h && x.z >= 0.0 && x.z < lz,
            "wrapped {:?} not in [0,{lx})x[0,{h})x[0,{lz})", x);
        let t = cell.translation(image);
        prop_assert!((x0 + t - x).amax() <= 1e-9 * (1.0 + x0.amax()), "x0 + T = {:?}, x = {:?}", x0 + t, x);
        let shift = Vector3::new(f64::from(image.ky) * gd * h, f64::from(image.ky) * hd, 0.0);
        prop_assert!((vv - (v0 + shift)).amax() <= 1e-15 * (1.0 + shift.amax()),
            "V {:?} -> {:?}, expected shift {:?}", v0, vv, shift);
        let pec0 = cell.peculiar_velocity(&x0, &v0);
        let pec1 = cell.peculiar_velocity(&x, &vv);
        prop_assert!((pec0 - pec1).amax() <= 1e-9 * (1.0 + x0.amax()), "peculiar {:?} -> {:?}", pec0, pec1);
        let mut again = x;
        prop_assert_eq!(cell.wrap_position(&mut again).unwrap(), Image::IDENTITY);
        prop_assert_eq!(again, x);
    }

    /// Peculiar and absolute conventions give the same relative velocity of a pair:
    /// v'_j - v'_i + L l = V_j + image_velocity(k) - V_i.
    #[test]
    fn relative_velocity_is_the_same_in_both_conventions(
        lx in side(), h in side(), lz in side(), sf in offset_fraction(),
        fi in point(), fj in point(), gd in -2.0..2.0, hd in -0.5..0.5,
        vi in (-1.0..1.0, -1.0..1.0, -1.0..1.0), vj in (-1.0..1.0, -1.0..1.0, -1.0..1.0),
    ) {
        let cell = cell_from(lx, h, lz, sf * lx, gd, hd);
        let mut xi = fi.component_mul(&cell.lengths());
        let mut xj = fj.component_mul(&cell.lengths());
        cell.wrap_position(&mut xi).unwrap();
        cell.wrap_position(&mut xj).unwrap();
        let (pi, pj) = (Vector3::new(vi.0, vi.1, vi.2), Vector3::new(vj.0, vj.1, vj.2));
        let m = cell.min_image(&xi, &xj);
        let peculiar = pj - pi + cell.affine_relative_velocity(&m.l);
        let absolute = cell.absolute_velocity(&xj, &pj) + cell.image_velocity(m.image)
            - cell.absolute_velocity(&xi, &pi);
        prop_assert!((peculiar - absolute).amax() <= 1e-12 * (1.0 + gd.abs() * h),
            "peculiar form {:?} vs absolute form {:?}", peculiar, absolute);
        prop_assert_eq!(cell.velocity_gradient() * m.l, cell.affine_relative_velocity(&m.l));
    }
}

#[test]
fn crossing_the_top_face_reenters_at_the_bottom_shifted_by_minus_s() {
    let mut cell = Cell::new(6.0, 5.0, 4.0, REACH).unwrap();
    cell.set_offset(2.25).unwrap();
    cell.set_rates(0.4, 0.0).unwrap();
    let (gd, h, s) = (cell.gamma_dot(), cell.h(), cell.offset());
    // Up through the top face.
    let mut x = Vector3::new(1.0, 5.0 + 0.125, 2.0);
    let mut v = Vector3::new(0.3, 0.7, -0.1);
    let image = cell.wrap_position_and_velocity(&mut x, &mut v).unwrap();
    assert_eq!(image.ky, -1);
    assert_eq!(x, Vector3::new(1.0 - s + 6.0, 0.125, 2.0));
    assert!((v.x - (0.3 - gd * h)).abs() < 1e-15 && v.y == 0.7 && v.z == -0.1);
    // Down through the bottom face: the reverse.
    let mut x = Vector3::new(5.5, -0.25, 2.0);
    let mut v = Vector3::new(0.3, -0.7, 0.0);
    let image = cell.wrap_position_and_velocity(&mut x, &mut v).unwrap();
    assert_eq!(image.ky, 1);
    assert_eq!(x, Vector3::new(5.5 + s - 6.0, 4.75, 2.0));
    assert!((v.x - (0.3 + gd * h)).abs() < 1e-15);
    // Peculiar convention: the position moves the same way, the velocity does not change.
    let mut y = Vector3::new(1.0, 5.125, 2.0);
    assert_eq!(cell.wrap_position(&mut y).unwrap().ky, -1);
    assert_eq!(y, Vector3::new(1.0 - s + 6.0, 0.125, 2.0));
}

#[test]
fn streaming_velocity_matches_the_lees_edwards_images() {
    // u_hom at the top face minus at the bottom face is the image velocity of one step up.
    let mut cell = Cell::new(6.0, 5.0, 4.0, REACH).unwrap();
    cell.set_rates(0.3, -0.05).unwrap();
    let top = cell.streaming_velocity(&Vector3::new(1.0, cell.h(), 1.0));
    let bottom = cell.streaming_velocity(&Vector3::new(1.0, 0.0, 1.0));
    let up = cell.image_velocity(Image {
        kx: 0,
        ky: 1,
        kz: 0,
    });
    assert!((top - bottom - up).amax() < 1e-15);
    // Mid-plane streams at zero in x; bottom face is at rest in y.
    assert_eq!(cell.streaming_velocity(&Vector3::new(0.0, 2.5, 0.0)).x, 0.0);
    assert_eq!(bottom.y, 0.0);
}

#[test]
fn box_smaller_than_twice_the_reach_is_refused_naming_the_side() {
    for (dims, side) in [
        ((3.0, 5.0, 5.0), Side::X),
        ((5.0, 3.1, 5.0), Side::Y),
        ((5.0, 5.0, 2.0), Side::Z),
    ] {
        let err = Cell::new(dims.0, dims.1, dims.2, REACH).unwrap_err();
        match &err {
            CellError::BoxTooSmall {
                side: s, required, ..
            } => {
                assert_eq!(*s, side);
                assert_eq!(*required, 2.0 * REACH);
            }
            other => panic!("expected BoxTooSmall, got {other:?}"),
        }
        let msg = err.to_string();
        assert!(
            msg.contains("3.1") && msg.contains(&side.to_string()),
            "{msg}"
        );
    }
    // Exactly 2 reach is refused too (strict inequality), just above is accepted.
    assert!(Cell::new(2.0 * REACH, 5.0, 5.0, REACH).is_err());
    assert!(Cell::new(2.0 * REACH * (1.0 + 1e-12), 5.0, 5.0, REACH).is_ok());
    // Bad numbers.
    assert!(matches!(
        Cell::new(f64::NAN, 5.0, 5.0, REACH),
        Err(CellError::NonFinite { .. })
    ));
    assert!(matches!(
        Cell::new(5.0, -5.0, 5.0, REACH),
        Err(CellError::NotPositive { .. })
    ));
    let mut c = Cell::new(5.0, 5.0, 5.0, REACH).unwrap();
    assert!(c.set_height(3.0).is_err());
    assert_eq!(c.h(), 5.0);
    assert!(c.set_offset(f64::INFINITY).is_err());
    assert!(c.set_rates(f64::NAN, 0.0).is_err());
    let mut bad = Vector3::new(f64::NAN, 1.0, 1.0);
    assert!(matches!(
        c.wrap_position(&mut bad),
        Err(CellError::BadPosition { index: None, .. })
    ));
    let mut xs = vec![Vector3::new(1.0, 1.0, 1.0), Vector3::new(1.0, 1e300, 1.0)];
    let err = c.wrap_positions(&mut xs).unwrap_err();
    assert!(err.to_string().contains("particle 1"), "{err}");
}

#[test]
fn cell_round_trips_through_serde_and_validates_on_load() {
    let mut cell = Cell::new(7.3, 5.1, 6.2, REACH).unwrap();
    cell.set_rates(0.37, -0.01).unwrap();
    cell.set_offset(3.0).unwrap();
    for _ in 0..1000 {
        cell.deform(1.0e-3).unwrap();
    }
    let text = serde_json::to_string(&cell).unwrap();
    let back: Cell = serde_json::from_str(&text).unwrap();
    assert_eq!(back, cell);
    // Continuing from the restart is bit for bit the same as not stopping.
    let (mut a, mut b) = (cell.clone(), back);
    for _ in 0..100 {
        a.deform(1.0e-3).unwrap();
        b.deform(1.0e-3).unwrap();
    }
    assert_eq!(a, b);
    let small = text.replace("\"lz\":6.2", "\"lz\":2.0");
    let err = serde_json::from_str::<Cell>(&small).unwrap_err();
    assert!(err.to_string().contains("Lz"), "{err}");
}
