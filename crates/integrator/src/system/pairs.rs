//! The pair pass of a step: every listed pair evaluated in parallel into its slot, then reduced
//! serially in pair order into forces, torques, stress and energies (bit-identical whatever the
//! thread count).

use super::*;
use softdyn_contact::PairState;

/// What one pair contributed in a step.
#[derive(Clone, Copy, Debug)]
pub(super) struct PairOut {
    pub(super) force_i: Vector3<f64>,
    pub(super) torque_i: Vector3<f64>,
    pub(super) torque_j: Vector3<f64>,
    pub(super) branch: Vector3<f64>,
    pub(super) dissipation: f64,
    /// Stiffness work of the step, `1/2 (k' - k)(|delta|^2 + |delta'|^2)/2 + (same for k_r)`.
    pub(super) stiffness_work: f64,
    pub(super) stored: f64,
    /// Stored energy a pair brought in as it entered the cut-off (its fresh state), else 0.
    pub(super) entered: f64,
}

/// A pair state with the stiffnesses and squared deflections of its last evaluation, from
/// which the stiffness work of the next step is computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Tracked<S> {
    pub(super) state: S,
    pub(super) k: f64,
    pub(super) delta_sq: f64,
    pub(super) k_r: f64,
    pub(super) theta_sq: f64,
    /// The gap's secant rate over the last step, `(h_{n+1} - h_n) / dt` (`d / t_St`), kept
    /// by the second-order overdamped step (`None`: not kept, or the pair's first step).
    pub(super) gap_secant: Option<f64>,
}

impl<S> Tracked<S> {
    pub(super) fn new(state: S, r: &PairResponse) -> Self {
        Tracked {
            state,
            k: r.k,
            delta_sq: r.delta.norm_squared(),
            k_r: r.k_r,
            theta_sq: r.theta.norm_squared(),
            gap_secant: None,
        }
    }

    /// Work of the stiffness change over the step from `self` to `next` (trapezoid in the
    /// squared deflections), the discrete form of
    /// `integral 1/2 (dk/dt |delta|^2 + dk_r/dt |theta|^2) dt`:
    /// `1/2 (k' - k)(|delta|^2 + |delta'|^2)/2 + 1/2 (k_r' - k_r)(|theta|^2 + |theta'|^2)/2`.
    pub(super) fn stiffness_work(&self, next: &Tracked<S>) -> f64 {
        0.25 * ((next.k - self.k) * (self.delta_sq + next.delta_sq)
            + (next.k_r - self.k_r) * (self.theta_sq + next.theta_sq))
    }
}

/// Result of one candidate pair's evaluation (its new state goes to `next_states`).
#[derive(Clone, Debug)]
pub(super) enum Slot {
    Inactive,
    /// The pair was interacting and left the cut-off; its stored energy is lost with it.
    Left(f64),
    Active(PairOut),
    Failed(ContactError),
}

/// The pairs of every particle in increasing pair order (CSR), for the parallel reduction:
/// entry `2 k` when the particle is the pair's `i`, `2 k + 1` when it is its `j`.
#[derive(Clone, Debug, Default)]
pub(super) struct Incidence {
    pub(super) start: Vec<usize>,
    pub(super) entries: Vec<u32>,
}

impl Incidence {
    pub(super) fn new(n: usize, pairs: &[PairId]) -> Incidence {
        let mut start = vec![0usize; n + 1];
        for id in pairs {
            start[id.i as usize + 1] += 1;
            start[id.j as usize + 1] += 1;
        }
        for p in 0..n {
            start[p + 1] += start[p];
        }
        let mut fill = start.clone();
        let mut entries = vec![0u32; 2 * pairs.len()];
        for (k, id) in pairs.iter().enumerate() {
            let (i, j) = id.indices();
            entries[fill[i]] = 2 * k as u32;
            fill[i] += 1;
            entries[fill[j]] = 2 * k as u32 + 1;
            fill[j] += 1;
        }
        Incidence { start, entries }
    }

