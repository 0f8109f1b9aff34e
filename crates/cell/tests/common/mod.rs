//! Shared test helpers: random polydisperse configurations and an all-images brute force that
//! does not use `Cell::min_image`.
#![allow(dead_code)]

use nalgebra::Vector3;
use rand::RngExt;
use rand_pcg::Pcg64;
use softdyn_cell::{Cell, PairId};

/// Radii uniform in [0.4, 0.6] (diameters in [0.8, 1.2]).
pub fn radii(rng: &mut Pcg64, n: usize) -> Vec<f64> {
    (0..n).map(|_| rng.random_range(0.4..0.6)).collect()
}

/// A coordinate in [0, l): uniform, or (one time in three) hugging a face: within `band` of 0
/// or of l, including the extreme values 0 and the largest float below l.
pub fn coord(rng: &mut Pcg64, l: f64, band: f64) -> f64 {
    match rng.random_range(0..9) {
        0 => rng.random_range(0.0..band),
        1 => l - rng.random_range(0.0..band).max(l * f64::EPSILON),
        2 => {
            if rng.random_bool(0.5) {
                0.0
            } else {
                l * (1.0 - f64::EPSILON)
            }
        }
        _ => rng.random_range(0.0..l),
    }
}

/// `n` centres in the box, many of them near faces, edges and corners.
pub fn positions(rng: &mut Pcg64, cell: &Cell, n: usize, band: f64) -> Vec<Vector3<f64>> {
    (0..n)
        .map(|_| {
            Vector3::new(
                coord(rng, cell.lx(), band),
                coord(rng, cell.h(), band),
                coord(rng, cell.lz(), band),
            )
        })
        .collect()
}

/// An offset `s` from the awkward set: near 0, near Lx/2, near Lx, |s| > Lx, or uniform.
pub fn awkward_offset(rng: &mut Pcg64, lx: f64) -> f64 {
    match rng.random_range(0..8) {
        0 => 0.5 * lx,
        1 => 0.5 * lx + rng.random_range(-1e-9..1e-9),
        2 => rng.random_range(-1e-12..1e-12),
        3 => lx - rng.random_range(0.0..1e-12),
        4 => rng.random_range(-5.0 * lx..-lx),
        5 => rng.random_range(lx..1000.0 * lx),
        _ => rng.random_range(0.0..lx),
    }
}

/// All pairs i < j with some image within `R_i + R_j + extra`, found by enumerating the
/// Lees-Edwards lattice `T = (kx Lx + ky s, ky H, kz Lz)`, `ky, kz in -1..=1`, `kx in -2..=2`
/// (positions must be wrapped). Also returns the largest number of images of one pair found
/// within range (must be <= 1 in a valid cell).
pub fn all_images_pairs(
    cell: &Cell,
    x: &[Vector3<f64>],
    radii: &[f64],
    extra: f64,
) -> (Vec<PairId>, usize) {
    let s = cell.offset();
    let mut out = Vec::new();
    let mut most = 0;
    for i in 0..x.len() {
        for j in i + 1..x.len() {
            let rc = radii[i] + radii[j] + extra;
            let mut count = 0;
            for ky in -1..=1 {
                for kz in -1..=1 {
                    for kx in -2..=2 {
                        let t = Vector3::new(
                            kx as f64 * cell.lx() + ky as f64 * s,
                            ky as f64 * cell.h(),
                            kz as f64 * cell.lz(),
                        );
                        let d = x[j] + t - x[i];
                        if d.norm_squared() <= rc * rc {
                            count += 1;
                        }
                    }
                }
            }
            if count > 0 {
                out.push(PairId::new(i, j));
            }
            most = most.max(count);
        }
    }
    (out, most)
}
