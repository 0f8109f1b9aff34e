//! The only place where our nalgebra types meet parry's glam types (`DVec3`, `Aabb`).
//!
//! Kept hand-written and tiny so that a parry or glam upgrade touches one file.

use nalgebra::Vector3;
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::Vector;

/// The cube `[c - half, c + half]^3` as a parry [`Aabb`].
#[inline]
pub(crate) fn cube(c: &Vector3<f64>, half: f64) -> Aabb {
    Aabb::new(
        Vector::new(c.x - half, c.y - half, c.z - half),
        Vector::new(c.x + half, c.y + half, c.z + half),
    )
}
