//! softdyn-integrator: Newton's equations for the particles, the contact state of every pair,
//! and the Lees-Edwards cell driven by the applied stresses (`docs/model.md`; equations in
//! `docs/model.md`, "Integrator" and "The cell").
//!
//! - [`Particles`]: positions, **peculiar** velocities `v' = V - u_hom(X)`, spins, radii,
//!   masses, inertias.
//! - [`System`]: particles + cell + pair states keyed by the neighbour list's stable pair
//!   identities `(i, j)`, generic over the pair law ([`softdyn_contact::ContactModel`]), with
//!   [`System::step`] (Gear predictor-corrector or velocity Verlet, [`ParticleScheme`]).
//! - [`CellDrive`], [`ShearStress`]: constant normal stress `P` and shear stress `tau(t)`.
//! - [`Observables`]: the Love-Weber stress (contact and kinetic parts), energies, strain.
//! - [`ExternalForces`]: optional external forces `F_ext,i(t)` on the particles
//!   ([`System::set_external_forces`]).
//!
//! Pair forces are evaluated in parallel (rayon) and reduced serially in the sorted pair order,
//! so the result is bit-identical whatever the thread count and whenever the neighbour list is
//! rebuilt. A failed step ([`StepError`]) restores the last good state.
#![warn(missing_docs)]
#![forbid(unsafe_code)]

mod drive;
mod error;
mod external;
mod particles;
mod system;

pub use drive::{CellDrive, ShearStress};
pub use error::{StepError, StepErrorKind};
pub use external::ExternalForces;
pub use particles::Particles;
pub use system::{
    BALANCE_PER_TOLERANCE, BalanceStats, Continuation, EnergyLedger, GearHistory, KickInertia,
    MultistepHistory, Numerics, OVERDAMPED_DRAG, OVERDAMPED_LOOSE_TOLERANCE,
    OVERDAMPED_MAX_ITERATIONS, OVERDAMPED_TOLERANCE, Observables, OverdampedOrder, ParticleScheme,
    StepControl, StepControlState, StoredPair, System,
};