    #[inline]
    pub(super) fn of(&self, p: usize) -> &[u32] {
        &self.entries[self.start[p]..self.start[p + 1]]
    }
}

/// What one pair pass does, the same for every pair.
struct PairPass<'a> {
    /// `Some(dt)`: advance the states over `dt`; `None`: only evaluate them.
    dt: Option<f64>,
    /// The pair update.
    scheme: Scheme,
    /// The run's time step (the scaled scheme's rows are over one step).
    step_dt: f64,
    /// Whether the Gershgorin rows of the scaled scheme are needed.
    scaled: bool,
    /// Whether the Newton blocks of the overdamped scheme are needed.
    overdamped: bool,
    /// The positions and cell at the step's start, which decide who is within the cut-off
    /// (the overdamped scheme's iterates); `None`: the current ones decide.
    start: Option<(&'a [Vector3<f64>], &'a Cell)>,
    /// The second-order overdamped step: whether the gaps' secants are kept, and the BDF2
    /// coefficients `(a, b)` of this step (`None`: backward Euler); a pair with a secant
    /// `s_n` updates its gap over `b dt` from `h_n + a dt s_n` (`system/multistep.rs`).
    keep_secants: bool,
    coefficients: Option<(f64, f64)>,
}

impl<M: ContactModel> System<M> {
    /// Kinematics of candidate pair `(i, j)` with branch `l`: velocities peculiar, the affine
    /// part `L l` (which holds the Lees-Edwards image velocity) added to `V_j`.
    #[inline]
    pub(super) fn kinematics(&self, i: usize, j: usize, l: Vector3<f64>) -> Kinematics {
        let p = &self.particles;
        Kinematics {
            branch: l,
            radius_i: p.radius[i],
            radius_j: p.radius[j],
            velocity_i: p.velocity[i],
            velocity_j: p.velocity[j] + self.cell.affine_relative_velocity(&l),
            spin_i: p.spin[i],
            spin_j: p.spin[j],
        }
    }

    /// Evaluates every candidate pair in parallel into `self.slots`: with `Some(dt)` the
    /// states are advanced over `dt` (the step), with `None` only evaluated.
    pub(super) fn evaluate_pairs(&mut self, dt: Option<f64>) -> Result<(), StepError> {
        let overdamped = self.numerics.particle_scheme == ParticleScheme::Overdamped;
        let len = self.list.len();
        let mut slots = take_sized(&mut self.slots, len, Slot::Inactive);
        let mut next = take_sized(&mut self.next_states, len, None);
        let mut rows = take_sized(&mut self.scaled.rows, len, StiffnessRows::default());
        let mut lin = take_sized(&mut self.lin, len, PairLin::default());
        let failed = std::sync::atomic::AtomicBool::new(false);
        let this = &*self;
        let pass = PairPass {
            dt,
            scheme: this.numerics.contact_scheme,
            step_dt: this.numerics.dt,
            scaled: this.numerics.particle_scheme == ParticleScheme::Scaled,
            overdamped,
            // The overdamped scheme's Newton iterates of one step share one pair network: a
            // pair is in the cut-off by its separation at the step's start (the backup), not
            // at the iterate, so that the residual it solves is smooth (the pair forces jump
            // where a gap crosses the cut-off, which stalls Newton in loose boxes).
            start: match (overdamped, dt) {
                (true, Some(_)) => this.backup.as_deref().map(|b| (&b.position[..], &b.cell)),
                _ => None,
            },
            keep_secants: dt.is_some() && this.multistep.order == super::OverdampedOrder::Second,
            coefficients: dt.and(this.multistep.coefficients),
        };
        this.list
            .pairs()
            .par_iter()
            .zip(this.states.par_iter())
            .zip(next.par_iter_mut())
            .zip(rows.par_iter_mut())
            .zip(lin.par_iter_mut())
            .zip(slots.par_iter_mut())
            .with_min_len(512)
            .for_each(|(((((id, state), next_state), stiff), lin_k), slot)| {
                // Written in place rather than collected, so that no slot is copied again.
                *slot = this.evaluate_one(&pass, id, state, next_state, stiff, lin_k);
                if matches!(slot, Slot::Failed(_)) {
                    failed.store(true, std::sync::atomic::Ordering::Relaxed);
                }
            });
        self.slots = slots;
        self.next_states = next;
        self.scaled.rows = rows;
        self.lin = lin;
        if !failed.into_inner() {
            return Ok(());
        }
        for (k, slot) in self.slots.iter().enumerate() {
            if let Slot::Failed(e) = slot {
                let (i, j) = self.list.pairs()[k].indices();
                return Err(self.fail(Some((i, j)), StepErrorKind::Contact(e.clone())));
            }
        }
        Ok(())
    }

