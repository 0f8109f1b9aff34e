//! State files ([`Snapshot`]) to systems and back, bit for bit.
//!
//! Layout of the integrator's restart data inside the generic state-file fields:
//! - `particles[k].velocity` is the **peculiar** velocity `v' = V - u_hom(X)` (at rest both are
//!   zero); mass and inertia follow from the radius and `material.ti`;
//! - `particles[k].higher_derivatives` = `[force, torque, acceleration, jerk, spin_rate,
//!   spin_rate2]` (the forces at the stored state and the Gear history), so a restart
//!   continues bit for bit with any particle scheme; with the `scaled` scheme a seventh entry
//!   `[kick mass, kick moment of inertia, 0]` ([`softdyn_integrator::KickInertia`]);
//! - `cell.extra` = `[reach, offset_lo, offset_wraps, strain_lo, sum f (x) l (9, row-major)]`,
//!   and with the `scaled` scheme the cell's kick mass after them;
//!   the energy ledger is a diagnostic of one session and restarts at zero;
//! - `pairs[k]`: the pair state exactly as the pair law stores it: `gap` (the normal state
//!   variable, `delta_n = |branch| - R_i - R_j - gap`), `delta_t`, `theta`, `branch`.

use crate::error::ExperimentError;
use crate::simulation::{AnyPair, Simulation};
use nalgebra::{Matrix3, Vector3};
use softdyn_cell::{Cell, CellError, PairId};
use softdyn_contact::FullState;
use softdyn_integrator::{
    CellDrive, Continuation, EnergyLedger, GearHistory, KickInertia, MultistepHistory, Numerics,
    Particles, StoredPair,
};
use softdyn_scene::{
    CellRecord, MultistepRecord, PairRecord, ParticleRecord, Scene, Snapshot, StateKind,
};

const DERIVATIVES: usize = 6;
const CELL_EXTRA: usize = 4 + 9;

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

fn a3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The cell's exact serialised form (its rounding remainders included) as a record.
fn cell_record(cell: &Cell, continuation: &Continuation) -> CellRecord {
    let value = serde_json::to_value(cell).expect("a cell always serialises");
    let get = |k: &str| value[k].as_f64().unwrap_or(0.0);
    let mut extra = vec![
        get("reach"),
        get("offset_lo"),
        value["offset_wraps"].as_i64().unwrap_or(0) as f64,
        get("strain_lo"),
    ];
    let fl = continuation.contact_stress;
    for r in 0..3 {
        for c in 0..3 {
            extra.push(fl[(r, c)]);
        }
    }
    if let Some(k) = &continuation.kick {
        extra.push(k.cell_mass);
    }
    CellRecord {
        lx: cell.lx(),
        lz: cell.lz(),
        height: cell.h(),
        offset: get("offset"),
        strain: get("strain"),
        gamma_dot: cell.gamma_dot(),
        height_rate: cell.h_dot(),
        extra,
    }
}

/// The contact stress `sum f (x) l` saved with a cell, the (fresh) energy ledger, and the
/// cell's kick mass of the `scaled` scheme when saved.
type CellRestart = (Matrix3<f64>, EnergyLedger, Option<f64>);

