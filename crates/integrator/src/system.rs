//! The system and its time step: particles, pair states keyed by the neighbour list, the cell.

use crate::drive::CellDrive;
use crate::error::{StepError, StepErrorKind};
use crate::external::ExternalForces;
use crate::particles::Particles;
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use softdyn_cell::{Cell, CellError, NeighbourParams, PairId, VerletList, match_pairs};
use softdyn_contact::{
    ContactError, ContactModel, Kinematics, PairResponse, Scheme, StiffnessRows,
};

mod adaptive;
mod backup;
mod build;
mod gear;
mod motion;
mod multistep;
mod overdamped;
mod pairs;
mod verlet;
use adaptive::Adaptive;
pub use adaptive::{StepControl, StepControlState};
use backup::Backup;
use multistep::Multistep;
pub use multistep::{MultistepHistory, OverdampedOrder};
pub use overdamped::{
    BALANCE_PER_TOLERANCE, BalanceStats, OVERDAMPED_DRAG, OVERDAMPED_LOOSE_TOLERANCE,
    OVERDAMPED_MAX_ITERATIONS, OVERDAMPED_TOLERANCE,
};
use overdamped::{OverdampedWork, PairLin};
use pairs::{Incidence, Slot, Tracked};
use verlet::ScaledWork;

/// How particle positions, velocities and spins are advanced.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ParticleScheme {
    /// Gear predictor-corrector (the paper's): 4 values for translation, 3 for spins.
    Gear,
    /// Velocity Verlet (kick-drift-kick).
    Verlet,
    /// Velocity Verlet with stiffness-scaled inertia (`scaled`): each particle's
    /// mass and moment of inertia in the kicks are raised, where needed, to
    /// `dt^2 S / THETA^2` ([`SCALED_THETA`]), `S` the Gershgorin row sum of the pairs'
    /// stiffness over one step, so that no linearised mode has `omega dt` above
    /// [`SCALED_THETA`] (velocity Verlet's limit is 2). A particle whose pairs are soft enough
    /// keeps its true `m` and `J` (the step is then plain Verlet's). The physical masses
    /// are kept everywhere else (kinetic energy, kinetic stress). It lifts the limit set by
    /// the spins (`J = m d^2 / 10`, turned by tangential springs at arm `R`).
    Scaled,
    /// Massless particles (`docs/model.md`, "Overdamped particles"): no Newton
    /// equation; at every step the peculiar velocities (and the spins, when rotation is
    /// modelled) and the driven cell rates are those for which every particle's force and
    /// torque balance, `F_i(t + dt) + F_ext,i(t + dt) - xi_i v'_i = 0`, holds at the end of the
    /// step (with the implicit pair update), solved by Newton's method over the pair network
    /// with preconditioned conjugate gradients ([`OVERDAMPED_TOLERANCE`]). Masses and inertias
    /// are not used (they may be zero).
    Overdamped,
}

/// The bound on `omega dt` of the [`ParticleScheme::Scaled`] kicks of the spins and the cell
/// (velocity Verlet is stable below 2).
pub const SCALED_THETA: f64 = 1.6;

/// The Gershgorin bound on the translational `omega dt` above which
/// [`ParticleScheme::Scaled`] raises a particle's mass in the kicks. Its translational bound
/// overestimates the true `omega` by about 1.6x in the paper's packings (all modes: measured
/// unstable from about 28 t_M at `h0 = 5e-2`, where the bound reads 3.2), and a heavier
/// particle changes the creep (`docs/accuracy.md`: mass scaling at 1.6 moved Delta by
/// +0.22 % at 20 t_M, spin and cell scaling by nothing measurable), so the masses are raised
/// only as a safety net, where the bound passes 2.8.
pub const SCALED_THETA_TRANSLATION: f64 = 2.8;

