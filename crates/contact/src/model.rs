//! The pair evaluators: a [`ContactModel`] trait with an associated state, implemented by the
//! cheap [`NormalModel`] and by the [`FullModel`] honouring the sliding and rotation switches.
//!
//! Both are small `Copy` structs used generically (static dispatch), so that a loop over pairs
//! written once, `fn step<M: ContactModel>(model: &M, ...)`, compiles to a normal-only kernel
//! that never touches tangential data when `M = NormalModel`.
//!
//! ## The update, in gap form
//!
//! The normal variable is the gap `h` (stored), not the deflection: `dh/dt = v_s . n` exactly
//! follows from the compatibility equations of `docs/model.md`, and `delta_n = r - (R_i + R_j) - h`
//! is then exactly compatible with the actual change of centre distance, whatever the particles
//! did during the step. The tangential deflection `delta_t` and the elastic rotation `theta`
//! are stored as vectors, carried with the pair's rotation.

use crate::error::ContactError;
use crate::linear::{StepLinearisation, StiffnessRows};
use crate::material::{Material, Modes};
use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Time-integration scheme of the pair state over one step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scheme {
    /// Forward Euler (the paper's): `h_{n+1} = h_n + dt v_n(state_n, geometry_n)`,
    /// `delta_t += dt (u_t - v_st)`, `theta += dt (Omega_j - Omega_i - w_s)`, all rates at the
    /// old state.
    #[default]
    Explicit,
    /// Backward Euler in the gap, `h_{n+1} = h_n + dt v_n(h_{n+1}, r_{n+1})`, solved by a
    /// safeguarded Newton method that keeps `h > 0`; then exact exponential relaxation of the
    /// linear tangential and rotational parts with rates frozen at the new normal state.
    Implicit,
}

impl Scheme {
    /// The lower-case name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Scheme::Explicit => "explicit",
            Scheme::Implicit => "implicit",
        }
    }
}

impl fmt::Display for Scheme {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Scheme {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "explicit" => Ok(Scheme::Explicit),
            "implicit" => Ok(Scheme::Implicit),
            other => Err(format!(
                "unknown scheme `{other}`: expected `explicit` or `implicit`"
            )),
        }
    }
}

/// What the caller knows about a pair at one instant.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Kinematics {
    /// Branch vector `l = X_j - X_i` (minimum image, computed by the caller).
    pub branch: Vector3<f64>,
    /// Radius `R_i`.
    pub radius_i: f64,
    /// Radius `R_j`.
    pub radius_j: f64,
    /// Velocity `V_i`.
    pub velocity_i: Vector3<f64>,
    /// Velocity `V_j`, including the Lees-Edwards image shift when `j` is an image.
    pub velocity_j: Vector3<f64>,
    /// Spin `Omega_i` (ignored when rotation is off).
    pub spin_i: Vector3<f64>,
    /// Spin `Omega_j` (ignored when rotation is off).
    pub spin_j: Vector3<f64>,
}

impl Kinematics {
    /// A pair at rest: given branch and radii, zero velocities and spins.
    pub fn at_rest(branch: Vector3<f64>, radius_i: f64, radius_j: f64) -> Self {
        Kinematics {
            branch,
            radius_i,
            radius_j,
            velocity_i: Vector3::zeros(),
            velocity_j: Vector3::zeros(),
            spin_i: Vector3::zeros(),
            spin_j: Vector3::zeros(),
        }
    }

    /// The same pair seen from the other particle: `i` and `j` exchanged, `l -> -l`.
    pub fn swapped(&self) -> Self {
        Kinematics {
            branch: -self.branch,
            radius_i: self.radius_j,
            radius_j: self.radius_i,
            velocity_i: self.velocity_j,
            velocity_j: self.velocity_i,
            spin_i: self.spin_j,
            spin_j: self.spin_i,
        }
    }

    /// The same pair after a rigid rotation `Q` of the whole configuration: every vector rotated.
    pub fn rotated(&self, rotation: &Rotation3<f64>) -> Self {
        Kinematics {
            branch: rotation * self.branch,
            velocity_i: rotation * self.velocity_i,
            velocity_j: rotation * self.velocity_j,
            spin_i: rotation * self.spin_i,
            spin_j: rotation * self.spin_j,
            ..*self
        }
    }