/// The cell of a record, and the stress/ledger part of its restart data (if present).
fn cell_from_record(
    file: &str,
    scene: &Scene,
    r: &CellRecord,
) -> Result<(Cell, Option<CellRestart>), ExperimentError> {
    let bad = |reason: String| ExperimentError::InconsistentState {
        file: file.to_string(),
        reason,
    };
    // 16 numbers: files of the first development builds, which also held the energy ledger
    // (a diagnostic of one session, ignored).
    // 14 numbers: a `scaled` run's, with the cell's kick mass last.
    // The reach the cell is validated for is that of `scene`, the numerics this system runs
    // with, not the one stored (`extra[0]`, the writer's): a packing prepared with one skin or
    // cut-off and sheared with another (`--preset fast` on a `faithful` packing) must be checked
    // against the range its neighbour search will use, here, with an error naming the keys.
    let reach = scene.interaction_range();
    let (offset_lo, wraps, strain_lo, rest) =
        if [CELL_EXTRA, CELL_EXTRA + 1, CELL_EXTRA + 3].contains(&r.extra.len()) {
            (
                r.extra[1],
                r.extra[2] as i64,
                r.extra[3],
                Some(&r.extra[4..CELL_EXTRA]),
            )
        } else if r.extra.is_empty() {
            (0.0, 0, 0.0, None)
        } else {
            return Err(bad(format!(
                "cell.extra holds {} numbers; expected 0, {CELL_EXTRA} or {} (or {} from early \
                 builds)",
                r.extra.len(),
                CELL_EXTRA + 1,
                CELL_EXTRA + 3
            )));
        };
    let value = serde_json::json!({
        "lx": r.lx, "h": r.height, "lz": r.lz, "reach": reach,
        "offset": r.offset, "offset_lo": offset_lo, "offset_wraps": wraps,
        "gamma_dot": r.gamma_dot, "h_dot": r.height_rate,
        "strain": r.strain, "strain_lo": strain_lo,
    });
    if let Err(CellError::BoxTooSmall { required, .. }) = Cell::new(r.lx, r.height, r.lz, reach) {
        return Err(bad(format!(
            "its cell ({:.4} x {:.4} x {:.4} d) is too small for the interaction range of these \
             numerics: d_max + numerics.cutoff + numerics.skin = {:.4} + {} + {} = {reach:.4} d \
             needs every side longer than {required:.4} d; use a smaller --skin or --cutoff, or \
             prepare a larger packing",
            r.lx,
            r.height,
            r.lz,
            scene.material.size_distribution.max_diameter(),
            scene.numerics.cutoff,
            scene.numerics.skin,
        )));
    }
    let cell: Cell = serde_json::from_value(value).map_err(|e| bad(format!("cell: {e}")))?;
    let kick_cell_mass = (r.extra.len() == CELL_EXTRA + 1).then(|| r.extra[CELL_EXTRA]);
    let extra = rest.map(|x| {
        let fl = Matrix3::from_row_slice(&x[..9]);
        (fl, EnergyLedger::default(), kick_cell_mass)
    });
    Ok((cell, extra))
}

impl Simulation {
    /// The state file of this system.
    pub fn to_snapshot(&self, scene: &Scene, kind: StateKind) -> Snapshot {
        let c = self.continuation();
        let mut snap = Snapshot::new(kind, scene.clone(), cell_record(self.cell(), &c));
        snap.time = c.time;
        snap.step = c.step;
        let p = self.particles();
        snap.particles = (0..p.len())
            .map(|k| ParticleRecord {
                position: a3(&p.position[k]),
                velocity: a3(&p.velocity[k]),
                spin: a3(&p.spin[k]),
                radius: p.radius[k],
                higher_derivatives: {
                    let mut h = vec![
                        a3(&c.force[k]),
                        a3(&c.torque[k]),
                        a3(&c.gear.acceleration[k]),
                        a3(&c.gear.jerk[k]),
                        a3(&c.gear.spin_rate[k]),
                        a3(&c.gear.spin_rate2[k]),
                    ];
                    if let Some(kick) = &c.kick {
                        h.push([kick.mass[k], kick.inertia[k], 0.0]);
                    }
                    h
                },
            })
            .collect();
        // The gap secants of the second-order step, sorted by pair.
        let secant_of = |id: &PairId| {
            let k = c.gap_secants.binary_search_by_key(id, |(p, _)| *p).ok()?;
            Some(c.gap_secants[k].1)
        };
        snap.pairs = self
            .pairs()
            .iter()
            .map(|pair| {
                let (i, j) = pair.id.indices();
                let s = &pair.state;
                PairRecord {
                    i,
                    j,
                    gap: s.gap,
                    delta_t: a3(&s.delta_t),
                    theta: a3(&s.theta),
                    branch: a3(&s.branch),
                    gap_rate: s.gap_rate,
                    gap_secant: secant_of(&pair.id),
                }
            })
            .collect();
        snap.multistep = c.multistep.as_ref().map(|m| MultistepRecord {
            dt: m.dt,
            secant: m.secant.iter().map(a3).collect(),
            cell_secant: m.cell_secant,
        });
        snap
    }