/// Numerical parameters of a run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Numerics {
    /// Particle scheme.
    pub particle_scheme: ParticleScheme,
    /// Contact-state update of the pair law.
    pub contact_scheme: Scheme,
    /// Time step `dt` (units of `t_St`); usually `dt_over_tm * t_M`.
    pub dt: f64,
    /// Cut-off and Verlet skin.
    pub neighbours: NeighbourParams,
    /// Check the Verlet list against a brute-force search at every step (tests only: O(N^2)).
    pub verify_list: bool,
}

/// Integrated energy bookkeeping since the start of the run (units `P d^3`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EnergyLedger {
    /// `integral of sum (v_s.Z.v_s + w_s.W.w_s) dt` (trapezoidal in time).
    pub dissipated: f64,
    /// `integral of sum 1/2 (dk/dt |delta|^2 + dk_r/dt |theta|^2) dt`, summed per step as
    /// `1/2 (k_{n+1} - k_n)(|delta_n|^2 + |delta_{n+1}|^2)/2` (and the same for `k_r`, `theta`).
    pub stiffness_work: f64,
    /// Stored energy of pairs that left the cut-off minus the stored (steric) energy that
    /// entering pairs brought in with their fresh states.
    pub cutoff_loss: f64,
}

/// Macroscopic observables at the current state.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Observables {
    /// Time (units of `t_St`).
    pub time: f64,
    /// Nominal shear strain `gamma`.
    pub strain: f64,
    /// Shear rate `gamma_dot`.
    pub gamma_dot: f64,
    /// Cell height `H`.
    pub height: f64,
    /// Height rate `H_dot`.
    pub h_dot: f64,
    /// Internal stress tensor `sigma` (tension positive, `docs/model.md`), contact + kinetic.
    pub sigma: Matrix3<f64>,
    /// Kinetic energy of the peculiar motion.
    pub kinetic_energy: f64,
    /// Stored energy: elastic `1/2 k |delta|^2 + 1/2 k_r |theta|^2` plus steric.
    pub stored_energy: f64,
    /// Dissipation rate (sum over pairs).
    pub dissipation_rate: f64,
    /// Number of interacting pairs (within the cut-off).
    pub pairs: usize,
}

/// Gear predictor-corrector history (scaled derivatives are kept unscaled here).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GearHistory {
    /// Accelerations `a_i = d v'/dt`.
    pub acceleration: Vec<Vector3<f64>>,
    /// Third derivatives `b_i = d a/dt`.
    pub jerk: Vec<Vector3<f64>>,
    /// Spin rates `d Omega/dt`.
    pub spin_rate: Vec<Vector3<f64>>,
    /// Second derivatives of the spins.
    pub spin_rate2: Vec<Vector3<f64>>,
}

/// A Soft Dynamics system with the pair law `M` (static dispatch: the normal-only model
/// compiles to a kernel that never touches tangential state).
#[derive(Clone, Debug)]
pub struct System<M: ContactModel> {
    model: M,
    /// The particles.
    pub particles: Particles,
    cell: Cell,
    /// What drives the cell.
    pub drive: CellDrive,
    numerics: Numerics,
    time: f64,
    step: u64,
    list: VerletList,
    states: Vec<Option<Tracked<M::State>>>,
    force: Vec<Vector3<f64>>,
    torque: Vec<Vector3<f64>>,
    /// External forces hook and its values at the current time (empty when there is none).
    external: Option<ExternalForces>,
    external_force: Vec<Vector3<f64>>,
    gear: GearHistory,
    contact_stress: Matrix3<f64>,
    last: Observables,
    ledger: EnergyLedger,
    slots: Vec<Slot>,
    /// The pair states a step writes (double buffer of `states`, swapped in at the commit,
    /// so that a step neither copies the states into its backup nor out of its slots).
    next_states: Vec<Option<Tracked<M::State>>>,
    /// Whether this step has swapped `states` and `next_states` (undone on failure).
    swapped: bool,
    /// The list's pairs per particle (rebuilt with the list).
    incidence: Incidence,
    /// Whether this step rebuilt the list, the old list and states being in the backup.
    list_stashed: bool,
    backup: Option<Box<Backup<M::State>>>,
    /// Work of [`ParticleScheme::Scaled`]: the pairs' Gershgorin rows and the kick masses.
    scaled: ScaledWork,
    /// Rate of an artificial drag on the peculiar velocities and the spins (0: none), for the
    /// preparation's compaction ([`System::set_velocity_damping`]).
    damping: f64,
    /// Buffer of the parallel drift.
    scratch: Vec<Vector3<f64>>,
    /// Per candidate pair, its linearised response over one step
    /// ([`ParticleScheme::Overdamped`]; unused otherwise).
    lin: Vec<PairLin>,
    /// Buffers, drag and statistics of the force balance ([`ParticleScheme::Overdamped`]).
    od: OverdampedWork,
    /// The adaptive step's bounds and state (`None`: the fixed `numerics.dt`).
    adaptive: Option<Adaptive>,
    /// The order of the overdamped scheme and the second order's history.
    multistep: Multistep,
    /// Time and step count of the state in the backup.
    backup_time: f64,
    backup_step: u64,
}

