//! Periodic replicas of a state: `K x K x K` copies of a packing side by side in a cell `K`
//! times as large in each direction, with every pair's contact state copied, so that a large
//! packing costs the preparation of a small one (`softdyn tile`).
//!
//! The replica is the same material state: each copy of a particle sees the same neighbours at
//! the same branch vectors, so forces, stresses (intensive) and the pairs' gaps are those of
//! the original; the cell's Lees-Edwards offset `s` becomes `K s` (the image above the large cell
//! is `K` small images up), and the copies in the `y` direction are shifted by `s` each in `x`.
//! Its disorder repeats with the original cell's period until the dynamics decorrelate the
//! copies (shear does). The continuation of the integrator (forces, predictor-corrector
//! history, the stress accumulator, the kick masses) is not copied: the system starts afresh
//! from the positions, velocities and pair states, as a packing's relaxation does.

use softdyn_scene::{PairRecord, ParticleRecord, Snapshot, StateKind};
use std::fmt;

/// The most copies along each axis (`K^3` copies in all).
pub const MAX_COPIES: usize = 64;

/// Why a state cannot be tiled.
#[derive(Debug, Clone, PartialEq)]
pub enum TileError {
    /// `copies` is 0 or above [`MAX_COPIES`].
    Copies(usize),
    /// The replica would hold more particles than an index can count.
    TooLarge(usize),
    /// A checkpoint belongs to its run (its progress and tracked pairs): tile a packing or a
    /// final state.
    Checkpoint,
    /// A pair whose branch vector does not join its two particles' periodic images.
    Branch {
        /// Index of the pair in the file.
        pair: usize,
        /// Its particles.
        i: usize,
        /// The second.
        j: usize,
        /// How far (in `d`) the branch's end is from the nearest image of `j`.
        miss: f64,
    },
}

impl fmt::Display for TileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TileError::Copies(k) => write!(
                f,
                "--copies must be between 1 and {MAX_COPIES} (copies along each axis), got {k}"
            ),
            TileError::TooLarge(n) => write!(f, "{n} particles are too many to index"),
            TileError::Checkpoint => write!(
                f,
                "a checkpoint belongs to its run: tile a packing or a final state (final.json)"
            ),
            TileError::Branch { pair, i, j, miss } => write!(
                f,
                "pairs[{pair}] ({i}, {j}): its branch vector ends {miss:e} d from every image of \
                 particle {j}: the state is not consistent"
            ),
        }
    }
}

impl std::error::Error for TileError {}

/// The largest distance (in `d`) between a pair's branch end and the image of its second
/// particle that is accepted as the same point (rounding of positions wrapped into the cell).
const IMAGE_TOLERANCE: f64 = 1e-6;

/// `x` wrapped into `[0, l)`.
fn wrap(x: f64, l: f64) -> f64 {
    let w = x - l * (x / l).floor();
    if w >= l { w - l } else { w }
}

/// The copy `(a, b, c)` of a position `p` of the small cell (`lx`, `h`, `lz`, offset `s`):
/// `p + (a lx + b s, b h, c lz)`, wrapped into the large cell `K` times the small one.
fn copy_position(
    p: [f64; 3],
    (a, b, c): (usize, usize, usize),
    small: [f64; 4],
    k: usize,
) -> [f64; 3] {
    let [lx, h, lz, s] = small;
    let kf = k as f64;
    [
        wrap(p[0] + a as f64 * lx + b as f64 * s, kf * lx),
        wrap(p[1] + b as f64 * h, kf * h),
        wrap(p[2] + c as f64 * lz, kf * lz),
    ]
}

/// `snap` without the integrator's continuation: the particles' higher derivatives and the
/// cell's controller state cleared, so that a system built from it starts afresh from the
/// positions, velocities and pair states (as a replica by [`tile`] does).
pub fn without_continuation(snap: &Snapshot) -> Snapshot {
    let mut clean = snap.clone();
    for p in &mut clean.particles {
        p.higher_derivatives.clear();
    }
    clean.cell.extra.clear();
    clean.progress = None;
    clean.multistep = None;
    for p in &mut clean.pairs {
        p.gap_secant = None;
    }
    clean
}