    /// Relative velocity of the particles' material at the interaction point (`docs/model.md`),
    /// `u = V_j - V_i - (R_i Omega_i + R_j Omega_j) x n`.
    #[inline(always)]
    pub fn contact_velocity(&self, n: &Vector3<f64>) -> Vector3<f64> {
        self.velocity_j
            - self.velocity_i
            - (self.spin_i * self.radius_i + self.spin_j * self.radius_j).cross(n)
    }
}

/// Everything the pair law gives at one state (`docs/model.md` units; `i` is the first particle).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PairResponse {
    /// Centre distance `r = |l|`.
    pub r: f64,
    /// Unit normal `n = l / r` (from `i` to `j`).
    pub normal: Vector3<f64>,
    /// Gap `h = r - (R_i + R_j) - delta_n`.
    pub h: f64,
    /// Normal deflection `delta_n = delta . n` (tension positive).
    pub delta_n: f64,
    /// Size of the force-transmitting region `a = sqrt(d_ij (h + |delta_n|))`.
    pub a: f64,
    /// Elastic stiffness `k = a E`.
    pub k: f64,
    /// Rotational stiffness `k_r = a^3 E`.
    pub k_r: f64,
    /// Poiseuille (normal) friction `zeta = (3/2) pi eta a^4 / h^3`.
    pub zeta: f64,
    /// Couette (sliding) friction `lambda = pi eta a^2 / h`.
    pub lambda: f64,
    /// Twist friction (about `n`), the `n n` eigenvalue of `W`: `a^2 lambda`.
    pub w_twist: f64,
    /// Rolling friction (about axes normal to `n`), the other eigenvalue of `W`: `a^2 zeta`.
    pub w_roll: f64,
    /// Steric force scale `F_conf = P d_ij^2`.
    pub f_conf: f64,
    /// Direct steric repulsion `F_dir = F_conf (h/h0)^(-alpha)` (along `n`, pushing apart).
    pub f_dir: f64,
    /// Elastic deflection `delta = delta_n n + delta_t`.
    pub delta: Vector3<f64>,
    /// Elastic relative rotation `theta`.
    pub theta: Vector3<f64>,
    /// Relative velocity of the surfaces `v_s = Z^-1 (k delta + F_dir n)`.
    pub v_s: Vector3<f64>,
    /// Relative spin of the surfaces `w_s = W^-1 (k_r theta)`.
    pub w_s: Vector3<f64>,
    /// `d delta / dt = u - v_s` (co-rotational; tangential part zero with sliding off).
    pub delta_rate: Vector3<f64>,
    /// `d theta / dt = Omega_j - Omega_i - w_s` (zero with rotation off).
    pub theta_rate: Vector3<f64>,
    /// Force on `i`: `F_i = +k delta`.
    pub force_i: Vector3<f64>,
    /// Force on `j`: `F_j = -k delta`.
    pub force_j: Vector3<f64>,
    /// Torque on `i`: `T_i = c_i x F_i + k_r theta`, `c_i = R_i n`.
    pub torque_i: Vector3<f64>,
    /// Torque on `j`: `T_j = c_j x F_j - k_r theta`, `c_j = -R_j n`.
    pub torque_j: Vector3<f64>,
    /// Dissipation rate `v_s . Z . v_s + w_s . W . w_s >= 0`.
    pub dissipation: f64,
    /// Stored elastic energy `1/2 k |delta|^2 + 1/2 k_r |theta|^2`.
    pub elastic_energy: f64,
    /// Stored steric energy `F_conf h0/(alpha-1) (h/h0)^(1-alpha) = F_dir h / (alpha-1)`.
    pub steric_energy: f64,
    /// Power of the stiffness change, `1/2 dk/dt |delta|^2 + 1/2 dk_r/dt |theta|^2`, with
    /// `da/dt = d_ij (dh/dt + sign(delta_n) d delta_n/dt) / (2a)`.
    pub stiffness_power: f64,
}

impl PairResponse {
    /// Gap rate `dh/dt = v_s . n`.
    pub fn gap_rate(&self) -> f64 {
        self.v_s.dot(&self.normal)
    }

    /// Normal elastic force `k delta_n` (tension positive).
    pub fn elastic_normal_force(&self) -> f64 {
        self.k * self.delta_n
    }

    /// Viscous force `Z v_s` (equal to `k delta + F_dir n` by the balance).
    pub fn viscous_force(&self) -> Vector3<f64> {
        self.z_tensor() * self.v_s
    }

