//! The random loose configuration: random sequential addition of non-overlapping spheres.

use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use softdyn_experiment::ExperimentError;
use softdyn_scene::Scene;

/// Smallest surface gap between two spheres of the loose configuration, in `d`.
pub const MIN_LOOSE_GAP: f64 = 0.02;

/// Uniform number in `[0, 1)` from the top 53 bits of the generator (portable across versions
/// of `rand`).
fn uniform(rng: &mut Pcg64) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Positions and radii of `scene.system.n` spheres placed at random, without overlap (surface
/// gaps above [`MIN_LOOSE_GAP`]), in the initial box `[Lx, H, Lz]` of the scene (periodic in
/// every direction, no shear offset). The largest spheres are placed first; the seed is
/// `scene.system.seed`, so the configuration is reproducible bit for bit.
pub fn loose_configuration(
    scene: &Scene,
) -> Result<(Vec<Vector3<f64>>, Vec<f64>), ExperimentError> {
    let n = scene.system.n;
    let [lx, ly, lz] = scene.initial_box();
    let mut diameters = scene.material.size_distribution.diameters(n);
    diameters.sort_by(|a, b| b.total_cmp(a));
    let d_max = diameters.first().copied().unwrap_or(1.0);
    // Cell grid for the overlap test: bins no smaller than d_max + gap.
    let bin = d_max + MIN_LOOSE_GAP;
    let nb = |l: f64| ((l / bin).floor() as usize).max(1);
    let (nx, ny, nz) = (nb(lx), nb(ly), nb(lz));
    let mut grid: Vec<Vec<usize>> = vec![Vec::new(); nx * ny * nz];
    let index = |x: &Vector3<f64>| {
        let ix = ((x.x / lx * nx as f64) as usize).min(nx - 1);
        let iy = ((x.y / ly * ny as f64) as usize).min(ny - 1);
        let iz = ((x.z / lz * nz as f64) as usize).min(nz - 1);
        (ix, iy, iz)
    };
    let mut rng = Pcg64::seed_from_u64(scene.system.seed);
    let mut positions: Vec<Vector3<f64>> = Vec::with_capacity(n);
    let mut radii: Vec<f64> = Vec::with_capacity(n);
    let max_attempts = 20_000usize;
    for (k, &d) in diameters.iter().enumerate() {
        let r = 0.5 * d;
        let mut placed = false;
        for _ in 0..max_attempts {
            let x = Vector3::new(
                uniform(&mut rng) * lx,
                uniform(&mut rng) * ly,
                uniform(&mut rng) * lz,
            );
            let (ix, iy, iz) = index(&x);
            let mut free = true;
            'search: for dx in [nx - 1, 0, 1] {
                for dy in [ny - 1, 0, 1] {
                    for dz in [nz - 1, 0, 1] {
                        let cell =
                            ((ix + dx) % nx) * ny * nz + ((iy + dy) % ny) * nz + (iz + dz) % nz;
                        for &o in &grid[cell] {
                            let mut l = positions[o] - x;
                            l.x -= lx * (l.x / lx).round();
                            l.y -= ly * (l.y / ly).round();
                            l.z -= lz * (l.z / lz).round();
                            let min = r + radii[o] + MIN_LOOSE_GAP;
                            if l.norm_squared() < min * min {
                                free = false;
                                break 'search;
                            }
                        }
                    }
                }
            }
            if free {
                grid[ix * ny * nz + iy * nz + iz].push(positions.len());
                positions.push(x);
                radii.push(r);
                placed = true;
                break;
            }
        }
        if !placed {
            return Err(ExperimentError::NotConverged(format!(
                "could not place sphere {k} of {n} (diameter {d:.3}) without overlap after {max_attempts} tries: \
                 lower system.initial_packing_fraction (now {})",
                scene.system.initial_packing_fraction
            )));
        }
    }
    Ok((positions, radii))
}