/// From this many particles on, the per-particle loops of a step (kicks, drift, wrap) run in
/// parallel too (below it a parallel dispatch costs more than the loop).
const PARALLEL_PARTICLES: usize = 4096;

/// A pair state with its identity, for saving and restoring.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StoredPair<S> {
    /// The pair `(i, j)`, `i < j`.
    pub id: PairId,
    /// Its state.
    pub state: S,
}

/// Everything a bit-exact restart needs beyond particles, cell and pair states.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Continuation {
    /// Time.
    pub time: f64,
    /// Step count.
    pub step: u64,
    /// Forces on the particles at the current state.
    pub force: Vec<Vector3<f64>>,
    /// Torques at the current state.
    pub torque: Vec<Vector3<f64>>,
    /// Gear history.
    pub gear: GearHistory,
    /// Contact part of the stress at the current state (times `-V`: `sum f (x) l`).
    pub contact_stress: Matrix3<f64>,
    /// Energy ledger.
    pub ledger: EnergyLedger,
    /// The kick inertia of [`ParticleScheme::Scaled`] at the current state (`None` for the
    /// other schemes): computed from the pair responses of the last step's update, which an
    /// evaluation at the saved state reproduces only to round-off, so a bit-exact restart
    /// takes it from here.
    #[serde(default)]
    pub kick: Option<KickInertia>,
    /// The second-order overdamped step's history ([`OverdampedOrder::Second`]; `None` with
    /// the first order or before its first step).
    #[serde(default)]
    pub multistep: Option<MultistepHistory>,
    /// Of the second-order step, each pair's gap secant rate over the last step (`d / t_St`),
    /// sorted by pair; empty otherwise.
    #[serde(default)]
    pub gap_secants: Vec<(PairId, f64)>,
}

/// The masses and moments of inertia of [`ParticleScheme::Scaled`]'s kicks (`m`, `J` of each
/// particle, in units of the particles' own, and the cell's kick mass), saved for a restart.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KickInertia {
    /// Per particle, the mass of its kicks, `max(m, dt^2 S_m / THETA_T^2)`.
    pub mass: Vec<f64>,
    /// Per particle, the moment of inertia of its kicks, `max(J, dt^2 S_J / THETA^2)`.
    pub inertia: Vec<f64>,
    /// The cell's mass in its kicks, `max(M, dt^2 S_cell / THETA^2)`.
    pub cell_mass: f64,
}

fn finite3(v: &Vector3<f64>) -> bool {
    v.x.is_finite() && v.y.is_finite() && v.z.is_finite()
}

impl<M: ContactModel> System<M> {
    fn fail(&self, pair: Option<(usize, usize)>, kind: StepErrorKind) -> StepError {
        let tm = self.model.material().maxwell_time();
        StepError {
            time: self.time,
            step: self.step,
            pair,
            dt: (self.numerics.dt, self.numerics.dt / tm),
            kind,
        }
    }