    /// Viscous torque `W w_s` (equal to `k_r theta`).
    pub fn viscous_torque(&self) -> Vector3<f64> {
        self.w_tensor() * self.w_s
    }

    /// Friction tensor `Z = zeta n n + lambda (I - n n)`.
    pub fn z_tensor(&self) -> Matrix3<f64> {
        let nn = self.normal * self.normal.transpose();
        nn * self.zeta + (Matrix3::identity() - nn) * self.lambda
    }

    /// Friction tensor `W = a^2 (lambda n n + zeta (I - n n))` (twist Couette-like, rolling
    /// Poiseuille-like, as in the paper's Fig. 5 caption).
    pub fn w_tensor(&self) -> Matrix3<f64> {
        let nn = self.normal * self.normal.transpose();
        nn * self.w_twist + (Matrix3::identity() - nn) * self.w_roll
    }

    /// Power the pair receives from the particles, `k delta . u + k_r theta . (Omega_j - Omega_i)`
    /// `= -(F_i . V_i + F_j . V_j + T_i . Omega_i + T_j . Omega_j)`.
    pub fn power_from_particles(&self, kin: &Kinematics) -> f64 {
        -(self.force_i.dot(&kin.velocity_i)
            + self.force_j.dot(&kin.velocity_j)
            + self.torque_i.dot(&kin.spin_i)
            + self.torque_j.dot(&kin.spin_j))
    }