/// The `K x K x K` replica of `snap` (`copies = K`): particle `i` of copy `t = a + K (b + K c)`
/// becomes particle `t N + i`; each pair `(i, j)` gives one pair per copy of `i`, with the copy
/// of `j` its branch vector reaches, and its state copied (swapped to `i < j` order with the
/// antisymmetric parts negated where the copy of `j` has the smaller index). The scene's `N`
/// becomes `K^3 N`; time, step and strain are kept; the integrator's continuation is dropped
/// (the module's documentation). Errors on a checkpoint, on `copies` outside `1 ..= 64`, and on a
/// pair whose branch does not reach an image of its partner.
pub fn tile(snap: &Snapshot, copies: usize) -> Result<Snapshot, TileError> {
    if copies == 0 || copies > MAX_COPIES {
        return Err(TileError::Copies(copies));
    }
    if snap.kind == StateKind::Checkpoint {
        return Err(TileError::Checkpoint);
    }
    let k = copies;
    let t_count = k * k * k;
    let n = snap.particles.len();
    let total = n
        .checked_mul(t_count)
        .filter(|&m| m <= u32::MAX as usize)
        .ok_or(TileError::TooLarge(n.saturating_mul(t_count)))?;
    let c = &snap.cell;
    let small = [c.lx, c.height, c.lz, c.offset];
    let tiles: Vec<(usize, usize, usize)> = (0..t_count)
        .map(|t| (t % k, (t / k) % k, t / (k * k)))
        .collect();
    let mut out = snap.clone();
    out.scene.system.n = total;
    out.progress = None;
    out.cell.lx = c.lx * k as f64;
    out.cell.height = c.height * k as f64;
    out.cell.lz = c.lz * k as f64;
    out.cell.offset = wrap(c.offset * k as f64, out.cell.lx);
    out.cell.extra.clear();
    out.particles = tiles
        .iter()
        .flat_map(|&tile| {
            snap.particles.iter().map(move |p| ParticleRecord {
                position: copy_position(p.position, tile, small, k),
                velocity: p.velocity,
                spin: p.spin,
                radius: p.radius,
                higher_derivatives: Vec::new(),
            })
        })
        .collect();
    out.pairs = Vec::with_capacity(snap.pairs.len() * t_count);
    for (tile_i, &(a, b, cz)) in tiles.iter().enumerate() {
        for (index, pair) in snap.pairs.iter().enumerate() {
            let pi = snap.particles[pair.i].position;
            let pj = snap.particles[pair.j].position;
            // The branch's end in the unwrapped lattice of small cells, relative to particle j.
            let end = [
                pi[0] + a as f64 * c.lx + b as f64 * c.offset + pair.branch[0],
                pi[1] + b as f64 * c.height + pair.branch[1],
                pi[2] + cz as f64 * c.lz + pair.branch[2],
            ];
            let ny = ((end[1] - pj[1]) / c.height).round();
            let nz = ((end[2] - pj[2]) / c.lz).round();
            let nx = ((end[0] - pj[0] - ny * c.offset) / c.lx).round();
            let miss = [
                end[0] - pj[0] - ny * c.offset - nx * c.lx,
                end[1] - pj[1] - ny * c.height,
                end[2] - pj[2] - nz * c.lz,
            ];
            let miss = miss.iter().map(|m| m * m).sum::<f64>().sqrt();
            if miss.is_nan() || miss > IMAGE_TOLERANCE {
                return Err(TileError::Branch {
                    pair: index,
                    i: pair.i,
                    j: pair.j,
                    miss,
                });
            }
            let kf = k as i64;
            let copy_of = |m: f64| (m as i64).rem_euclid(kf) as usize;
            let tile_j = copy_of(nx) + k * (copy_of(ny) + k * copy_of(nz));
            let (first, second) = (tile_i * n + pair.i, tile_j * n + pair.j);
            out.pairs.push(if first < second {
                PairRecord {
                    i: first,
                    j: second,
                    ..pair.clone()
                }
            } else {
                // Seen from j: the branch, the tangential deflection and the relative rotation
                // change sign; the gap and its rate do not.
                let neg = |v: [f64; 3]| v.map(|x| -x);
                PairRecord {
                    i: second,
                    j: first,
                    gap: pair.gap,
                    delta_t: neg(pair.delta_t),
                    theta: neg(pair.theta),
                    branch: neg(pair.branch),
                    gap_rate: pair.gap_rate,
                    gap_secant: pair.gap_secant,
                }
            });
        }
    }
    Ok(out)
}
