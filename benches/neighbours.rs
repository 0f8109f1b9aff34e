//! Neighbour search benchmarks (softdyn-cell): the parry BVH Verlet list against a plain
//! Lees-Edwards cell list (the physical yardstick, which lives only here), the O(N) rebuild
//! check, and one pass over the list as an integrator makes it every step.
//!
//! Configurations: N = 1e3, 1e4, 1e5 centres in a cube at the number density of packing
//! fraction 0.6 with diameters uniform in [0.8, 1.2] (random centres: the same neighbour count
//! as a packing, without the cost of preparing one), Lees-Edwards offset s = 0.3 Lx,
//! cut-off 0.25 d, skin 0.1 d. Results: docs/parts/performance-cell.md.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use softdyn::cell::{Cell, NeighbourParams, PairId, VerletList, spatial_order};

const CUTOFF: f64 = 0.25;
const SKIN: f64 = NeighbourParams::DEFAULT_SKIN;
const PHI: f64 = 0.6;

struct Config {
    cell: Cell,
    x: Vec<Vector3<f64>>,
    radii: Vec<f64>,
}

fn config(n: usize, seed: u64) -> Config {
    let mut rng = Pcg64::seed_from_u64(seed);
    let radii: Vec<f64> = (0..n).map(|_| 0.5 * rng.random_range(0.8..1.2)).collect();
    // Solid volume sum (pi/6) d^3 = phi V.
    let solid: f64 = radii
        .iter()
        .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r * r * r)
        .sum();
    let l = (solid / PHI).cbrt();
    let reach = 1.2 + CUTOFF + SKIN;
    let mut cell = Cell::new(l, l, l, reach).expect("box large enough");
    cell.set_offset(0.3 * l).unwrap();
    let x = (0..n)
        .map(|_| {
            Vector3::new(
                rng.random_range(0.0..l),
                rng.random_range(0.0..l),
                rng.random_range(0.0..l),
            )
        })
        .collect();
    Config { cell, x, radii }
}

/// The same configuration renumbered in Morton order (what a packing should hand over).
fn morton(c: &Config) -> Config {
    let order = spatial_order(&c.cell, &c.x, 1.0).unwrap();
    Config {
        cell: c.cell.clone(),
        x: order.iter().map(|&i| c.x[i]).collect(),
        radii: order.iter().map(|&i| c.radii[i]).collect(),
    }
}

/// The yardstick: a plain cell list with Lees-Edwards bins, full 27-bin stencil, bins at least
/// `reach` wide; output identical to the Verlet list (pairs within R_i + R_j + cutoff + skin,
/// sorted by (i, j)).
struct CellList {
    n: [usize; 3],
    width: [f64; 3],
    start: Vec<usize>,
    order: Vec<u32>,
    bin_of: Vec<usize>,
    hits: Vec<u32>,
}

impl CellList {
    fn new() -> Self {
        CellList {
            n: [0; 3],
            width: [0.0; 3],
            start: Vec::new(),
            order: Vec::new(),
            bin_of: Vec::new(),
            hits: Vec::new(),
        }
    }

    fn bin_coord(&self, v: f64, a: usize) -> usize {
        ((v / self.width[a]) as usize).min(self.n[a] - 1)
    }

    fn pairs(&mut self, c: &Config, out: &mut Vec<PairId>) {
        let cell = &c.cell;
        let lengths = [cell.lx(), cell.h(), cell.lz()];
        let reach = 1.2 + CUTOFF + SKIN;
        for (a, &length) in lengths.iter().enumerate() {
            self.n[a] = ((length / reach) as usize).max(3);
            self.width[a] = length / self.n[a] as f64;
        }
        let [nx, ny, nz] = self.n;
        let bins = nx * ny * nz;
        // Counting sort of the particles by bin.
        self.bin_of.clear();
        self.start.clear();
        self.start.resize(bins + 1, 0);
        for p in &c.x {
            let b = (self.bin_coord(p.x, 0) * ny + self.bin_coord(p.y, 1)) * nz
                + self.bin_coord(p.z, 2);
            self.bin_of.push(b);
            self.start[b + 1] += 1;
        }
        for b in 0..bins {
            self.start[b + 1] += self.start[b];
        }
        self.order.clear();
        self.order.resize(c.x.len(), 0);
        let mut fill = self.start.clone();
        for (i, &b) in self.bin_of.iter().enumerate() {
            self.order[fill[b]] = i as u32;
            fill[b] += 1;
        }
        let s = cell.offset();
        let extra = CUTOFF + SKIN;
        out.clear();
        for (i, xi) in c.x.iter().enumerate() {
            self.hits.clear();
            let by = self.bin_coord(xi.y, 1) as isize;
            let bz = self.bin_coord(xi.z, 2) as isize;
            for dy in -1isize..=1 {
                let mut yb = by + dy;
                let mut ky = 0.0;
                if yb < 0 {
                    yb += ny as isize;
                    ky = -1.0;
                } else if yb >= ny as isize {
                    yb -= ny as isize;
                    ky = 1.0;
                }
                // Bins of j's whose image T(ky) is near i: around x_i - ky s.
                let xs = (xi.x - ky * s).rem_euclid(cell.lx());
                let bx = self.bin_coord(xs, 0) as isize;
                for dx in -1isize..=1 {
                    let xb = (bx + dx).rem_euclid(nx as isize) as usize;
                    for dz in -1isize..=1 {
                        let zb = (bz + dz).rem_euclid(nz as isize) as usize;
                        let b = (xb * ny + yb as usize) * nz + zb;
                        for &j in &self.order[self.start[b]..self.start[b + 1]] {
                            let ju = j as usize;
                            if ju <= i {
                                continue;
                            }
                            let l = cell.min_image(xi, &c.x[ju]).l;
                            let rc = c.radii[i] + c.radii[ju] + extra;
                            if l.norm_squared() <= rc * rc {
                                self.hits.push(j);
                            }
                        }
                    }
                }
            }
            self.hits.sort_unstable();
            out.extend(self.hits.iter().map(|&j| PairId { i: i as u32, j }));
        }
    }
}

