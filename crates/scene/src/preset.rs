//! Named numerics presets: the single place where the values of `faithful` and `fast` live.
//!
//! A preset fixes the four *numerical* choices of a scene: the particle scheme, the contact-state
//! scheme, the time step `dt / t_M` and the Verlet-list skin. It never touches the physics (the
//! cut-off, the material, the modes): those are the scene's own keys.

use serde::{Deserialize, Serialize};

/// Integration scheme of the particles' Newton equations (positions, velocities, spins).
///
/// Twin of `softdyn_integrator::ParticleScheme`, on purpose: this one is the scene file's
/// (`numerics.particle_scheme`, its names and serde form), and the scene crate is the file
/// format, independent of the physics crates (it depends on none of them). The conversion is
/// `softdyn_experiment::particle_scheme` (`crates/experiment/src/simulation.rs`); a variant
/// added to one enum must be added to the other and to that `match`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ParticleScheme {
    /// The paper's predictor-corrector (Gear) scheme; carries higher time derivatives in its
    /// state (`ParticleRecord::higher_derivatives`).
    Gear,
    /// Velocity Verlet; no extra state.
    Verlet,
    /// Velocity Verlet with stiffness-scaled inertia: in the kicks, a particle's mass and
    /// moment of inertia are raised where its pairs' stiffness over one step would put
    /// `omega dt` above 1.6 (Verlet's limit is 2); elsewhere they are the true ones. It lifts
    /// the limit that the spins set on `dt` (`J = m d^2/10` turned by tangential springs at
    /// arm `R`). No extra state.
    Scaled,
    /// Massless particles: no Newton equation; the velocities (and spins) at every
    /// step are those that balance every particle's forces and torques, with the cell's rates
    /// set by the same balance of the applied stresses. Valid with `material.ti = 0` only
    /// (and `ti = 0` only with it); no inertial limit on `dt`. No extra state.
    Overdamped,
}

impl ParticleScheme {
    /// The scheme's name as in a scene file and on the command line (`numerics.particle_scheme`).
    pub fn name(self) -> &'static str {
        match self {
            ParticleScheme::Gear => "gear",
            ParticleScheme::Verlet => "verlet",
            ParticleScheme::Scaled => "scaled",
            ParticleScheme::Overdamped => "overdamped",
        }
    }
}

/// Update of the per-pair contact states (`delta`, `theta`), `docs/model.md`, Eq. (B2).
///
/// Twin of `softdyn_contact::Scheme`, on purpose: this one is the scene file's
/// (`numerics.contact_scheme`, its names and serde form), and the scene crate is the file
/// format, independent of the physics crates (it depends on none of them). The conversion is
/// `softdyn_experiment::contact_scheme` (`crates/experiment/src/simulation.rs`); a variant
/// added to one enum must be added to the other and to that `match`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ContactScheme {
    /// The paper's explicit (forward Euler) update, stable for `dt <~ t_M`.
    Explicit,
    /// An implicit update of the stiff spring-gap series element, meant for `dt >> t_M`.
    Implicit,
}

impl ContactScheme {
    /// The scheme's name as in a scene file and on the command line (`numerics.contact_scheme`).
    pub fn name(self) -> &'static str {
        match self {
            ContactScheme::Explicit => "explicit",
            ContactScheme::Implicit => "implicit",
        }
    }
}

/// Name of a numerics preset, the scene key `numerics.preset`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    /// The paper's numerics: Gear particles, explicit contacts, `dt = t_M / 5` ([`FAITHFUL`]).
    Faithful,
    /// The cheapest robust settings whose Delta stays within 2 % of `faithful` ([`FAST`],
    /// measured in `docs/accuracy.md`).
    Fast,
    /// Massless particles ([`OVERDAMPED`]): the overdamped scheme, implicit contacts,
    /// `dt = 100 t_M`; needs `material.ti = 0` (`docs/accuracy.md`).
    Overdamped,
    /// Massless particles with the adaptive step ([`ADAPTIVE`]): the overdamped scheme,
    /// implicit contacts, the step set by a local error estimate (`numerics.tolerance`); needs
    /// `material.ti = 0` (`docs/accuracy.md`).
    Adaptive,
    /// No preset: the scene's own `particle_scheme`, `contact_scheme`, `dt_over_tm`, `skin`,
    /// `tolerance`.
    Custom,
}

impl Preset {
    /// The numerics this preset prescribes, or `None` for [`Preset::Custom`].
    pub fn values(self) -> Option<NumericsPreset> {
        match self {
            Preset::Faithful => Some(FAITHFUL),
            Preset::Fast => Some(FAST),
            Preset::Overdamped => Some(OVERDAMPED),
            Preset::Adaptive => Some(ADAPTIVE),
            Preset::Custom => None,
        }
    }

