//! The jittered FCC packings shared by the integrator benches (`step`, `overdamped`).

use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use softdyn::cell::Cell;
use softdyn::integrator::Particles;

/// Interaction cut-off of the benches' pair law (units `d`).
pub const CUTOFF: f64 = 0.25;

/// A jittered FCC packing of `4 nx ny nz` spheres (`cells = [nx, ny, nz]`): nearest-neighbour
/// distance 1.09, diameters uniform in [0.92, 1.08], sites jittered by up to 0.003 per axis,
/// packing fraction 0.575, every nearest pair (gaps 0.01 ... 0.17 d) within [`CUTOFF`]; in a
/// cell built for the Verlet skin `skin`, with the inertial time `ti` (0: massless).
pub fn fcc(cells: [usize; 3], seed: u64, skin: f64, ti: f64) -> (Particles, Cell) {
    let (a_nn, d_min, d_max, jitter) = (1.09, 0.92, 1.08, 0.003);
    let mut rng = Pcg64::seed_from_u64(seed);
    let a = a_nn * std::f64::consts::SQRT_2;
    let basis = [
        [0.0, 0.0, 0.0],
        [0.5, 0.5, 0.0],
        [0.5, 0.0, 0.5],
        [0.0, 0.5, 0.5],
    ];
    let mut x = Vec::new();
    for i in 0..cells[0] {
        for j in 0..cells[1] {
            for k in 0..cells[2] {
                for b in &basis {
                    let site = Vector3::new(i as f64 + b[0], j as f64 + b[1], k as f64 + b[2]);
                    let jig = Vector3::from_fn(|_, _| rng.random_range(-jitter..=jitter));
                    x.push((site + Vector3::repeat(0.25)) * a + jig);
                }
            }
        }
    }
    let radii = (0..x.len())
        .map(|_| 0.5 * rng.random_range(d_min..=d_max))
        .collect();
    let l = |n: usize| n as f64 * a;
    let cell = Cell::new(l(cells[0]), l(cells[1]), l(cells[2]), d_max + CUTOFF + skin).unwrap();
    (Particles::spheres(x, radii, ti), cell)
}