    /// One listed pair of the pass: its slot, with its next state, Gershgorin rows (scaled
    /// scheme) and Newton block (overdamped scheme) written through the references.
    #[inline(always)]
    fn evaluate_one(
        &self,
        pass: &PairPass,
        id: &PairId,
        state: &Option<Tracked<M::State>>,
        next_state: &mut Option<Tracked<M::State>>,
        stiff: &mut StiffnessRows,
        lin_k: &mut PairLin,
    ) -> Slot {
        let model = &self.model;
        let (i, j) = id.indices();
        let l = self
            .cell
            .min_image(&self.particles.position[i], &self.particles.position[j])
            .l;
        let kin = self.kinematics(i, j, l);
        if pass.overdamped {
            *lin_k = PairLin::default();
        }
        let inside = match pass.start {
            Some((position, cell)) => model.material().within_cutoff(
                cell.min_image(&position[i], &position[j]).l.norm(),
                kin.radius_i,
                kin.radius_j,
            ),
            None => model.in_cutoff(&kin),
        };
        if !inside {
            *next_state = None;
            return match state {
                Some(t) => match model.evaluate(&t.state, &kin) {
                    Ok(r) => Slot::Left(r.elastic_energy + r.steric_energy),
                    Err(_) => Slot::Left(0.0),
                },
                None => Slot::Inactive,
            };
        }
        // The pair's own step: backward Euler over `dt`, or BDF2 over `b dt` from
        // `h_n + a dt s_n` where the pair has a secant (and that start is a gap).
        let mut pair_dt = pass.dt;
        let result = match (state, pass.dt) {
            (Some(t), Some(dt)) => {
                let mut s = t.state;
                if let (Some((a, b)), Some(secant)) = (pass.coefficients, t.gap_secant) {
                    let start = s.gap() + a * dt * secant;
                    if start > 0.0 && start.is_finite() {
                        s = s.with_gap(start);
                        pair_dt = Some(b * dt);
                    }
                }
                let step = pair_dt.unwrap_or(dt);
                model
                    .advance(&mut s, &kin, step, pass.scheme)
                    .map(|r| (r, s))
            }
            (Some(t), None) => model.evaluate(&t.state, &kin).map(|r| (r, t.state)),
            (None, _) => model
                .new_state(&kin)
                .and_then(|s| model.evaluate(&s, &kin).map(|r| (r, s))),
        };
        let (r, s) = match result {
            Ok(ok) => ok,
            Err(e) => return Slot::Failed(e),
        };
        let stored = r.elastic_energy + r.steric_energy;
        let mut next = Tracked::new(s, &r);
        if let (true, Some(t), Some(dt)) = (pass.keep_secants, state, pass.dt) {
            next.gap_secant = Some((s.gap() - t.state.gap()) / dt);
        }
        let (stiffness_work, entered) = match (state, pass.dt) {
            (Some(t), Some(_)) => (t.stiffness_work(&next), 0.0),
            (Some(_), None) => (0.0, 0.0),
            (None, _) => (0.0, stored),
        };
        if pass.scaled {
            *stiff = model.stiffness_rows(&r, kin.radius_i, kin.radius_j, pass.step_dt);
        }
        // A pair entering the cut-off starts undeflected (`new_state`): its force this step
        // does not depend on the unknowns, and it adds nothing to the Newton matrix (its
        // stiffness there stalled Newton to linear convergence wherever pairs entered, as in
        // a compaction).
        if let (true, Some(dt), Some(_)) = (pass.overdamped, pair_dt, state) {
            let mut law = model.linearise(&r, dt, pass.scheme);
            // A pair updated by backward Euler within a BDF2 step (no secant yet): its gap
            // relaxes over `dt`, but its ends move by `b dt` per unit of velocity.
            if let (Some((_, b)), true) = (pass.coefficients, Some(dt) == pass.dt) {
                law.cn *= b;
                law.cgeo *= b;
            }
            *lin_k = PairLin { law, ly: l.y };
        }
        *next_state = Some(next);
        Slot::Active(PairOut {
            force_i: r.force_i,
            torque_i: r.torque_i,
            torque_j: r.torque_j,
            branch: l,
            dissipation: r.dissipation,
            stiffness_work,
            stored,
            entered,
        })
    }