    /// The pair law.
    pub fn model(&self) -> &M {
        &self.model
    }
    /// The cell.
    pub fn cell(&self) -> &Cell {
        &self.cell
    }
    /// Mutable access to the cell (e.g. to set its rates); the neighbour list is checked at
    /// the next step.
    pub fn cell_mut(&mut self) -> &mut Cell {
        &mut self.cell
    }
    /// Numerical parameters.
    pub fn numerics(&self) -> &Numerics {
        &self.numerics
    }
    /// Time (units of `t_St`).
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Number of steps taken.
    pub fn step_count(&self) -> u64 {
        self.step
    }
    /// Pair forces on the particles at the current state (`sum over pairs`; the external
    /// forces are in [`System::external_forces`]).
    pub fn forces(&self) -> &[Vector3<f64>] {
        &self.force
    }
    /// Torques on the particles at the current state.
    pub fn torques(&self) -> &[Vector3<f64>] {
        &self.torque
    }

    /// External forces `F_ext,i(t)` at the current time (empty when none are applied).
    /// [`System::forces`] holds the pair forces only.
    pub fn external_forces(&self) -> &[Vector3<f64>] {
        &self.external_force
    }

    /// Applies (or with `None` removes) external forces `F_ext,i(t)` on the particles
    /// (see [`ExternalForces`]). They are evaluated now, at the current time, and from then on
    /// with the pair forces at the end of every step (at `t_{n+1}`). The Gear history's
    /// acceleration is reset to the new total acceleration `(F_i + F_ext,i)/m_i - L v'_i`.
    /// Errors (and changes nothing) if a force is not finite at the current time.
    pub fn set_external_forces(
        &mut self,
        external: Option<ExternalForces>,
    ) -> Result<(), StepError> {
        let n = self.particles.len();
        match external {
            None => {
                self.external = None;
                self.external_force.clear();
            }
            Some(e) => {
                let values: Vec<Vector3<f64>> = (0..n).map(|i| e.at(self.time, i)).collect();
                if let Some(i) = values.iter().position(|f| !finite3(f)) {
                    return Err(StepError::setup(format!(
                        "external force on particle {i} at t = {} is not finite: {:?}",
                        self.time, values[i]
                    )));
                }
                self.external_force = values;
                self.external = Some(e);
            }
        }
        if self.numerics.particle_scheme != ParticleScheme::Overdamped {
            for i in 0..n {
                let v = self.particles.velocity[i];
                self.gear.acceleration[i] = self.acceleration(i, &v);
            }
        }
        Ok(())
    }
    /// An artificial drag on the particles: every step multiplies the peculiar velocities and
    /// the spins by `exp(-rate dt)` (Verlet schemes: by `exp(-rate dt/2)` after each half-kick;
    /// Gear: after the corrector). `rate` in `1/t_St`; 0 (the default) switches it off. It is
    /// not part of the model: it removes kinetic energy (not in the [`EnergyLedger`]) and
    /// biases no static state (it vanishes at rest), for a preparation that only needs to
    /// reach one (`softdyn_packing`'s compaction). Not saved in [`Continuation`]. Errors on a
    /// negative or non-finite rate.
    pub fn set_velocity_damping(&mut self, rate: f64) -> Result<(), StepError> {
        if !(rate.is_finite() && rate >= 0.0) {
            return Err(StepError::setup(format!(
                "velocity damping rate {rate} must be finite and >= 0"
            )));
        }
        self.damping = rate;
        Ok(())
    }

    /// The drag rate of [`System::set_velocity_damping`].
    pub fn velocity_damping(&self) -> f64 {
        self.damping
    }

    /// Observables at the current state.
    pub fn observables(&self) -> &Observables {
        &self.last
    }
    /// Energy bookkeeping since the start.
    pub fn ledger(&self) -> &EnergyLedger {
        &self.ledger
    }
    /// How many times the neighbour list was built.
    pub fn list_builds(&self) -> u64 {
        self.list.builds()
    }

