//! The run folder of `softdyn shear` and `softdyn analyze`: the names of its files and the
//! columns of its `series.csv`, defined once for the writer (`softdyn-experiment`) and every
//! reader (`softdyn-analysis`, the CLI, the workflow). Units of the columns as in
//! `docs/model.md`: times in `t_St`, stresses in `P`, lengths in `d`, energies in `P d^3`.

/// The sampled time series, one row every `protocol.sample_every`.
pub const SERIES: &str = "series.csv";
/// The latest checkpoint (a state file with the progress of the run).
pub const CHECKPOINT: &str = "checkpoint.json";
/// The state at the end of the run (a packing that can be sheared again).
pub const FINAL: &str = "final.json";
/// The run record: scene, protocol, version, wall time, steps, why the run stopped.
pub const RUN: &str = "run.json";
/// What `softdyn analyze` measured of the run.
pub const ANALYSIS: &str = "analysis.json";
/// The strain curve with the fitted lines, drawn by `softdyn analyze`.
pub const GAMMA_PNG: &str = "gamma.png";
/// The ParaView snapshots (with `--vtk-every`).
pub const VTK_DIR: &str = "vtk";

/// Every entry a run writes in its folder: what replacing a run (`--force`) swaps as a whole.
pub const RUN_ENTRIES: [&str; 7] = [SERIES, CHECKPOINT, FINAL, RUN, ANALYSIS, GAMMA_PNG, VTK_DIR];

/// The column names of `series.csv`.
pub mod columns {
    /// Time `t`, `t_St`.
    pub const TIME: &str = "t";
    /// Nominal shear strain `gamma`.
    pub const STRAIN: &str = "gamma";
    /// Shear rate `gamma_dot`, `1/t_St`.
    pub const STRAIN_RATE: &str = "gamma_dot";
    /// Cell height `H`, `d`.
    pub const HEIGHT: &str = "height";
    /// Applied shear stress `tau(t)`, `P`.
    pub const TAU_APPLIED: &str = "tau_applied";
    /// Internal shear stress `sigma_xy`, `P`.
    pub const SIGMA_XY: &str = "sigma_xy";
    /// Normal stress `p_yy = -sigma_yy` (compression positive), `P`.
    pub const P_YY: &str = "p_yy";
    /// Normal stress `p_xx = -sigma_xx`, `P`.
    pub const P_XX: &str = "p_xx";
    /// Normal stress `p_zz = -sigma_zz`, `P`.
    pub const P_ZZ: &str = "p_zz";
    /// Interacting pairs (within the cut-off).
    pub const PAIRS: &str = "pairs";
    /// Kinetic energy of the peculiar motion, `P d^3`.
    pub const KINETIC_ENERGY: &str = "kinetic_energy";
    /// Energy stored in the pairs (elastic and steric), `P d^3`.
    pub const STORED_ENERGY: &str = "stored_energy";
    /// Dissipation rate, `P d^3 / t_St`.
    pub const DISSIPATION_RATE: &str = "dissipation_rate";
    /// Fraction of the pairs load-bearing at `t = 0` (S0) whose gap has exceeded `2 h0`.
    pub const OPEN_2H0: &str = "open_2h0";
    /// Fraction of S0 whose gap has exceeded `10 h0`.
    pub const OPEN_10H0: &str = "open_10h0";
    /// Fraction of S0 that has left the cut-off.
    pub const OPEN_CUTOFF: &str = "open_cutoff";
    /// Fraction of S0 load-bearing now.
    pub const BEARING_FRACTION: &str = "bearing_fraction";
    /// Fraction of S0 in tension now.
    pub const TENSION_FRACTION: &str = "tension_fraction";
    /// Fraction of S0 flattened now (`|delta_n| > h`).
    pub const HERTZ_FRACTION: &str = "hertz_fraction";
    /// Median gap of S0 within the cut-off, in `h0`.
    pub const GAP_MEDIAN: &str = "gap_median";
    /// The applied strain of a strain-controlled oscillation, `gamma0 sin(omega t)`.
    pub const GAMMA_APPLIED: &str = "gamma_applied";
    /// The friction `mu = sigma_xy / p_yy` (the shear stress over the measured normal stress).
    pub const MU: &str = "mu";
    /// The packing fraction `phi` (the particles' volume over the cell's).
    pub const PHI: &str = "phi";
    /// The first normal stress difference `N1 = sigma_xx - sigma_yy`, `P`.
    pub const N1: &str = "n1";
    /// The second normal stress difference `N2 = sigma_yy - sigma_zz`, `P`.
    pub const N2: &str = "n2";
    /// Coordination number `2 (load-bearing pairs) / N`.
    pub const COORDINATION: &str = "coordination";
    /// The last accepted step, `t_St` (runs with the adaptive step only).
    pub const TIME_STEP: &str = "dt";

    /// The separation columns of the pairs load-bearing at `t = 0`, in their order.
    pub const SEPARATION: [&str; 8] = [
        OPEN_2H0,
        OPEN_10H0,
        OPEN_CUTOFF,
        BEARING_FRACTION,
        TENSION_FRACTION,
        HERTZ_FRACTION,
        GAP_MEDIAN,
        COORDINATION,
    ];
}
