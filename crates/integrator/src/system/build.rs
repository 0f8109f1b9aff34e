//! Construction and validation of a [`System`]: the inputs checked, the neighbour list built,
//! the stored pair states matched to it, the forces evaluated once, a continuation applied.

use super::*;

impl<M: ContactModel> System<M> {
    /// A system at time 0 with no pair deflected yet: pairs within the cut-off start with
    /// a fresh state (zero deflection); forces are evaluated once.
    pub fn new(
        model: M,
        particles: Particles,
        cell: Cell,
        drive: CellDrive,
        numerics: Numerics,
    ) -> Result<Self, StepError> {
        Self::with_pairs(model, particles, cell, drive, numerics, Vec::new(), None)
    }

    /// A system with the given pair states (sorted or not; pairs outside the cut-off are
    /// dropped, missing pairs within it start fresh) and, for a bit-exact restart, the
    /// [`Continuation`] saved with them.
    pub fn with_pairs(
        model: M,
        mut particles: Particles,
        cell: Cell,
        drive: CellDrive,
        numerics: Numerics,
        pairs: Vec<StoredPair<M::State>>,
        continuation: Option<Continuation>,
    ) -> Result<Self, StepError> {
        let n = particles.len();
        check_inputs(&model, &particles, &drive, &numerics)?;
        cell.wrap_positions(&mut particles.position)
            .map_err(|e| Self::cell_error_at(0.0, 0, &numerics, e))?;
        let list = VerletList::build(
            &cell,
            &particles.position,
            &particles.radius,
            numerics.neighbours,
        )
        .map_err(|e| Self::cell_error_at(0.0, 0, &numerics, e))?;
        let states = matched_states(list.pairs(), pairs);
        let zero = vec![Vector3::zeros(); n];
        let mut system = System {
            model,
            particles,
            cell,
            drive,
            numerics,
            time: 0.0,
            step: 0,
            list,
            states,
            force: zero.clone(),
            torque: zero.clone(),
            external: None,
            external_force: Vec::new(),
            gear: GearHistory {
                acceleration: zero.clone(),
                jerk: zero.clone(),
                spin_rate: zero.clone(),
                spin_rate2: zero,
            },
            contact_stress: Matrix3::zeros(),
            last: Observables {
                time: 0.0,
                strain: 0.0,
                gamma_dot: 0.0,
                height: 0.0,
                h_dot: 0.0,
                sigma: Matrix3::zeros(),
                kinetic_energy: 0.0,
                stored_energy: 0.0,
                dissipation_rate: 0.0,
                pairs: 0,
            },
            ledger: EnergyLedger::default(),
            slots: Vec::new(),
            next_states: Vec::new(),
            swapped: false,
            incidence: Incidence::default(),
            list_stashed: false,
            backup: None,
            scaled: ScaledWork::new(drive.mass()),
            damping: 0.0,
            scratch: Vec::new(),
            lin: Vec::new(),
            od: OverdampedWork::default(),
            adaptive: None,
            multistep: Multistep::default(),
            backup_time: 0.0,
            backup_step: 0,
        };
        // Forces at the initial state: evaluate (no update) every pair in range.
        system.evaluate_pairs(None)?;
        system.commit_pairs();
        if let Some(c) = continuation {
            system.continue_from(c)?;
        } else if system.numerics.particle_scheme != ParticleScheme::Overdamped {
            // The Gear history starts from the accelerations at the initial state,
            // `a = F/m - L v'` (what the corrector stores), `dOmega/dt = T/J`.
            for i in 0..n {
                let v = system.particles.velocity[i];
                system.gear.acceleration[i] = system.acceleration(i, &v);
                system.gear.spin_rate[i] = system.torque[i] / system.particles.inertia[i];
            }
        }
        system.refresh_observables();
        Ok(system)
    }

