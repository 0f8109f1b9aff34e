//! Errors of the cell and of the neighbour search, as values with a Display naming what failed.

use std::fmt;

/// A side of the periodic box.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    /// `Lx`, the flow direction.
    X,
    /// `H` (= `Ly`), the gradient direction.
    Y,
    /// `Lz`, the vorticity direction.
    Z,
}

impl fmt::Display for Side {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Side::X => "Lx (flow, x)",
            Side::Y => "H (gradient, y)",
            Side::Z => "Lz (vorticity, z)",
        })
    }
}

/// Everything that can go wrong in `softdyn-cell`.
#[derive(Clone, Debug, PartialEq)]
pub enum CellError {
    /// A scalar parameter is NaN or infinite.
    NonFinite {
        /// Which parameter.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A parameter that must be strictly positive is not.
    NotPositive {
        /// Which parameter.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A parameter that must be non-negative is negative.
    Negative {
        /// Which parameter.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A side of the box is too short for every pair to have a single nearest image:
    /// each side must exceed `2 * reach`, `reach = d_max + cutoff + skin`.
    BoxTooSmall {
        /// The offending side.
        side: Side,
        /// Its length.
        length: f64,
        /// The required minimum, `2 * reach` (the side must be strictly longer).
        required: f64,
        /// `reach = d_max + cutoff + skin`.
        reach: f64,
    },
    /// The positions and radii slices have different lengths.
    LengthMismatch {
        /// Number of positions.
        positions: usize,
        /// Number of radii.
        radii: usize,
    },
    /// More particles than a `u32` pair index can name.
    TooManyParticles {
        /// Number of particles given.
        count: usize,
    },
    /// A particle's position has a NaN or infinite coordinate, or lies absurdly far outside the cell.
    BadPosition {
        /// Particle index (`None` for a single position passed on its own).
        index: Option<usize>,
        /// The offending position `[x, y, z]`.
        position: [f64; 3],
    },
    /// A particle's radius is not a finite positive number.
    BadRadius {
        /// Particle index.
        index: usize,
        /// The offending radius.
        radius: f64,
    },
    /// The neighbour search needs a larger reach than the cell was validated for.
    ReachExceedsCell {
        /// `d_max + cutoff + skin` of the particles and list parameters.
        needed: f64,
        /// The reach the cell was built with.
        cell_reach: f64,
    },
    /// A Verlet list was given a different number of particles than it was built for.
    ListSizeMismatch {
        /// Particles the list was built for.
        list: usize,
        /// Particles given now.
        given: usize,
    },
    /// The Verlet list misses a pair that is within the interaction range (a stale list).
    StaleList {
        /// First particle of the missing pair (`i < j`).
        i: usize,
        /// Second particle of the missing pair.
        j: usize,
        /// Centre distance of the pair (minimum image).
        distance: f64,
        /// Interaction range of the pair, `R_i + R_j + cutoff`.
        range: f64,
    },
}

impl fmt::Display for CellError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CellError::NonFinite { what, value } => {
                write!(f, "{what} must be finite, got {value}")
            }
            CellError::NotPositive { what, value } => {
                write!(f, "{what} must be > 0, got {value}")
            }
            CellError::Negative { what, value } => {
                write!(f, "{what} must be >= 0, got {value}")
            }
            CellError::BoxTooSmall {
                side,
                length,
                required,
                reach,
            } => write!(
                f,
                "cell side {side} = {length} is too short: each side must exceed \
                 2 * (d_max + cutoff + skin) = 2 * {reach} = {required} so that every pair has a \
                 single nearest image"
            ),
            CellError::LengthMismatch { positions, radii } => write!(
                f,
                "{positions} positions but {radii} radii: one radius per particle is required"
            ),
            CellError::TooManyParticles { count } => write!(
                f,
                "{count} particles exceed the u32 pair index range ({})",
                u32::MAX
            ),
            CellError::BadPosition { index, position } => {
                match index {
                    Some(i) => write!(f, "particle {i} has position ")?,
                    None => write!(f, "position ")?,
                }
                write!(
                    f,
                    "[{}, {}, {}]: coordinates must be finite and within 1e6 box lengths of the box",
                    position[0], position[1], position[2]
                )
            }
            CellError::BadRadius { index, radius } => write!(
                f,
                "particle {index} has radius {radius}: radii must be finite and > 0"
            ),
            CellError::ReachExceedsCell { needed, cell_reach } => write!(
                f,
                "the neighbour search needs reach d_max + cutoff + skin = {needed}, but the cell \
                 was validated for reach {cell_reach}: build the cell with a reach >= {needed}"
            ),
            CellError::ListSizeMismatch { list, given } => write!(
                f,
                "the Verlet list was built for {list} particles but {given} were given"
            ),
            CellError::StaleList {
                i,
                j,
                distance,
                range,
            } => write!(
                f,
                "stale Verlet list: pair ({i}, {j}) is at centre distance {distance} <= \
                 R_i + R_j + cutoff = {range} but is not in the list (it should have been rebuilt)"
            ),
        }
    }
}

impl std::error::Error for CellError {}

/// `Ok(x)` if `x` is finite, else [`CellError::NonFinite`].
pub(crate) fn finite(what: &'static str, x: f64) -> Result<f64, CellError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(CellError::NonFinite { what, value: x })
    }
}

/// `Ok(x)` if `x` is finite and `> 0`.
pub(crate) fn positive(what: &'static str, x: f64) -> Result<f64, CellError> {
    finite(what, x)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(CellError::NotPositive { what, value: x })
    }
}

/// `Ok(x)` if `x` is finite and `>= 0`.
pub(crate) fn non_negative(what: &'static str, x: f64) -> Result<f64, CellError> {
    finite(what, x)?;
    if x >= 0.0 {
        Ok(x)
    } else {
        Err(CellError::Negative { what, value: x })
    }
}