    /// Quick finiteness probe over the outputs, then the first culprit by name.
    #[inline(always)]
    fn check_finite(self, dt: f64) -> Result<Self, ContactError> {
        let probe = self.f_dir
            + self.zeta
            + self.v_s.sum()
            + self.w_s.sum()
            + self.delta_rate.sum()
            + self.theta_rate.sum()
            + self.force_i.sum()
            + self.torque_i.sum()
            + self.torque_j.sum()
            + self.dissipation
            + self.stiffness_power
            + self.steric_energy;
        if probe.is_finite() {
            return Ok(self);
        }
        let named: [(&'static str, f64); 12] = [
            ("F_dir", self.f_dir),
            ("zeta", self.zeta),
            ("v_s", self.v_s.sum()),
            ("w_s", self.w_s.sum()),
            ("delta_rate", self.delta_rate.sum()),
            ("theta_rate", self.theta_rate.sum()),
            ("force", self.force_i.sum()),
            ("torque_i", self.torque_i.sum()),
            ("torque_j", self.torque_j.sum()),
            ("dissipation", self.dissipation),
            ("stiffness_power", self.stiffness_power),
            ("steric_energy", self.steric_energy),
        ];
        let (quantity, value) = named
            .into_iter()
            .find(|(_, v)| !v.is_finite())
            .unwrap_or(("sum of outputs", probe));
        Err(ContactError::NonFinite {
            quantity,
            value,
            h: self.h,
            delta_n: self.delta_n,
            r: self.r,
            dt,
        })
    }
}

/// What a pair law's update computes, from which [`ResponseParts::assemble`] builds the
/// [`PairResponse`]: the one place where a response is put together, for every law and
/// update (the fields are those of [`PairResponse`], plus `a2 = a^2` and the law's
/// `1 / (alpha - 1)`).
pub(crate) struct ResponseParts {
    pub(crate) r: f64,
    pub(crate) normal: Vector3<f64>,
    pub(crate) h: f64,
    pub(crate) delta_n: f64,
    pub(crate) a: f64,
    /// `a^2`.
    pub(crate) a2: f64,
    pub(crate) k: f64,
    pub(crate) zeta: f64,
    pub(crate) lambda: f64,
    pub(crate) f_conf: f64,
    pub(crate) f_dir: f64,
    pub(crate) delta: Vector3<f64>,
    pub(crate) theta: Vector3<f64>,
    pub(crate) v_s: Vector3<f64>,
    pub(crate) w_s: Vector3<f64>,
    pub(crate) delta_rate: Vector3<f64>,
    pub(crate) theta_rate: Vector3<f64>,
    pub(crate) force_i: Vector3<f64>,
    pub(crate) torque_i: Vector3<f64>,
    pub(crate) torque_j: Vector3<f64>,
    pub(crate) dissipation: f64,
    pub(crate) elastic_energy: f64,
    pub(crate) stiffness_power: f64,
    /// `1 / (alpha - 1)` of the steric law.
    pub(crate) inv_alpha_m1: f64,
}

impl ResponseParts {
    /// The response: `k_r = k a^2`, `w_twist = a^2 lambda`, `w_roll = a^2 zeta`,
    /// `F_j = -F_i`, the steric energy `F_dir h / (alpha - 1)`; checked finite (the error
    /// names the first culprit, with the step `dt`).
    #[inline(always)]
    pub(crate) fn assemble(self, dt: f64) -> Result<PairResponse, ContactError> {
        PairResponse {
            r: self.r,
            normal: self.normal,
            h: self.h,
            delta_n: self.delta_n,
            a: self.a,
            k: self.k,
            k_r: self.k * self.a2,
            zeta: self.zeta,
            lambda: self.lambda,
            w_twist: self.a2 * self.lambda,
            w_roll: self.a2 * self.zeta,
            f_conf: self.f_conf,
            f_dir: self.f_dir,
            delta: self.delta,
            theta: self.theta,
            v_s: self.v_s,
            w_s: self.w_s,
            delta_rate: self.delta_rate,
            theta_rate: self.theta_rate,
            force_i: self.force_i,
            force_j: -self.force_i,
            torque_i: self.torque_i,
            torque_j: self.torque_j,
            dissipation: self.dissipation,
            elastic_energy: self.elastic_energy,
            steric_energy: self.f_dir * self.h * self.inv_alpha_m1,
            stiffness_power: self.stiffness_power,
        }
        .check_finite(dt)
    }
}

/// The stored state of one pair.
pub trait PairState:
    Copy + fmt::Debug + PartialEq + Send + Sync + Serialize + DeserializeOwned + 'static
{
    /// Gap `h` (the normal state variable).
    fn gap(&self) -> f64;
    /// Branch vector `l` of the last update.
    fn branch(&self) -> Vector3<f64>;
    /// Gap rate `dh/dt` of the last implicit update (0 after any other).
    fn gap_rate(&self) -> f64;
    /// The state with its gap set to `gap` (`d`), all else kept: where a multistep scheme
    /// starts the gap update of a step (the second-order overdamped step's `h_n + a dt s_n`).
    fn with_gap(&self, gap: f64) -> Self;
    /// Normal deflection at the last update, `delta_n = |l| - (R_i + R_j) - h`.
    fn delta_n(&self, radius_sum: f64) -> f64 {
        self.branch().norm() - radius_sum - self.gap()
    }
    /// The state seen with `i` and `j` exchanged: `l -> -l`, `delta -> -delta`,
    /// `theta -> -theta`, gap unchanged.
    fn swapped(&self) -> Self;
    /// The state after a rigid rotation `Q` of the configuration (every vector rotated).
    fn rotated(&self, rotation: &Rotation3<f64>) -> Self;
}

/// A pair law with its own state type (HOOMD-style evaluator, static dispatch).
pub trait ContactModel: Copy + fmt::Debug + Send + Sync {
    /// Per-pair state.
    type State: PairState;

    /// The material.
    fn material(&self) -> &Material;

    /// Which modes are modelled.
    fn modes(&self) -> Modes;

    /// Whether the pair interacts: `r - (R_i + R_j) < cutoff` (for entering and leaving).
    fn in_cutoff(&self, kin: &Kinematics) -> bool {
        self.material()
            .within_cutoff(kin.branch.norm(), kin.radius_i, kin.radius_j)
    }

    /// A fresh state for a pair entering the cut-off: zero deflection, `h = r - (R_i + R_j)`,
    /// branch = current `l`. Errors if `h <= 0` or the inputs are degenerate.
    fn new_state(&self, kin: &Kinematics) -> Result<Self::State, ContactError>;

    /// Forces, torques and all pair quantities at `state`, without updating it. If `kin.branch`
    /// differs from the state's, the gap is held (the liquid cannot move instantly) and the
    /// stored vectors are carried with the rotation from the old normal to the new one.
    fn evaluate(&self, state: &Self::State, kin: &Kinematics)
    -> Result<PairResponse, ContactError>;

    /// Advances `state` over `dt` to the new geometry and kinematics `kin` with `scheme`, then
    /// returns the response at the new state. On error the state is left unchanged.
    fn advance(
        &self,
        state: &mut Self::State,
        kin: &Kinematics,
        dt: f64,
        scheme: Scheme,
    ) -> Result<PairResponse, ContactError>;