    /// Serial, pair-ordered reduction of `self.slots` into forces, torques, stress and
    /// energies; stores the new pair states and evaluates the external forces at the current
    /// time. Returns `(dissipation rate, stiffness work of the step, stored energy of the pairs
    /// that left minus that of the pairs that entered)`.
    pub(super) fn commit_pairs(&mut self) -> (f64, f64, f64) {
        let rotation = self.model.modes().rotation;
        let scaled = self.numerics.particle_scheme == ParticleScheme::Scaled;
        let n = self.particles.len();
        if self.incidence.start.len() != n + 1 {
            self.incidence = Incidence::new(n, self.list.pairs());
        }
        if scaled {
            self.scaled.kick.mass.resize(n, 0.0);
            self.scaled.kick.inertia.resize(n, 0.0);
        }
        let slots = &self.slots;
        let rows = &self.scaled.rows;
        let inc = &self.incidence;
        let (force, torque) = (&mut self.force, &mut self.torque);
        let (kick_mass, kick_inertia) = (&mut self.scaled.kick.mass, &mut self.scaled.kick.inertia);
        // Per particle, its pairs' contributions in increasing pair order: the same additions
        // in the same order as a serial loop over the pairs, so the bits do not depend on the
        // thread count (nor on this being parallel at all).
        let gather = || {
            gather_forces(force, torque, slots, inc, rotation);
            if scaled {
                // The cell's strains (gamma, H/H) move a branch by l_y e_x and l_y e_y:
                // couplings |l_y| k_block to each of its particles.
                kick_mass
                    .par_iter_mut()
                    .zip(kick_inertia.par_iter_mut())
                    .enumerate()
                    .with_min_len(128)
                    .for_each(|(p, (m, j))| {
                        let (mut ms, mut js) = (0.0, 0.0);
                        for &e in inc.of(p) {
                            let k = (e >> 1) as usize;
                            if let Slot::Active(out) = &slots[k] {
                                let r = &rows[k];
                                ms += r.translation + 2.0 * r.block * out.branch.y.abs();
                                js += if e & 1 == 0 { r.spin_i } else { r.spin_j };
                            }
                        }
                        *m = ms;
                        *j = js;
                    });
            }
        };
        // Stress, energies and the cell's row: sums over the pairs in pair order.
        let sums = || {
            let mut fl = Matrix3::zeros();
            let (mut dissipation, mut stiffness, mut stored, mut left) = (0.0, 0.0, 0.0, 0.0);
            let (mut entered, mut cell_row) = (0.0, 0.0);
            let mut active = 0;
            for (k, slot) in slots.iter().enumerate() {
                match slot {
                    Slot::Active(out) => {
                        if scaled {
                            let ly = out.branch.y.abs();
                            cell_row += 2.0 * rows[k].block * ly * (ly + 1.0);
                        }
                        // f = force on j from i = -force_i; sum f (x) l.
                        fl -= out.force_i * out.branch.transpose();
                        dissipation += out.dissipation;
                        stiffness += out.stiffness_work;
                        stored += out.stored;
                        entered += out.entered;
                        active += 1;
                    }
                    Slot::Left(e) => left += e,
                    Slot::Inactive => {}
                    Slot::Failed(_) => unreachable!("failed slots are reported before commit"),
                }
            }
            (
                fl,
                [dissipation, stiffness, stored, left, entered, cell_row],
                active,
            )
        };
        let ((), (fl, sums, active)) = rayon::join(gather, sums);
        let [dissipation, stiffness, stored, left, entered, cell_row] = sums;
        std::mem::swap(&mut self.states, &mut self.next_states);
        self.swapped = true;
        if scaled {
            // J_kick = max(J, dt^2 S / THETA^2) and M_cell likewise: every linearised mode of
            // the spins and the cell then has omega dt <= THETA (Gershgorin). The masses only
            // where the bound exceeds SCALED_THETA_TRANSLATION (a safety net: raising m slows
            // the physical motion, see the constant).
            let dt = self.numerics.dt;
            let c = dt * dt / (SCALED_THETA * SCALED_THETA);
            let ct = dt * dt / (SCALED_THETA_TRANSLATION * SCALED_THETA_TRANSLATION);
            for i in 0..n {
                self.scaled.kick.mass[i] =
                    (ct * self.scaled.kick.mass[i]).max(self.particles.mass[i]);
                self.scaled.kick.inertia[i] =
                    (c * self.scaled.kick.inertia[i]).max(self.particles.inertia[i]);
            }
            let mass = self.drive.mass();
            self.scaled.kick.cell_mass = (c * cell_row / self.cell.volume()).max(mass);
        }
        self.contact_stress = fl;
        self.last.stored_energy = stored;
        self.last.dissipation_rate = dissipation;
        self.last.pairs = active;
        if let Some(e) = &self.external {
            for (i, f) in self.external_force.iter_mut().enumerate() {
                *f = e.at(self.time, i);
            }
        }
        (dissipation, stiffness, left - entered)
    }

