//! The columns of a run's `series.csv` as observables ("computes", in LAMMPS' words): each
//! [`Observable`] names a group of columns and writes their values at a sampled state. A
//! protocol lists the observables its series carries ([`crate::protocol::Protocol`]); a new
//! column is a new type here, not an edit of the integrator or of the run loop. Units of
//! `docs/model.md`; the names are [`softdyn_scene::run_folder::columns`].

use crate::simulation::Simulation;
use softdyn_integrator::{Observables, ShearStress};
use softdyn_scene::run_folder::columns;
use std::fmt::Display;
use std::fmt::Write as _;

/// A row of `series.csv` being written: values separated by commas, each printed with `{}`
/// (the shortest text that reads back to the same `f64`).
#[derive(Debug, Default)]
pub struct Row {
    text: String,
}

impl Row {
    /// An empty row.
    pub fn new() -> Row {
        Row::default()
    }

    /// Appends one value.
    pub fn push(&mut self, value: impl Display) {
        if !self.text.is_empty() {
            self.text.push(',');
        }
        let _ = write!(self.text, "{value}");
    }

    /// The finished line, with its newline.
    pub fn finish(mut self) -> String {
        self.text.push('\n');
        self.text
    }
}

/// What the observables read at a sampled state.
pub struct Sample<'a> {
    /// The simulation at the sampled state.
    pub sim: &'a Simulation,
    /// Its observables ([`Simulation::observables`]).
    pub observables: &'a Observables,
}