    /// Gershgorin row sums of the pair's stiffness over a step of `dt` at the response `r`
    /// (radii `R_i`, `R_j`): [`crate::linear::stiffness_rows`] with this law's modes and
    /// steric exponent.
    #[inline]
    fn stiffness_rows(
        &self,
        r: &PairResponse,
        radius_i: f64,
        radius_j: f64,
        dt: f64,
    ) -> StiffnessRows {
        crate::linear::stiffness_rows(
            r,
            radius_i,
            radius_j,
            self.modes(),
            self.material().alpha,
            dt,
        )
    }

    /// The pair's forces and torques per relative velocity and spin over a step of `dt` taken
    /// with `scheme`, at the response `r` at the step's end: [`crate::linear::linearise`] with
    /// this law's modes and steric exponent.
    #[inline]
    fn linearise(&self, r: &PairResponse, dt: f64, scheme: Scheme) -> StepLinearisation {
        crate::linear::linearise(r, self.modes(), self.material().alpha, dt, scheme)
    }
}

/// State of the normal-only model: the gap and the branch of the last update (no tangential
/// storage).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct NormalState {
    /// Gap `h`.
    pub gap: f64,
    /// Branch vector `l` of the last update.
    pub branch: Vector3<f64>,
    /// Gap rate `dh/dt` found by the last implicit update (0 after any other): the next
    /// implicit update starts its Newton solve at `h + dt gap_rate` ([`Scheme::Implicit`]).
    /// It changes where the solve starts, not the root it converges to.
    #[serde(default)]
    pub gap_rate: f64,
}

impl PairState for NormalState {
    fn gap(&self) -> f64 {
        self.gap
    }
    fn branch(&self) -> Vector3<f64> {
        self.branch
    }
    fn gap_rate(&self) -> f64 {
        self.gap_rate
    }
    fn with_gap(&self, gap: f64) -> Self {
        NormalState { gap, ..*self }
    }
    fn swapped(&self) -> Self {
        NormalState {
            gap: self.gap,
            branch: -self.branch,
            gap_rate: self.gap_rate,
        }
    }
    fn rotated(&self, rotation: &Rotation3<f64>) -> Self {
        NormalState {
            gap: self.gap,
            branch: rotation * self.branch,
            gap_rate: self.gap_rate,
        }
    }
}

/// State of the full model: gap, tangential deflection, elastic rotation, branch.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FullState {
    /// Gap `h`.
    pub gap: f64,
    /// Tangential deflection `delta_t` (normal to the branch; zero with sliding off).
    pub delta_t: Vector3<f64>,
    /// Elastic relative rotation `theta` (zero with rotation off).
    pub theta: Vector3<f64>,
    /// Branch vector `l` of the last update.
    pub branch: Vector3<f64>,
    /// Gap rate `dh/dt` found by the last implicit update (0 after any other): the next
    /// implicit update starts its Newton solve at `h + dt gap_rate` ([`Scheme::Implicit`]).
    /// It changes where the solve starts, not the root it converges to.
    #[serde(default)]
    pub gap_rate: f64,
}

impl FullState {
    /// Full deflection `delta = delta_n n + delta_t` at the last update.
    pub fn delta(&self, radius_sum: f64) -> Vector3<f64> {
        let r = self.branch.norm();
        self.branch * ((r - radius_sum - self.gap) / r) + self.delta_t
    }
}

impl PairState for FullState {
    fn gap(&self) -> f64 {
        self.gap
    }
    fn branch(&self) -> Vector3<f64> {
        self.branch
    }
    fn gap_rate(&self) -> f64 {
        self.gap_rate
    }
    fn with_gap(&self, gap: f64) -> Self {
        FullState { gap, ..*self }
    }
    fn swapped(&self) -> Self {
        FullState {
            gap: self.gap,
            delta_t: -self.delta_t,
            theta: -self.theta,
            branch: -self.branch,
            gap_rate: self.gap_rate,
        }
    }
    fn rotated(&self, rotation: &Rotation3<f64>) -> Self {
        FullState {
            gap: self.gap,
            delta_t: rotation * self.delta_t,
            theta: rotation * self.theta,
            branch: rotation * self.branch,
            gap_rate: self.gap_rate,
        }
    }
}
