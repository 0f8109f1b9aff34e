//! Shared helpers of the integrator tests: small jittered-lattice packings (the packing crate
//! is not used here), materials, numerics and comparisons.
#![allow(dead_code)]

use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use softdyn_cell::{Cell, NeighbourParams, PairId};
use softdyn_contact::{ContactModel, Material, NormalModel, NormalState, Scheme, TwoBodyConfig};
use softdyn_integrator::{
    CellDrive, ExternalForces, Numerics, ParticleScheme, Particles, ShearStress, StoredPair, System,
};

/// Interaction cut-off of `docs/model.md`, `0.25 d`.
pub const CUTOFF: f64 = 0.25;

/// The reduced material (`alpha = 8`).
pub fn material(kappa: f64, h0: f64) -> Material {
    Material::reduced(kappa, h0, 8.0).expect("valid material")
}

/// Time step `dt = dt_over_tm t_M`.
pub fn dt(material: &Material, dt_over_tm: f64) -> f64 {
    dt_over_tm * material.maxwell_time()
}

/// Numerics with the paper's cut-off and the given scheme, `dt` and skin.
pub fn numerics(scheme: ParticleScheme, contact: Scheme, dt: f64, skin: f64) -> Numerics {
    Numerics {
        particle_scheme: scheme,
        contact_scheme: contact,
        dt,
        neighbours: NeighbourParams::new(CUTOFF, skin).expect("valid neighbour parameters"),
        verify_list: false,
    }
}

/// A jittered FCC packing of `4 cells[0] cells[1] cells[2]` spheres.
///
/// Nearest-neighbour distance `a_nn` on the perfect lattice, diameters uniform in
/// `[d_min, d_max]`, each site displaced by up to `jitter` per component. Every pair's gap is
/// at least `a_nn - d_max - 2 sqrt(3) jitter` (checked), and the cell is
/// `(cells . a_nn sqrt 2)` with `reach = d_max + cutoff + skin`. With `a_nn = 1.09`,
/// `d in [0.92, 1.08]` the packing fraction is about `0.575`.
pub struct Fcc {
    pub cells: [usize; 3],
    pub a_nn: f64,
    pub d_min: f64,
    pub d_max: f64,
    pub jitter: f64,
    pub ti: f64,
    pub skin: f64,
    pub seed: u64,
}

impl Fcc {
    /// A small dense default: 2 x 2 x 2 cells (32 spheres), gaps >= 0.02 d.
    pub fn small(seed: u64) -> Fcc {
        Fcc {
            cells: [2, 2, 2],
            a_nn: 1.09,
            d_min: 0.95,
            d_max: 1.05,
            jitter: 0.003,
            ti: 0.1,
            skin: 0.1,
            seed,
        }
    }

    /// A compressed 2 x 2 x 2 packing (32 spheres): `d in [0.98, 1.02]`, nearest gaps in
    /// `[0.008, 0.062]` (about `h0` for `h0 = 1e-2`: the steric forces are of order `P d^2`).
    pub fn dense(seed: u64) -> Fcc {
        Fcc {
            cells: [2, 2, 2],
            a_nn: 1.035,
            d_min: 0.98,
            d_max: 1.02,
            jitter: 0.002,
            ti: 0.1,
            skin: 0.1,
            seed,
        }
    }

    /// Builds the packing: particles at rest and the cell at rest.
    pub fn build(&self) -> (Particles, Cell) {
        let mut rng = Pcg64::seed_from_u64(self.seed);
        let a = self.a_nn * std::f64::consts::SQRT_2;
        let basis = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(0.5, 0.5, 0.0),
            Vector3::new(0.5, 0.0, 0.5),
            Vector3::new(0.0, 0.5, 0.5),
        ];
        let [nx, ny, nz] = self.cells;
        let mut x = Vec::with_capacity(4 * nx * ny * nz);
        for i in 0..nx {
            for j in 0..ny {
                for k in 0..nz {
                    for b in &basis {
                        let site = (Vector3::new(i as f64, j as f64, k as f64)
                            + b
                            + Vector3::repeat(0.25))
                            * a;
                        let jig = Vector3::new(
                            rng.random_range(-self.jitter..=self.jitter),
                            rng.random_range(-self.jitter..=self.jitter),
                            rng.random_range(-self.jitter..=self.jitter),
                        );
                        x.push(site + jig);
                    }
                }
            }
        }
        let radii: Vec<f64> = (0..x.len())
            .map(|_| 0.5 * rng.random_range(self.d_min..=self.d_max))
            .collect();
        let reach = self.d_max + CUTOFF + self.skin;
        let cell =
            Cell::new(nx as f64 * a, ny as f64 * a, nz as f64 * a, reach).expect("cell big enough");
        let particles = Particles::spheres(x, radii, self.ti);
        let g = min_gap(&cell, &particles);
        assert!(g > 0.0, "overlapping lattice: min gap {g}");
        (particles, cell)
    }
}

/// Smallest surface gap `r - R_i - R_j` over all pairs (minimum image), O(N^2).
pub fn min_gap(cell: &Cell, p: &Particles) -> f64 {
    let mut g = f64::INFINITY;
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            let l = cell.min_image(&p.position[i], &p.position[j]).l;
            g = g.min(l.norm() - p.radius[i] - p.radius[j]);
        }
    }
    g
}

