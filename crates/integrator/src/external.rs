//! External forces on the particles (body forces, a pull on chosen particles).

use nalgebra::Vector3;
use std::fmt;
use std::sync::Arc;

/// An external force field `F_ext,i(t)` on the particles (units `P d^2`), given as a function
/// of the time `t` (units of `t_St`) and the particle index `i`.
///
/// It enters the translation equation next to the pair forces,
/// `m_i dv'_i/dt = F_i + F_ext,i(t) - m_i L v'_i`, and does not enter the Love-Weber stress
/// (it is not an interaction between particles). The integrator evaluates it whenever it
/// evaluates the pair forces, at the same time: at the end of each step, at `t_{n+1}`.
/// Cloning shares the function (`Arc`).
#[derive(Clone)]
pub struct ExternalForces(Arc<dyn Fn(f64, usize) -> Vector3<f64> + Send + Sync>);

impl ExternalForces {
    /// Wraps `f(t, i) -> F_ext,i(t)`.
    pub fn new(f: impl Fn(f64, usize) -> Vector3<f64> + Send + Sync + 'static) -> Self {
        ExternalForces(Arc::new(f))
    }

    /// `F_ext,i(t)`.
    #[inline]
    pub fn at(&self, t: f64, i: usize) -> Vector3<f64> {
        (self.0)(t, i)
    }
}

impl fmt::Debug for ExternalForces {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("ExternalForces(<fn(t, i)>)")
    }
}
