//! softdyn-analysis: the creep time Delta from a run's strain history, sweep tables, the fit
//! `Delta = b t_sep` and the paper's figures.
//!
//! Units are those of `docs/model.md`: time in Stokes times `t_St = 3 pi eta / P`, lengths in
//! particle diameters `d`, stresses in the confining stress `P`; the strain `gamma` is
//! dimensionless (1 = 100 %).
//!
//! - [`series`]: read `series.csv` ([`Series`]), with file/line/column errors;
//! - [`linefit`]: least-squares lines and the O(n) best two-line split;
//! - [`delta`]: [`analyze`] a series into an [`Analysis`] (`analysis.json`): state
//!   (`flowing`, `arrested`, `no-creep`), Delta, both lines, residuals, quality;
//! - [`dilation`](mod@dilation): how far and by when the cell dilates;
//! - [`opening`]: when the pairs load-bearing at t = 0 open (the separation columns);
//! - [`rise`]: when the smoothed strain rate completes half and 90 % of its rise to the flow;
//! - [`sweep`]: [`SweepRow`] / `sweep.csv`, [`fit_b`] for `Delta = b t_sep`, grouping by h0;
//! - [`rheology`]: the rheometer's readings (steady state, moduli, flow curve of a ramp);
//! - [`rheometer_sweep`], [`powerfit`]: the tables of rheometer sweeps and the fits
//!   `mu = mu_c + a J^n`, `phi = phi_c - b J^m`;
//! - [`plot`]: `gamma.png` (Fig. 2b), `delta_vs_h0.png` (Fig. 3), gamma(t) overlays (Figs. 2a, 4),
//!   the flow curve and the moduli;
//! - [`synthetic`]: strain histories with known answers (tests, benchmarks).
//!
//! ```
//! use softdyn_analysis::{DeltaOptions, State, analyze, synthetic::CreepFlowCurve};
//! let curve = CreepFlowCurve {
//!     beta: 1.0, elastic_jump: 0.01, creep_rate: 2e-3, flow_rate: 4e-2, delta: 25.0,
//!     knee: 0.0, noise: 2e-4, seed: 7, dt: 0.05, t_max: 80.0,
//! };
//! let a = analyze(&curve.series()?, &DeltaOptions::with_beta(1.0))?;
//! assert_eq!(a.state, State::Flowing);
//! assert!((a.delta.unwrap() - 25.0).abs() < 0.5);
//! # Ok::<(), softdyn_analysis::AnalysisError>(())
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod delta;
pub mod dilation;
pub mod error;
pub mod linefit;
pub mod opening;
pub mod plot;
pub mod powerfit;
pub mod rheology;
pub mod rheometer_sweep;
pub mod rise;
pub mod series;
pub mod sweep;
pub mod synthetic;
mod util;

pub use delta::{ANALYSIS_SCHEMA_VERSION, Analysis, DeltaOptions, Quality, State, Window, analyze};
pub use dilation::{Dilation, dilation};
pub use error::AnalysisError;
pub use linefit::{FitLine, TwoLineFit, best_two_lines, fit_line};
pub use opening::{OPENING_COLUMNS, PairOpening, pair_openings};
pub use rheology::{
    Estimate, Oscillatory, Reading, RheometerRun, SteadyOptions, SteadyState, oscillatory,
    steady_state,
};
pub use rise::{RateRise, rate_rise};
pub use series::Series;
pub use sweep::{
    BFit, DEFAULT_H_SEP, Group, RunParams, SweepRow, delta_over_t_sep, fit_b, group_by,
    group_by_h0, read_sweep_csv, sweep_csv_string, t_sep_eq5, write_sweep_csv,
};
pub use util::atomic_write;