/// A group of `series.csv` columns and how their values are computed at a sampled state.
pub trait Observable: Send + Sync {
    /// The column names, in order.
    fn columns(&self) -> &[&'static str];

    /// Appends the values of [`Observable::columns`], in their order, at the state `s`.
    fn append(&self, s: &Sample<'_>, row: &mut Row);
}

/// `t`, `t_St`.
#[derive(Clone, Copy, Debug)]
pub struct Clock;

impl Observable for Clock {
    fn columns(&self) -> &[&'static str] {
        &[columns::TIME]
    }
    fn append(&self, s: &Sample<'_>, row: &mut Row) {
        row.push(s.observables.time);
    }
}

/// The step that reached the sampled state, `dt` (`t_St`): the adaptive step's last accepted
/// one ([`Simulation::last_dt`]).
#[derive(Clone, Copy, Debug)]
pub struct TimeStep;

impl Observable for TimeStep {
    fn columns(&self) -> &[&'static str] {
        &[columns::TIME_STEP]
    }
    fn append(&self, s: &Sample<'_>, row: &mut Row) {
        row.push(s.sim.last_dt());
    }
}

/// The cell's shear and height: `gamma`, `gamma_dot` (`1/t_St`), `height` (`d`).
#[derive(Clone, Copy, Debug)]
pub struct CellMotion;

impl Observable for CellMotion {
    fn columns(&self) -> &[&'static str] {
        &[columns::STRAIN, columns::STRAIN_RATE, columns::HEIGHT]
    }
    fn append(&self, s: &Sample<'_>, row: &mut Row) {
        let o = s.observables;
        row.push(o.strain);
        row.push(o.gamma_dot);
        row.push(o.height);
    }
}

/// [`CellMotion`] read from the cell itself rather than from the observables of the last
/// step, for the protocols that set the cell's rates between steps (an imposed rate from
/// `t = 0`, an oscillation): the first row then shows the imposed rate.
#[derive(Clone, Copy, Debug)]
pub struct DrivenCellMotion;

impl Observable for DrivenCellMotion {
    fn columns(&self) -> &[&'static str] {
        CellMotion.columns()
    }
    fn append(&self, s: &Sample<'_>, row: &mut Row) {
        let cell = s.sim.cell();
        row.push(cell.strain());
        row.push(cell.gamma_dot());
        row.push(cell.h());
    }
}

/// The applied shear stress `tau(t)` of a stress-controlled protocol, `P`.
#[derive(Clone, Copy, Debug)]
pub struct AppliedShearStress(pub ShearStress);

impl Observable for AppliedShearStress {
    fn columns(&self) -> &[&'static str] {
        &[columns::TAU_APPLIED]
    }
    fn append(&self, s: &Sample<'_>, row: &mut Row) {
        row.push(self.0.at(s.observables.time));
    }
}

/// The internal stress (Love-Weber, contact and kinetic parts): `sigma_xy` (tension positive)
/// and the normal stresses `p_yy`, `p_xx`, `p_zz` (`-sigma_ii`, compression positive), `P`.
#[derive(Clone, Copy, Debug)]
pub struct Stress;

impl Observable for Stress {
    fn columns(&self) -> &[&'static str] {
        &[
            columns::SIGMA_XY,
            columns::P_YY,
            columns::P_XX,
            columns::P_ZZ,
        ]
    }
    fn append(&self, s: &Sample<'_>, row: &mut Row) {
        let sigma = &s.observables.sigma;
        row.push(sigma[(0, 1)]);
        row.push(-sigma[(1, 1)]);
        row.push(-sigma[(0, 0)]);
        row.push(-sigma[(2, 2)]);
    }
}

/// The number of interacting pairs (within the cut-off).
#[derive(Clone, Copy, Debug)]
pub struct PairCount;

impl Observable for PairCount {
    fn columns(&self) -> &[&'static str] {
        &[columns::PAIRS]
    }
    fn append(&self, s: &Sample<'_>, row: &mut Row) {
        row.push(s.observables.pairs);
    }
}

/// The energies: `kinetic_energy` (peculiar motion) and `stored_energy` (`P d^3`), and the
/// `dissipation_rate` (`P d^3 / t_St`).
#[derive(Clone, Copy, Debug)]
pub struct Energies;

impl Observable for Energies {
    fn columns(&self) -> &[&'static str] {
        &[
            columns::KINETIC_ENERGY,
            columns::STORED_ENERGY,
            columns::DISSIPATION_RATE,
        ]
    }
    fn append(&self, s: &Sample<'_>, row: &mut Row) {
        let o = s.observables;
        row.push(o.kinetic_energy);
        row.push(o.stored_energy);
        row.push(o.dissipation_rate);
    }
}

/// The applied strain of a strain-controlled oscillation, `gamma_applied = gamma0 sin(omega t)`
/// (the measured `gamma` follows it to second order in `omega dt`).
#[derive(Clone, Copy, Debug)]
pub struct AppliedStrain {
    /// `gamma0`.
    pub amplitude: f64,
    /// `omega`, `1/t_St`.
    pub omega: f64,
}

impl Observable for AppliedStrain {
    fn columns(&self) -> &[&'static str] {
        &[columns::GAMMA_APPLIED]
    }
    fn append(&self, s: &Sample<'_>, row: &mut Row) {
        row.push(self.amplitude * (self.omega * s.observables.time).sin());
    }
}

/// The friction `mu = sigma_xy / p_yy`: the shear stress over the measured normal stress
/// (`P` when the height servo holds it).
#[derive(Clone, Copy, Debug)]
pub struct Friction;

impl Observable for Friction {
    fn columns(&self) -> &[&'static str] {
        &[columns::MU]
    }
    fn append(&self, s: &Sample<'_>, row: &mut Row) {
        let sigma = &s.observables.sigma;
        row.push(sigma[(0, 1)] / -sigma[(1, 1)]);
    }
}

/// The packing fraction `phi = sum (4/3) pi R_i^3 / V` of the particles in the cell.
#[derive(Clone, Copy, Debug)]
pub struct PackingFraction;

impl Observable for PackingFraction {
    fn columns(&self) -> &[&'static str] {
        &[columns::PHI]
    }
    fn append(&self, s: &Sample<'_>, row: &mut Row) {
        let solid: f64 = s
            .sim
            .particles()
            .radius
            .iter()
            .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r * r * r)
            .sum();
        row.push(solid / s.sim.cell().volume());
    }
}

/// The normal stress differences `n1 = sigma_xx - sigma_yy` and `n2 = sigma_yy - sigma_zz`
/// (tension positive), `P`.
#[derive(Clone, Copy, Debug)]
pub struct NormalStressDifferences;

impl Observable for NormalStressDifferences {
    fn columns(&self) -> &[&'static str] {
        &[columns::N1, columns::N2]
    }
    fn append(&self, s: &Sample<'_>, row: &mut Row) {
        let sigma = &s.observables.sigma;
        row.push(sigma[(0, 0)] - sigma[(1, 1)]);
        row.push(sigma[(1, 1)] - sigma[(2, 2)]);
    }
}

/// The header line of a series with the columns of `observables`, in order.
pub fn header<'a>(observables: impl IntoIterator<Item = &'a dyn Observable>) -> String {
    let names: Vec<&str> = observables
        .into_iter()
        .flat_map(|o| o.columns().iter().copied())
        .collect();
    let mut header = names.join(",");
    header.push('\n');
    header
}

/// The row of `observables` at the current state of `sim`.
pub fn row<'a>(
    sim: &Simulation,
    observables: impl IntoIterator<Item = &'a dyn Observable>,
) -> String {
    let o = sim.observables();
    let sample = Sample {
        sim,
        observables: &o,
    };
    let mut row = Row::new();
    for observable in observables {
        observable.append(&sample, &mut row);
    }
    row.finish()
}
