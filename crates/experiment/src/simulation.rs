//! A [`System`] built from a scene, with the pair law chosen by the scene's modes.

use crate::error::ExperimentError;
use nalgebra::Vector3;
use softdyn_cell::{Cell, NeighbourParams, PairId};
use softdyn_contact::{FullModel, Material, Modes, NormalModel, Scheme};
use softdyn_integrator::{
    CellDrive, Continuation, Numerics, Observables, OverdampedOrder, ParticleScheme, Particles,
    StepControl, StepControlState, StepError, StoredPair, System,
};
use softdyn_scene::{ContactScheme, Scene, StepControlRecord};

/// Response time of the stress-controlled cell over the inertial time, `t_cell / t_i`
/// (`docs/model.md`, "The cell"): a perturbed height decays as `exp(-t/(2 t_cell))`, so the
/// cell answers within `2 t_cell = t_i / 2`.
pub const CELL_TIME_OVER_TI: f64 = 0.25;

/// The stress-controlled cell's response time with massless particles (the overdamped
/// scheme), in `t_St`: there the cell has no inertia and its rates are unknowns of the force
/// balance, `V (tau - sigma_xy) = xi_c gamma_dot`, `V (-sigma_yy - P) = xi_c epsilon_dot`,
/// with the regularising drag `xi_c = V P t_cell` (`docs/model.md`, "Overdamped particles"):
/// the stresses then differ from the applied ones by `P t_cell` times the strain rates,
/// `1e-4 P` at `gamma_dot = 0.1 / t_St`.
pub const OVERDAMPED_CELL_TIME: f64 = 1e-3;

/// The cell's response time `t_cell` of a scene: `CELL_TIME_OVER_TI t_i` with inertia, the
/// drag time [`OVERDAMPED_CELL_TIME`] with massless particles.
pub fn cell_time(scene: &Scene) -> f64 {
    if scene.numerics.particle_scheme == softdyn_scene::ParticleScheme::Overdamped {
        OVERDAMPED_CELL_TIME
    } else {
        CELL_TIME_OVER_TI * scene.material.ti
    }
}

/// A system whose pair law is the scene's: normal mode only when sliding and rotation are
/// both off (the cheap kernel), the full law otherwise.
#[derive(Clone, Debug)]
pub enum Simulation {
    /// Normal mode only.
    Normal(System<NormalModel>),
    /// Sliding and/or rotation modelled.
    Full(System<FullModel>),
}

/// Pair states in the form the two pair laws share: the full state (normal-only pairs have
/// zero tangential deflection and rotation).
pub type AnyPair = StoredPair<softdyn_contact::FullState>;

/// Calls `$body` with `$s` bound to the inner system, whatever the pair law.
macro_rules! with_system {
    ($sim:expr, $s:ident => $body:expr) => {
        match $sim {
            Simulation::Normal($s) => $body,
            Simulation::Full($s) => $body,
        }
    };
}

/// The pair-law material of a scene: `E = 1/kappa`, `eta = 1/(3 pi)`, `P = 1`, and the
/// scene's `h0`, `alpha`, cut-off.
pub fn material(scene: &Scene) -> Result<Material, ExperimentError> {
    let m = &scene.material;
    Material::new(
        1.0 / m.kappa,
        1.0 / (3.0 * std::f64::consts::PI),
        1.0,
        m.h0,
        m.alpha,
        scene.numerics.cutoff,
    )
    .map_err(|e| ExperimentError::Scene(format!("material: {e}")))
}

/// The integrator's particle scheme for a scene's.
pub fn particle_scheme(s: softdyn_scene::ParticleScheme) -> ParticleScheme {
    match s {
        softdyn_scene::ParticleScheme::Gear => ParticleScheme::Gear,
        softdyn_scene::ParticleScheme::Verlet => ParticleScheme::Verlet,
        softdyn_scene::ParticleScheme::Scaled => ParticleScheme::Scaled,
        softdyn_scene::ParticleScheme::Overdamped => ParticleScheme::Overdamped,
    }
}

/// The pair law's update scheme for a scene's contact scheme.
pub fn contact_scheme(s: ContactScheme) -> Scheme {
    match s {
        ContactScheme::Explicit => Scheme::Explicit,
        ContactScheme::Implicit => Scheme::Implicit,
    }
}