    /// The system of a state file, under `scene` (usually the file's own scene, possibly with
    /// numerics overrides), with `drive`. `file` names the source in errors.
    pub fn from_snapshot(
        file: &str,
        snap: &Snapshot,
        scene: &Scene,
        drive: CellDrive,
        numerics: Numerics,
    ) -> Result<Simulation, ExperimentError> {
        let bad = |reason: String| ExperimentError::InconsistentState {
            file: file.to_string(),
            reason,
        };
        let (cell, cell_extra) = cell_from_record(file, scene, &snap.cell)?;
        let positions: Vec<Vector3<f64>> = snap.particles.iter().map(|p| v3(p.position)).collect();
        let radii: Vec<f64> = snap.particles.iter().map(|p| p.radius).collect();
        let mut particles = Particles::spheres(positions, radii, scene.material.ti);
        for (k, p) in snap.particles.iter().enumerate() {
            particles.velocity[k] = v3(p.velocity);
            particles.spin[k] = v3(p.spin);
        }
        let n = particles.len();
        let have = snap
            .particles
            .iter()
            .all(|p| p.higher_derivatives.len() == DERIVATIVES);
        let have_kick = snap
            .particles
            .iter()
            .all(|p| p.higher_derivatives.len() == DERIVATIVES + 1);
        let continuation = match (have || have_kick, cell_extra) {
            (true, Some((contact_stress, ledger, kick_cell_mass))) => {
                let col = |k: usize| -> Vec<Vector3<f64>> {
                    snap.particles
                        .iter()
                        .map(|p| v3(p.higher_derivatives[k]))
                        .collect()
                };
                Some(Continuation {
                    time: snap.time,
                    step: snap.step,
                    force: col(0),
                    torque: col(1),
                    gear: GearHistory {
                        acceleration: col(2),
                        jerk: col(3),
                        spin_rate: col(4),
                        spin_rate2: col(5),
                    },
                    contact_stress,
                    ledger,
                    kick: match (have_kick, kick_cell_mass) {
                        (true, Some(cell_mass)) => Some(KickInertia {
                            mass: snap
                                .particles
                                .iter()
                                .map(|p| p.higher_derivatives[6][0])
                                .collect(),
                            inertia: snap
                                .particles
                                .iter()
                                .map(|p| p.higher_derivatives[6][1])
                                .collect(),
                            cell_mass,
                        }),
                        _ => None,
                    },
                    multistep: snap.multistep.as_ref().map(|m| MultistepHistory {
                        dt: m.dt,
                        secant: m.secant.iter().map(|s| v3(*s)).collect(),
                        cell_secant: m.cell_secant,
                    }),
                    gap_secants: snap
                        .pairs
                        .iter()
                        .filter_map(|r| Some((PairId::new(r.i, r.j), r.gap_secant?)))
                        .collect(),
                })
            }
            _ => None,
        };
        let mut pairs = Vec::with_capacity(snap.pairs.len());
        for (k, r) in snap.pairs.iter().enumerate() {
            if r.i >= n || r.j >= n || r.i >= r.j {
                return Err(bad(format!("pairs[{k}]: bad indices ({}, {})", r.i, r.j)));
            }
            let branch = v3(r.branch);
            let norm = branch.norm();
            if norm.is_nan() || norm <= 0.0 {
                return Err(bad(format!("pairs[{k}]: zero branch vector")));
            }
            if !(r.gap > 0.0 && r.gap.is_finite()) {
                return Err(bad(format!(
                    "pairs[{k}] ({}, {}): gap {} must be positive",
                    r.i, r.j, r.gap
                )));
            }
            pairs.push(StoredPair {
                id: PairId::new(r.i, r.j),
                state: FullState {
                    gap: r.gap,
                    delta_t: v3(r.delta_t),
                    theta: v3(r.theta),
                    branch,
                    gap_rate: r.gap_rate,
                },
            } as AnyPair);
        }
        let sim = Simulation::build(scene, particles, cell, drive, numerics, pairs, continuation)?;
        Ok(sim)
    }
}