/// Random peculiar velocities (each component uniform in `[-v, v]`) and spins (`[-w, w]`).
pub fn randomise_velocities(p: &mut Particles, v: f64, w: f64, seed: u64) {
    let mut rng = Pcg64::seed_from_u64(seed);
    for i in 0..p.len() {
        p.velocity[i] = Vector3::new(
            rng.random_range(-v..=v),
            rng.random_range(-v..=v),
            rng.random_range(-v..=v),
        );
        if w > 0.0 {
            p.spin[i] = Vector3::new(
                rng.random_range(-w..=w),
                rng.random_range(-w..=w),
                rng.random_range(-w..=w),
            );
        }
    }
}

/// Removes the mean peculiar momentum (mass-weighted mean velocity).
pub fn remove_mean_velocity(p: &mut Particles) {
    let mean = p.momentum() / p.total_mass();
    for v in p.velocity.iter_mut() {
        *v -= mean;
    }
}

/// Largest norm of `a_i - b_i`.
pub fn max_diff(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).norm())
        .fold(0.0, f64::max)
}

/// Largest norm over a slice.
pub fn max_norm(a: &[Vector3<f64>]) -> f64 {
    a.iter().map(|x| x.norm()).fold(0.0, f64::max)
}

/// Bit patterns of a slice of vectors (for bit-for-bit comparisons that also tell -0 from 0).
pub fn bits(a: &[Vector3<f64>]) -> Vec<[u64; 3]> {
    a.iter()
        .map(|v| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()])
        .collect()
}

/// The system rebuilt from what a state file holds of `s` (particles, cell, drive, numerics,
/// pair states and the continuation), as a restart does; with `numerics`, those instead.
#[allow(dead_code)]
pub fn restarted<M: ContactModel>(s: &System<M>, numerics: Option<Numerics>) -> System<M> {
    System::with_pairs(
        *s.model(),
        s.particles.clone(),
        s.cell().clone(),
        s.drive,
        numerics.unwrap_or(*s.numerics()),
        s.pairs(),
        Some(s.continuation()),
    )
    .unwrap()
}

/// 108 massless spheres pressed together (a dense 3x3x3 FCC, skin 0.15), the overdamped
/// scheme with implicit contacts at `dt_over_tm t_M`, at constant `P = 1` under the shear
/// stress `shear` (the cell's drag time 1e-3 t_St).
#[allow(dead_code)]
pub fn massless_packing<M: ContactModel>(
    model: M,
    dt_over_tm: f64,
    shear: Option<ShearStress>,
) -> System<M> {
    let m = *model.material();
    let mut spec = Fcc::dense(4);
    spec.cells = [3, 3, 3];
    spec.skin = 0.15;
    spec.ti = 0.0;
    let (p, cell) = spec.build();
    let num = numerics(
        ParticleScheme::Overdamped,
        Scheme::Implicit,
        dt_over_tm * m.maxwell_time(),
        0.15,
    );
    let drive = CellDrive {
        pressure: Some(1.0),
        shear,
        response_time: 1e-3,
    };
    System::new(model, p, cell, drive, num).unwrap()
}

/// The quasi-static two-body run of `softdyn_contact::two_body` (`ti = 0`) inside the
/// integrator: two massless spheres of diameter 1 in a fixed periodic box, in the static
/// compression under `F_conf`, pulled apart by `+-cfg.force` along the line of centres from
/// `t = 0`, the overdamped scheme with `cfg.scheme` at the step `dt`.
#[allow(dead_code)]
pub fn pulled_pair(cfg: &TwoBodyConfig, dt: f64) -> System<NormalModel> {
    let model = NormalModel::new(cfg.material().unwrap()).unwrap();
    let sc = model.material().static_contact(1.0, 0.5, 0.5).unwrap();
    let cell = Cell::new(6.0, 5.0, 5.0, 1.0 + 0.25 + 0.1).unwrap();
    let xi = Vector3::new(1.7, 2.5, 2.5);
    let xj = xi + Vector3::new(sc.r, 0.0, 0.0);
    let p = Particles::spheres(vec![xi, xj], vec![0.5, 0.5], 0.0);
    assert_eq!(p.mass[0], 0.0);
    let branch = cell.min_image(&xi, &xj).l;
    let pairs = vec![StoredPair {
        id: PairId::new(0, 1),
        state: NormalState {
            gap: sc.h,
            branch,
            gap_rate: 0.0,
        },
    }];
    let num = numerics(ParticleScheme::Overdamped, cfg.scheme, dt, 0.1);
    let mut s = System::with_pairs(model, p, cell, CellDrive::fixed(), num, pairs, None).unwrap();
    let force = cfg.force;
    s.set_external_forces(Some(ExternalForces::new(move |_, i| {
        Vector3::new(if i == 0 { -force } else { force }, 0.0, 0.0)
    })))
    .unwrap();
    s
}

/// `f` run on a pool of `threads` threads (the bits of a result must not depend on them).
#[allow(dead_code)]
pub fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}