    /// Takes over the time, step count, forces, Gear history, stress, ledger and (scaled
    /// scheme) kick inertias of a saved state, for a bit-exact restart. Errors (naming the
    /// mismatch) when its arrays do not match the particles.
    fn continue_from(&mut self, c: Continuation) -> Result<(), StepError> {
        let n = self.particles.len();
        if c.force.len() != n
            || c.torque.len() != n
            || c.gear.acceleration.len() != n
            || c.gear.jerk.len() != n
            || c.gear.spin_rate.len() != n
            || c.gear.spin_rate2.len() != n
        {
            return Err(StepError::setup(format!(
                "continuation arrays do not match the {n} particles"
            )));
        }
        self.time = c.time;
        self.step = c.step;
        self.force = c.force;
        self.torque = c.torque;
        self.gear = c.gear;
        self.contact_stress = c.contact_stress;
        self.ledger = c.ledger;
        if let Some(k) = c.kick
            && self.numerics.particle_scheme == ParticleScheme::Scaled
        {
            if k.mass.len() != n || k.inertia.len() != n {
                return Err(StepError::setup(format!(
                    "continuation kick inertia does not match the {n} particles"
                )));
            }
            self.scaled.kick = k;
        }
        // The second-order step's history: kept only where the particles match (else the
        // next step is backward Euler), the gap secants matched to the listed pairs.
        self.multistep.history = c.multistep.filter(|h| h.secant.len() == n);
        for (id, secant) in &c.gap_secants {
            if let Ok(k) = self.list.pairs().binary_search(id)
                && let Some(t) = &mut self.states[k]
            {
                t.gap_secant = Some(*secant);
            }
        }
        Ok(())
    }

    pub(super) fn cell_error_at(
        time: f64,
        step: u64,
        numerics: &Numerics,
        e: CellError,
    ) -> StepError {
        StepError {
            time,
            step,
            pair: None,
            dt: (numerics.dt, 0.0),
            kind: StepErrorKind::Cell(e),
        }
    }
}

/// Checks what a system is built from before any work: particle arrays of one length, the
/// drive's parameters, a neighbour cut-off that covers the pair law's range, a finite positive
/// `dt`, and masses and inertias that the particle scheme can use. The message names the
/// field, the particle and the value.
fn check_inputs<M: ContactModel>(
    model: &M,
    particles: &Particles,
    drive: &CellDrive,
    numerics: &Numerics,
) -> Result<(), StepError> {
    let n = particles.len();
    let lens = [
        particles.velocity.len(),
        particles.spin.len(),
        particles.radius.len(),
        particles.mass.len(),
        particles.inertia.len(),
    ];
    if lens.iter().any(|&l| l != n) {
        return Err(StepError::setup(format!(
            "particle arrays differ in length: {n} positions, {lens:?} others"
        )));
    }
    drive.validate().map_err(StepError::setup)?;
    let material_cutoff = model.material().cutoff;
    let cutoff_ok = numerics.neighbours.cutoff >= material_cutoff;
    if !cutoff_ok {
        return Err(StepError::setup(format!(
            "neighbour cut-off {} is below the pair law's interaction cut-off {}: pairs \
             within the interaction range would be missed",
            numerics.neighbours.cutoff, material_cutoff
        )));
    }
    if !(numerics.dt.is_finite() && numerics.dt > 0.0) {
        return Err(StepError::setup(format!(
            "time step dt = {} must be finite and positive",
            numerics.dt
        )));
    }
    // Massless particles are valid with the overdamped scheme only (it never divides by
    // a mass); the inertial schemes need m, J > 0.
    let massless_ok = numerics.particle_scheme == ParticleScheme::Overdamped;
    for i in 0..n {
        let (m, j) = (particles.mass[i], particles.inertia[i]);
        let valid = if massless_ok {
            m >= 0.0 && j >= 0.0 && m.is_finite() && j.is_finite()
        } else {
            m > 0.0 && j > 0.0 && m.is_finite() && j.is_finite()
        };
        if !valid {
            let need = if massless_ok {
                "finite and >= 0"
            } else {
                "finite and positive (massless particles need the overdamped particle scheme)"
            };
            return Err(StepError::setup(format!(
                "particle {i}: mass {} and inertia {} must be {need}",
                particles.mass[i], particles.inertia[i]
            )));
        }
    }
    Ok(())
}

/// The stored pair states in the slots of the neighbour list's pairs `listed` (sorted), `None`
/// for a listed pair without one; stored pairs not listed are dropped.
fn matched_states<S: Copy>(
    listed: &[PairId],
    mut pairs: Vec<StoredPair<S>>,
) -> Vec<Option<Tracked<S>>> {
    pairs.sort_by_key(|p| p.id);
    let mut states = vec![None; listed.len()];
    let mut k = 0;
    for (slot, id) in states.iter_mut().zip(listed) {
        while k < pairs.len() && pairs[k].id < *id {
            k += 1;
        }
        if k < pairs.len() && pairs[k].id == *id {
            // Stiffnesses are filled in by the evaluation below.
            *slot = Some(Tracked {
                state: pairs[k].state,
                k: 0.0,
                delta_sq: 0.0,
                k_r: 0.0,
                theta_sq: 0.0,
                gap_secant: None,
            });
        }
    }
    states
}
