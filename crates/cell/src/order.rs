//! A cache-friendly particle order (Morton / Z-order of the wrapped positions).
//!
//! Pair identities are particle indices, so the crate never reorders particles itself. A
//! caller that numbers its particles once in this order (packing creation, scene load) makes
//! every pair loop touch memory nearly sequentially: see docs/parts/performance-cell.md for the
//! effect at N = 1e5.

use nalgebra::Vector3;

use crate::cell::Cell;
use crate::error::CellError;

/// Spreads the low 21 bits of `v` to every third bit (Morton encoding helper).
#[inline]
fn spread(v: u64) -> u64 {
    let mut x = v & 0x1f_ffff;
    x = (x | (x << 32)) & 0x1f_0000_0000_ffff;
    x = (x | (x << 16)) & 0x1f_0000_ff00_00ff;
    x = (x | (x << 8)) & 0x100f_00f0_0f00_f00f;
    x = (x | (x << 4)) & 0x10c3_0c30_c30c_30c3;
    x = (x | (x << 2)) & 0x1249_2492_4924_9249;
    x
}

/// Permutation `order` such that particle `order[k]` should become particle `k`: positions
/// sorted by the Morton code of their grid cell (grid spacing about `bin`, wrapped positions),
/// ties by index, so the result is deterministic. `bin` is a length (`1.0` = one diameter
/// works well). Fails on a non-finite position or a non-positive `bin`.
pub fn spatial_order(
    cell: &Cell,
    positions: &[Vector3<f64>],
    bin: f64,
) -> Result<Vec<usize>, CellError> {
    crate::error::positive("bin", bin)?;
    let lengths = cell.lengths();
    let cells = lengths.map(|l| (l / bin).floor().clamp(1.0, 2_097_151.0));
    let mut keyed = Vec::with_capacity(positions.len());
    for (i, p) in positions.iter().enumerate() {
        let mut w = *p;
        cell.wrap_position(&mut w)
            .map_err(|_| CellError::BadPosition {
                index: Some(i),
                position: [p.x, p.y, p.z],
            })?;
        let c = |a: usize| ((w[a] / lengths[a] * cells[a]) as u64).min(cells[a] as u64 - 1);
        let code = spread(c(0)) | (spread(c(1)) << 1) | (spread(c(2)) << 2);
        keyed.push((code, i));
    }
    keyed.sort_unstable();
    Ok(keyed.into_iter().map(|(_, i)| i).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_interleaves_bits() {
        assert_eq!(spread(0b1), 0b1);
        assert_eq!(spread(0b11), 0b1001);
        assert_eq!(spread(0b101), 0b1_000_001);
        assert_eq!(spread(0x1f_ffff).count_ones(), 21);
    }

    #[test]
    fn order_is_a_permutation_that_groups_neighbours() {
        let cell = Cell::new(8.0, 8.0, 8.0, 1.5).unwrap();
        // Particles on a grid listed in a scrambled order.
        let mut xs = Vec::new();
        for k in 0..512usize {
            let m = (k * 97) % 512;
            xs.push(Vector3::new(
                (m % 8) as f64 + 0.5,
                ((m / 8) % 8) as f64 + 0.5,
                (m / 64) as f64 + 0.5,
            ));
        }
        let order = spatial_order(&cell, &xs, 1.0).unwrap();
        let mut seen = order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..512).collect::<Vec<_>>());
        // Consecutive particles in Morton order are close on average, unlike the input order.
        let mean_step = |idx: &[usize]| {
            idx.windows(2)
                .map(|w| cell.min_image(&xs[w[0]], &xs[w[1]]).l.norm())
                .sum::<f64>()
                / 511.0
        };
        let before = mean_step(&(0..512).collect::<Vec<_>>());
        let after = mean_step(&order);
        assert!(after < 1.6 && before > 3.0, "mean step {before} -> {after}");
        assert!(spatial_order(&cell, &xs, 0.0).is_err());
    }
}