    /// The preset's name as written in a scene file (`"faithful"`, `"fast"`, `"custom"`).
    pub fn name(self) -> &'static str {
        match self {
            Preset::Faithful => "faithful",
            Preset::Fast => "fast",
            Preset::Overdamped => "overdamped",
            Preset::Adaptive => "adaptive",
            Preset::Custom => "custom",
        }
    }
}

/// The numerical choices a preset fixes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NumericsPreset {
    /// Particle integration scheme.
    pub particle_scheme: ParticleScheme,
    /// Contact-state update scheme.
    pub contact_scheme: ContactScheme,
    /// Time step over the Maxwell time, `dt / t_M` with `t_M = eta / E = kappa / (3 pi)`.
    pub dt_over_tm: f64,
    /// Verlet-list skin, a length in units of `d`.
    pub skin: f64,
    /// The adaptive step's tolerance (`numerics.tolerance`; `None`: a fixed step).
    pub tolerance: Option<f64>,
}

/// The paper's numerics (its Appendix B): predictor-corrector particles, explicit (Euler) contact
/// states, `dt = t_M / 5`. The paper has no neighbour list, so the skin (which only changes the
/// cost, never the result, when lists are rebuilt in time) is our choice: `0.1 d`.
pub const FAITHFUL: NumericsPreset = NumericsPreset {
    particle_scheme: ParticleScheme::Gear,
    contact_scheme: ContactScheme::Explicit,
    dt_over_tm: 0.2,
    skin: 0.1,
    tolerance: None,
};

/// The `fast` preset: the stiffness-scaled Verlet ([`ParticleScheme::Scaled`]), the `implicit`
/// contact update, `dt = 40 t_M` (200x fewer steps than faithful), skin 0.15 d.
///
/// Why `40 t_M`: at N = 1000 (`tau = 0.5`, all modes) it keeps Delta within 0.3 % of a stand-in for
/// [`FAITHFUL`] (Gear, implicit, `5 t_M`) in both regimes (`h0 = 5e-2` and `2e-3`), where `60 t_M`
/// moves it by up to 0.45 % (`docs/accuracy.md` has the comparison). Why the scaled scheme: plain
/// Verlet fails at `20 t_M` already, the spins, `J = m d^2/10` turned by the tangential springs at
/// arm `R`, oscillating with `omega dt > 2`. The scaled kick masses lift that limit but change the
/// inertia, so an inertial transient (a small cell falling onto a half-empty packing) fails earlier
/// than with the physical masses: `fast` is for quasi-static scenes, and a run records where it was
/// not (`inertial_transient` in `run.json`; `docs/accuracy.md`).
/// Resumes are bit-identical (the checkpoint carries the kick inertia). Change the numbers
/// HERE only: scene loading, overrides and [`Scene::demo`](crate::Scene::demo) read them
/// from this constant (the default scene text only refers to it by name).
pub const FAST: NumericsPreset = NumericsPreset {
    particle_scheme: ParticleScheme::Scaled,
    contact_scheme: ContactScheme::Implicit,
    dt_over_tm: 40.0,
    skin: 0.15,
    tolerance: None,
};

/// The `overdamped` preset, for massless particles (`material.ti = 0`: bubbles,
/// droplets, soft colloids): the overdamped particle scheme (force balance at every step),
/// the `implicit` contact update, `dt = 100 t_M` (2.5x fewer steps than [`FAST`]; the pair
/// update's accuracy, not inertia, bounds it: `docs/accuracy.md`), skin 0.15 d. Converged at
/// `h0 = 5e-2` (every reading within 0.3 % of a `30 t_M` run); in the Hertz regime it is not
/// (at `h0 = 2e-3` the rate-rise readings come 2-3.5 % late).
pub const OVERDAMPED: NumericsPreset = NumericsPreset {
    particle_scheme: ParticleScheme::Overdamped,
    contact_scheme: ContactScheme::Implicit,
    dt_over_tm: 100.0,
    skin: 0.15,
    tolerance: None,
};

/// The `adaptive` preset, for massless particles (`material.ti = 0`): the overdamped particle
/// scheme and implicit contacts of [`OVERDAMPED`], the step set at every step by the local error
/// estimate of `docs/model.md`, "The adaptive step", at the tolerance `1e-4` (of a particle's
/// displacement in `d`, of the strain), from a first step of `100 t_M` up to
/// `numerics.dt_max_over_tm`; skin 0.15 d.
pub const ADAPTIVE: NumericsPreset = NumericsPreset {
    particle_scheme: ParticleScheme::Overdamped,
    contact_scheme: ContactScheme::Implicit,
    dt_over_tm: 100.0,
    skin: 0.15,
    tolerance: Some(1e-4),
};