    pub(super) fn finish_pairs(&mut self, dt: f64) {
        let before = self.last.dissipation_rate;
        let (dissipation, stiffness, left) = self.commit_pairs();
        self.ledger.dissipated += 0.5 * dt * (before + dissipation);
        self.ledger.stiffness_work += stiffness;
        self.ledger.cutoff_loss += left;
    }
}

/// Per particle, the forces and torques of its active pairs (`slots`, indexed as the pair
/// list) added in increasing pair order through the incidence lists `inc`: the same additions
/// in the same order as a serial loop over the pairs, so the bits do not depend on the thread
/// count (nor on this being parallel at all). Torques stay zero without `rotation`.
pub(super) fn gather_forces(
    force: &mut [Vector3<f64>],
    torque: &mut [Vector3<f64>],
    slots: &[Slot],
    inc: &Incidence,
    rotation: bool,
) {
    force
        .par_iter_mut()
        .zip(torque.par_iter_mut())
        .enumerate()
        .with_min_len(128)
        .for_each(|(p, (f, t))| {
            let mut fs = Vector3::zeros();
            let mut ts = Vector3::zeros();
            for &e in inc.of(p) {
                if let Slot::Active(out) = &slots[(e >> 1) as usize] {
                    if e & 1 == 0 {
                        fs += out.force_i;
                        if rotation {
                            ts += out.torque_i;
                        }
                    } else {
                        fs -= out.force_i;
                        if rotation {
                            ts += out.torque_j;
                        }
                    }
                }
            }
            *f = fs;
            *t = ts;
        });
}

/// The per-pair buffer `v`, taken out of its field (left empty) and of length `len`: as it was
/// when the neighbour list kept its length (every slot is then overwritten), else refilled with
/// `fill`.
pub(super) fn take_sized<T: Clone>(v: &mut Vec<T>, len: usize, fill: T) -> Vec<T> {
    let mut v = std::mem::take(v);
    if v.len() != len {
        v.clear();
        v.resize(len, fill);
    }
    v
}