/// The integrator's numerics from a scene: schemes, `dt = dt_over_tm t_M`, cut-off, skin.
pub fn numerics(scene: &Scene) -> Result<Numerics, ExperimentError> {
    let n = &scene.numerics;
    Ok(Numerics {
        particle_scheme: particle_scheme(n.particle_scheme),
        contact_scheme: contact_scheme(n.contact_scheme),
        dt: scene.dt(),
        neighbours: NeighbourParams::new(n.cutoff, n.skin)
            .map_err(|e| ExperimentError::Scene(format!("numerics: {e}")))?,
        verify_list: false,
    })
}

/// The adaptive step of a scene (`None` without `numerics.tolerance`): the tolerance, and the
/// bounds of [`softdyn_scene::Numerics::adaptive_bounds_over_tm`] in `t_St`.
pub fn step_control(scene: &Scene) -> Option<StepControl> {
    let tolerance = scene.numerics.tolerance?;
    let (min, max) = scene.numerics.adaptive_bounds_over_tm()?;
    let tm = scene.material.t_m();
    Some(StepControl {
        tolerance,
        dt_min: min * tm,
        dt_max: max * tm,
    })
}

/// The cell drive of a scene at constant normal stress `P = 1`, with the shear stress `shear`
/// (or the shear rate held when `None`).
pub fn drive(scene: &Scene, shear: Option<softdyn_integrator::ShearStress>) -> CellDrive {
    CellDrive {
        pressure: Some(1.0),
        shear,
        response_time: cell_time(scene),
    }
}

/// The scene's mode switches.
pub fn modes(scene: &Scene) -> Modes {
    Modes {
        sliding: scene.modes.sliding,
        rotation: scene.modes.rotation,
    }
}

fn to_normal(p: &AnyPair) -> StoredPair<softdyn_contact::NormalState> {
    StoredPair {
        id: p.id,
        state: softdyn_contact::NormalState {
            gap: p.state.gap,
            branch: p.state.branch,
            gap_rate: p.state.gap_rate,
        },
    }
}

fn to_full(p: &StoredPair<softdyn_contact::NormalState>) -> AnyPair {
    StoredPair {
        id: p.id,
        state: softdyn_contact::FullState {
            gap: p.state.gap,
            delta_t: Vector3::zeros(),
            theta: Vector3::zeros(),
            branch: p.state.branch,
            gap_rate: p.state.gap_rate,
        },
    }
}

impl Simulation {
    /// Builds the system for `scene` from particles, cell, drive, numerics and pair states
    /// (tangential parts dropped when the scene models the normal mode only).
    pub fn build(
        scene: &Scene,
        particles: Particles,
        cell: Cell,
        drive: CellDrive,
        numerics: Numerics,
        pairs: Vec<AnyPair>,
        continuation: Option<Continuation>,
    ) -> Result<Simulation, ExperimentError> {
        let material = material(scene)?;
        let modes = modes(scene);
        let contact = |e: softdyn_contact::ContactError| ExperimentError::Scene(e.to_string());
        Ok(if !modes.sliding && !modes.rotation {
            let model = NormalModel::new(material).map_err(contact)?;
            let pairs = pairs.iter().map(to_normal).collect();
            Simulation::Normal(System::with_pairs(
                model,
                particles,
                cell,
                drive,
                numerics,
                pairs,
                continuation,
            )?)
        } else {
            let model = FullModel::new(material, modes).map_err(contact)?;
            Simulation::Full(System::with_pairs(
                model,
                particles,
                cell,
                drive,
                numerics,
                pairs,
                continuation,
            )?)
        })
    }

    /// One time step.
    pub fn step(&mut self) -> Result<(), StepError> {
        with_system!(self, s => s.step())
    }

    /// Observables at the current state.
    pub fn observables(&self) -> Observables {
        with_system!(self, s => *s.observables())
    }