    /// The interacting pairs and their states, sorted by `(i, j)`.
    pub fn pairs(&self) -> Vec<StoredPair<M::State>> {
        self.list
            .pairs()
            .iter()
            .zip(&self.states)
            .filter_map(|(id, s)| {
                s.map(|t| StoredPair {
                    id: *id,
                    state: t.state,
                })
            })
            .collect()
    }

    /// The neighbour list's pairs, sorted by `(i, j)`: the interacting ones and those within
    /// the skin. Slot `k` of this slice is slot `k` of [`System::pair_state_in_slot`].
    pub fn listed_pairs(&self) -> &[PairId] {
        self.list.pairs()
    }

    /// [`VerletList::generation`] of the neighbour list: the slots of
    /// [`System::listed_pairs`] stay valid while it does not change.
    pub fn list_generation(&self) -> u64 {
        self.list.generation()
    }

    /// The state of the listed pair in slot `k`, if it interacts (within the cut-off).
    #[inline]
    pub fn pair_state_in_slot(&self, k: usize) -> Option<&M::State> {
        self.states.get(k)?.as_ref().map(|t| &t.state)
    }

    /// Calls `visit(id, state)` for every interacting pair (within the cut-off), in `(i, j)`
    /// order, without allocating: the per-step pass of observers such as the shear run's
    /// tracking of the initially load-bearing pairs.
    pub fn for_each_pair(&self, mut visit: impl FnMut(PairId, &M::State)) {
        for (id, s) in self.list.pairs().iter().zip(&self.states) {
            if let Some(t) = s {
                visit(*id, &t.state);
            }
        }
    }

    /// What a bit-exact restart needs besides particles, cell and pairs.
    pub fn continuation(&self) -> Continuation {
        Continuation {
            time: self.time,
            step: self.step,
            force: self.force.clone(),
            torque: self.torque.clone(),
            gear: self.gear.clone(),
            contact_stress: self.contact_stress,
            ledger: self.ledger,
            kick: (self.numerics.particle_scheme == ParticleScheme::Scaled
                && !self.scaled.kick.mass.is_empty())
            .then(|| self.scaled.kick.clone()),
            multistep: self.multistep.history.clone(),
            gap_secants: self
                .list
                .pairs()
                .iter()
                .zip(&self.states)
                .filter_map(|(id, t)| Some((*id, t.as_ref()?.gap_secant?)))
                .collect(),
        }
    }

    /// One time step with the scene's particle scheme: of the fixed `numerics.dt`, or of the
    /// adaptive step's choosing ([`System::set_step_control`]). On error the state is restored
    /// to what it was before the step and the error names the time, pair and values.
    pub fn step(&mut self) -> Result<(), StepError> {
        if self.adaptive.is_some() {
            self.step_adaptive()
        } else {
            self.step_fixed()?;
            self.accept_multistep();
            Ok(())
        }
    }

    /// One step of `numerics.dt`, undone on error.
    fn step_fixed(&mut self) -> Result<(), StepError> {
        self.save_backup();
        let time_before = self.time;
        let step_before = self.step;
        self.backup_time = time_before;
        self.backup_step = step_before;
        let result = match self.numerics.particle_scheme {
            ParticleScheme::Verlet | ParticleScheme::Scaled => self.step_verlet(),
            ParticleScheme::Gear => self.step_gear(),
            ParticleScheme::Overdamped => self.step_overdamped(),
        };
        if let Err(mut e) = result {
            self.restore_backup();
            self.time = time_before;
            self.step = step_before;
            e.time = time_before;
            e.step = step_before;
            // The backup holds forces, torques, stress, observables and the energy ledger too:
            // a failure after the pair commit (a non-finite velocity, the cell's last kick)
            // leaves nothing of the failed step behind.
            return Err(e);
        }
        Ok(())
    }

    /// Runs `steps` steps (stops at the first error).
    pub fn run(&mut self, steps: u64) -> Result<(), StepError> {
        for _ in 0..steps {
            self.step()?;
        }
        Ok(())
    }
}