fn neighbours(c: &mut Criterion) {
    let params = NeighbourParams::new(CUTOFF, SKIN).unwrap();
    let mut group = c.benchmark_group("neighbours");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    for (n, numbering) in [1_000usize, 10_000, 100_000]
        .into_iter()
        .flat_map(|n| [(n, "random"), (n, "morton")])
    {
        let random = config(n, 42);
        let cfg = if numbering == "morton" {
            morton(&random)
        } else {
            random
        };
        let id = |what: &str| BenchmarkId::new(format!("{what}/{numbering}"), n);
        let mut list = VerletList::build(&cfg.cell, &cfg.x, &cfg.radii, params).unwrap();
        let mut yardstick = CellList::new();
        let mut pairs = Vec::new();
        yardstick.pairs(&cfg, &mut pairs);
        assert_eq!(pairs.as_slice(), list.pairs(), "cell list and BVH disagree");
        let active = list
            .pairs()
            .iter()
            .filter(|p| {
                let (i, j) = p.indices();
                cfg.cell.min_image(&cfg.x[i], &cfg.x[j]).l.norm()
                    < cfg.radii[i] + cfg.radii[j] + CUTOFF
            })
            .count();
        eprintln!(
            "N = {n} ({numbering} numbering): L = {:.2}, {} candidate pairs ({:.2} per particle), {active} within the \
             cut-off ({:.2} per particle)",
            cfg.cell.lx(),
            list.len(),
            2.0 * list.len() as f64 / n as f64,
            2.0 * active as f64 / n as f64
        );

        group.bench_with_input(id("parry_bvh_build"), &n, |b, _| {
            b.iter(|| {
                list.rebuild(&cfg.cell, black_box(&cfg.x), &cfg.radii)
                    .unwrap();
                black_box(list.len())
            })
        });
        group.bench_with_input(id("cell_list_build"), &n, |b, _| {
            b.iter(|| {
                yardstick.pairs(black_box(&cfg), &mut pairs);
                black_box(pairs.len())
            })
        });

        // Per-step check: positions moved a little (no early exit possible).
        let mut rng = Pcg64::seed_from_u64(7);
        let moved: Vec<_> = cfg
            .x
            .iter()
            .map(|p| {
                let mut q = p + Vector3::new(
                    rng.random_range(-0.01..0.01),
                    rng.random_range(-0.01..0.01),
                    rng.random_range(-0.01..0.01),
                );
                cfg.cell.wrap_position(&mut q).unwrap();
                q
            })
            .collect();
        assert!(!list.needs_rebuild(&cfg.cell, &moved));
        group.bench_with_input(id("needs_rebuild"), &n, |b, _| {
            b.iter(|| black_box(list.needs_rebuild(&cfg.cell, black_box(&moved))))
        });

        // One pass over the list as the integrator makes it each step: min image and the
        // cut-off test for every candidate (the floor of a step's pair work).
        group.bench_with_input(id("list_pass"), &n, |b, _| {
            b.iter(|| {
                let mut count = 0usize;
                let mut sum = Vector3::zeros();
                for p in list.pairs() {
                    let (i, j) = p.indices();
                    let m = cfg.cell.min_image(&moved[i], &moved[j]);
                    let rc = cfg.radii[i] + cfg.radii[j] + CUTOFF;
                    if m.l.norm_squared() < rc * rc {
                        count += 1;
                        sum += m.l;
                    }
                }
                black_box((count, sum))
            })
        });
    }
    group.finish();
}

criterion_group!(benches, neighbours);
criterion_main!(benches);