    /// Simulated time.
    pub fn time(&self) -> f64 {
        with_system!(self, s => s.time())
    }

    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        with_system!(self, s => s.step_count())
    }

    /// The particles.
    pub fn particles(&self) -> &Particles {
        with_system!(self, s => &s.particles)
    }

    /// The total force on each particle at the current state (pair and external forces, in
    /// `P d^2`).
    pub fn forces(&self) -> &[Vector3<f64>] {
        with_system!(self, s => s.forces())
    }

    /// The cell.
    pub fn cell(&self) -> &Cell {
        with_system!(self, s => s.cell())
    }

    /// Mutable cell (to set rates).
    pub fn cell_mut(&mut self) -> &mut Cell {
        with_system!(self, s => s.cell_mut())
    }

    /// The cell drive.
    pub fn drive(&self) -> CellDrive {
        with_system!(self, s => s.drive)
    }

    /// Mutable cell drive.
    pub fn drive_mut(&mut self) -> &mut CellDrive {
        with_system!(self, s => &mut s.drive)
    }

    /// The numerics in use.
    pub fn numerics(&self) -> Numerics {
        with_system!(self, s => *s.numerics())
    }

    /// The interacting pairs, in the shared full form.
    pub fn pairs(&self) -> Vec<AnyPair> {
        match self {
            Simulation::Normal(s) => s.pairs().iter().map(to_full).collect(),
            Simulation::Full(s) => s.pairs(),
        }
    }

    /// Calls `visit(id, gap h, branch l)` for every interacting pair, in `(i, j)` order, without
    /// allocating (`h` in `d`; the branch of the pair's last update).
    pub fn for_each_pair_gap(&self, mut visit: impl FnMut(PairId, f64, &Vector3<f64>)) {
        match self {
            Simulation::Normal(s) => s.for_each_pair(|id, st| visit(id, st.gap, &st.branch)),
            Simulation::Full(s) => s.for_each_pair(|id, st| visit(id, st.gap, &st.branch)),
        }
    }

    /// The neighbour list's pairs in slot order, sorted by `(i, j)` (interacting or within the
    /// skin), and the list's generation: slots stay valid while the generation does not change.
    pub fn listed_pairs(&self) -> (&[PairId], u64) {
        with_system!(self, s => (s.listed_pairs(), s.list_generation()))
    }

    /// Calls `visit(k, gap)` for each `slots[k]`: the gap `h` (in `d`) of the listed pair in that
    /// slot of [`Simulation::listed_pairs`] if it interacts, `None` if it does not or if the
    /// slot is `None`.
    pub fn for_each_slot_gap(
        &self,
        slots: &[Option<usize>],
        mut visit: impl FnMut(usize, Option<f64>),
    ) {
        with_system!(self, s => {
            for (k, slot) in slots.iter().enumerate() {
                visit(k, slot.and_then(|j| s.pair_state_in_slot(j)).map(|t| t.gap));
            }
        })
    }

    /// What the force balance of the overdamped scheme took (zeros with the inertial schemes;
    /// counts since this system was built).
    pub fn balance_stats(&self) -> softdyn_integrator::BalanceStats {
        with_system!(self, s => s.balance_stats())
    }

    /// Sets the time stepping of `scene`: the order of the massless step (`numerics.order`)
    /// and the adaptive step (`numerics.tolerance`; a fixed step without one), from the state
    /// `saved` of a checkpoint or, without it, from the first step.
    pub fn set_step_control(
        &mut self,
        scene: &Scene,
        saved: Option<StepControlRecord>,
    ) -> Result<(), ExperimentError> {
        let control = step_control(scene);
        let state = saved.map(|r| StepControlState {
            dt: r.dt,
            last_dt: r.last_dt,
            last_error: r.last_error,
            accepted: r.accepted,
            rejected: r.rejected,
            failed: r.failed,
        });
        let order = match scene.numerics.order {
            Some(2) => OverdampedOrder::Second,
            _ => OverdampedOrder::First,
        };
        with_system!(self, s => s.set_overdamped_order(order))?;
        with_system!(self, s => s.set_step_control(control, state))?;
        Ok(())
    }

    /// The adaptive step's state in a checkpoint's form (`None` with a fixed step).
    pub fn step_control_record(&self) -> Option<StepControlRecord> {
        with_system!(self, s => s.step_control()).map(|(_, s)| StepControlRecord {
            dt: s.dt,
            last_dt: s.last_dt,
            last_error: s.last_error,
            accepted: s.accepted,
            rejected: s.rejected,
            failed: s.failed,
        })
    }

    /// The last accepted step (`t_St`): the fixed `numerics.dt` or the adaptive step's last.
    pub fn last_dt(&self) -> f64 {
        with_system!(self, s => s.last_dt())
    }

    /// Restart data.
    pub fn continuation(&self) -> Continuation {
        with_system!(self, s => s.continuation())
    }

    /// The pair law's material.
    pub fn material(&self) -> Material {
        match self {
            Simulation::Normal(s) => *softdyn_contact::ContactModel::material(s.model()),
            Simulation::Full(s) => *softdyn_contact::ContactModel::material(s.model()),
        }
    }
}
