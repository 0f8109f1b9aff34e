//! `softdyn analyze`: the creep time Delta of a run, or a sweep of runs with the fit
//! `Delta = b t_sep`.

use super::CmdResult;
use crate::output::{BoxError, num, warn};
use crate::record::read_record;
use softdyn_analysis::plot::{
    OverlayCurve, PlotOptions, delta_vs_h0_figure, gamma_figure, gamma_overlay_figure,
};
use softdyn_analysis::rheometer_sweep::FitSelection;
use softdyn_analysis::{
    ANALYSIS_SCHEMA_VERSION, Analysis, AnalysisError, BFit, DEFAULT_H_SEP, DeltaOptions, FitLine,
    RunParams, Series, State, SweepRow, analyze, fit_b, group_by_h0, t_sep_eq5, write_sweep_csv,
};
use softdyn_experiment::shear::RunRecord;
use softdyn_scene::run_folder::{self as files, ANALYSIS, GAMMA_PNG};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Extract the creep time Delta from gamma(t) (the paper's Fig. 2b), for one run or a sweep
///
///   softdyn analyze RUN_DIR [--plot]
///       reads RUN_DIR/series.csv and the ramp time beta from RUN_DIR/run.json, writes
///       RUN_DIR/analysis.json and, with --plot, RUN_DIR/gamma.png (RUN_DIR/series.csv may be
///       given for RUN_DIR; another file is read as with --series). A run that has not finished
///       (killed, still running, failed) is analysed as it is and said to be unfinished, in
///       the report and in analysis.json ("unfinished": why)
///   softdyn analyze --series FILE.csv [--beta 1] [--out analysis.json] [--plot]
///       any series with the columns t (t_St) and gamma; writes --out if given, and gamma.png
///       beside it (or beside the series)
///   softdyn analyze --sweep runs/*/ [--out DIR] [--plot]
///       one row per run (h0, kappa, tau, beta, seed, state, Delta, t_sep of Eq. (5),
///       Delta/t_sep) in DIR/sweep.csv, the fit Delta = b t_sep (least squares in log space,
///       b with its standard error), and with --plot DIR/delta_vs_h0.png (the paper's Fig. 3)
///       and DIR/gamma_overlay.png. A run without analysis.json (or with one older than its
///       series) is analysed first; a folder given twice is counted once. A run folder with run.json and analysis.json but no
///       series.csv (the light results of data/results/) is taken with its analysis as it is,
///       and left out of gamma_overlay.png only.
///   softdyn analyze RATE_OR_OSCILLATION_RUN_DIR
///       a rheometer run (imposed rate, oscillation, stress ramp): the reading its protocol
///       calls for in analysis.json (steady means after --transient-strain, the moduli, the
///       flow curve with its Herschel-Bulkley fits)
///   softdyn analyze --sweep rate_runs/*/ [--out DIR] [--plot] [--include-drifting]
///       imposed-rate runs: DIR/flow_curve.csv (one row a run: h0, J, seed, mu, phi, N1, N2,
///       coordination with their errors, the steady flag), DIR/fits.json (per modes, N,
///       kappa, h0: mu = mu_c + a J^n and phi = phi_c - b J^m with standard errors, over the
///       steady runs; --fit-j-max J: those up to J), with --plot DIR/mu_phi_vs_J.png;
///       oscillations: DIR/moduli.csv and
///       DIR/moduli_vs_omega.png (G', G'' against omega; DIR/moduli_vs_amplitude.png for an
///       amplitude sweep at one omega)
///
/// The rule: rows with t <= 3 beta (the elastic jump and the ramp; --skip-ramp) are skipped,
/// and with --max-strain those from the first one past that strain on;
/// one straight line is fitted to the creep phase and one to the flow phase, the breakpoint
/// chosen by least squares over all candidates; Delta is their intersection, measured from
/// t = 0. A run whose strain saturates below 100 % is "arrested", one that one line fits as well
/// as two is "no-creep"; neither has a Delta. Quality good/poor with the reasons
/// (docs/parts/analysis.md).
///
/// Units: t and Delta in t_St = 3 pi eta / P, h0 and h_sep in d, tau in P.
#[derive(Debug, clap::Args)]
#[command(verbatim_doc_comment)]
pub struct Args {
    /// The run folder (several with --sweep).
    #[arg(value_name = "RUN_DIR")]
    pub runs: Vec<PathBuf>,
    /// Analyse this series file instead of a run folder.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["runs", "sweep"])]
    pub series: Option<PathBuf>,
    /// Gather the run folders into sweep.csv and fit Delta = b t_sep.
    #[arg(long)]
    pub sweep: bool,
    /// Ramp time beta of the applied stress, in t_St (default: the run's, from run.json; 1 for
    /// --series).
    #[arg(
        long,
        value_name = "T_ST",
        allow_hyphen_values = true,
        conflicts_with = "sweep"
    )]
    pub beta: Option<f64>,
    /// Where to write: analysis.json for one run or series, the folder of sweep.csv and the
    /// figures for --sweep (default: the current folder).
    #[arg(long, value_name = "PATH")]
    pub out: Option<PathBuf>,
    /// Draw gamma.png (one run) or delta_vs_h0.png and gamma_overlay.png (--sweep).
    #[arg(long)]
    pub plot: bool,
    /// Separation gap h_sep of Eq. (5), in d, for t_sep (the paper: "of the order of d").
    #[arg(
        long,
        value_name = "D",
        default_value_t = DEFAULT_H_SEP,
        allow_hyphen_values = true
    )]
    pub h_sep: f64,
    /// Rows with t <= SKIP_RAMP * beta are left out of the fit (the elastic jump and the ramp).
    /// Lower it (e.g. 1) when the creep is shorter than 3 beta, as at large h0; with --sweep, a
    /// stored analysis made with another value is redone.
    #[arg(
        long,
        value_name = "BETAS",
        default_value_t = DeltaOptions::default().skip_ramp,
        allow_hyphen_values = true
    )]
    pub skip_ramp: f64,
    /// The fit ends before the first row with strain gamma > GAMMA (1 = 100 %); default: the
    /// whole run. Delta then compares runs at the same flow strain, which matters where the flow
    /// keeps accelerating (docs/results.md); with --sweep, a stored analysis made with another
    /// value is redone.
    #[arg(long, value_name = "GAMMA", allow_hyphen_values = true)]
    pub max_strain: Option<f64>,
    /// With --sweep, the creep time fitted and tabulated: `lines` (the two-line Delta), or the
    /// rate-rise reading, `rise-half` / `rise-90` (when the smoothed strain rate has completed
    /// half / 90 % of its rise from the creep to the flow rate; a run counts when it has that
    /// time and its strain passed 100 %).
    #[arg(long, value_enum, default_value_t = Reading::Lines, requires = "sweep")]
    pub reading: Reading,
    /// Rate runs: the strain dropped as the transient before the steady window (the means and
    /// their block-average errors are over gamma > this).
    #[arg(
        long,
        value_name = "STRAIN",
        default_value_t = 1.0,
        allow_hyphen_values = true
    )]
    pub transient_strain: f64,
    /// With --sweep of rate runs, fit mu(J) and phi(J) over the drifting runs too (their halves
    /// differ by more than three errors; by default only the steady ones are fitted).
    #[arg(long, requires = "sweep")]
    pub include_drifting: bool,
    /// With --sweep of rate runs, fit only the runs with J <= this (the power laws describe the
    /// approach to the quasi-static limit, not a jump to a jammed branch at large J).
    #[arg(long, value_name = "J", requires = "sweep", allow_hyphen_values = true)]
    pub fit_j_max: Option<f64>,
}

/// Which creep time a sweep fits and tabulates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Reading {
    /// The two-line Delta of the paper's Fig. 2b.
    Lines,
    /// The time the smoothed strain rate has completed half of its rise.
    RiseHalf,
    /// The time it has completed 90 % of its rise.
    #[value(name = "rise-90")]
    Rise90,
}

impl Reading {
    fn label(self) -> &'static str {
        match self {
            Reading::Lines => "Delta (two lines)",
            Reading::RiseHalf => "t_rise_half (half of the rate's rise)",
            Reading::Rise90 => "t_rise_90 (90 % of the rate's rise)",
        }
    }

    /// The row with its creep time replaced by this reading's: a run counts as flowing when
    /// it has the time and its strain passed 100 %.
    fn apply(self, row: SweepRow) -> Result<SweepRow, BoxError> {
        let t = match self {
            Reading::Lines => return Ok(row),
            Reading::RiseHalf => row.t_rise_half,
            Reading::Rise90 => row.t_rise_90,
        };
        let flows = row.final_strain.is_some_and(|g| g >= 1.0);
        let (state, delta) = match t {
            Some(t) if flows && t > 0.0 => (State::Flowing, Some(t)),
            _ if row.state == State::Flowing => (State::NoCreep, None),
            _ => (row.state, None),
        };
        let params = RunParams {
            h0: row.h0,
            kappa: row.kappa,
            tau: row.tau,
            beta: row.beta,
            seed: row.seed,
        };
        let mut out = SweepRow::new(&row.run, params, state, delta, None, row.t_sep_eq5)?;
        out.final_strain = row.final_strain;
        out.t_open_half_2h0 = row.t_open_half_2h0;
        out.t_open_half_10h0 = row.t_open_half_10h0;
        out.t_open_half_cutoff = row.t_open_half_cutoff;
        out.t_rise_half = row.t_rise_half;
        out.t_rise_90 = row.t_rise_90;
        out.dilation = row.dilation;
        out.gamma_dilation_90 = row.gamma_dilation_90;
        Ok(out)
    }
}

impl Args {
    /// The Delta options of the command line (`--skip-ramp`, `--max-strain`), the ramp time
    /// beta still the default: [`with_beta`] sets each run's own.
    fn fit_options(&self) -> DeltaOptions {
        DeltaOptions {
            skip_ramp: self.skip_ramp,
            max_strain: self.max_strain,
            ..DeltaOptions::default()
        }
    }
}

/// A number as [`num`] prints it, or `-` for none.
fn num_or_dash(x: Option<f64>) -> String {
    x.map_or("-".to_owned(), num)
}

/// `base` with the ramp time `beta` (t_St) of one run.
fn with_beta(base: &DeltaOptions, beta: f64) -> DeltaOptions {
    DeltaOptions { beta, ..*base }
}

/// Runs `softdyn analyze`.
pub fn run(args: &Args) -> CmdResult {
    if !(args.h_sep.is_finite() && args.h_sep > 0.0) {
        return Err(format!("--h-sep must be a positive length in d, got {}", args.h_sep).into());
    }
    if let Some(path) = &args.series {
        return analyze_series(path, args);
    }
    if args.runs.is_empty() {
        return Err("give a run folder, --series FILE, or --sweep RUN_DIR...".into());
    }
    if args.sweep {
        let out = args.out.clone().unwrap_or_else(|| PathBuf::from("."));
        if let Ok(record) = read_record(&args.runs[0])
            && !record.protocol.kind.is_creep()
        {
            if let Some(j) = args.fit_j_max
                && !(j.is_finite() && j > 0.0)
            {
                return Err(
                    format!("--fit-j-max must be a positive viscous number, got {j}").into(),
                );
            }
            let selection = FitSelection {
                include_drifting: args.include_drifting,
                j_max: args.fit_j_max,
            };
            return super::rheometer::sweep(
                &args.runs,
                &out,
                args.plot,
                args.transient_strain,
                selection,
            );
        }
        return sweep(
            &args.runs,
            &out,
            args.plot,
            args.h_sep,
            &args.fit_options(),
            args.reading,
        );
    }
    if args.runs.len() > 1 {
        return Err(format!(
            "{} run folders given: analyse one at a time, or add --sweep",
            args.runs.len()
        )
        .into());
    }
    let mut dir = args.runs[0].as_path();
    if dir.is_file() {
        // The series.csv of a run folder stands for the folder; any other file is a series.
        match dir.parent() {
            Some(parent)
                if dir.file_name().is_some_and(|n| n == files::SERIES)
                    && parent.join(files::RUN).is_file() =>
            {
                dir = parent;
            }
            _ => return analyze_series(dir, args),
        }
    }
    let out = args.out.clone().unwrap_or_else(|| dir.join(ANALYSIS));
    if let Ok(record) = read_record(dir)
        && !record.protocol.kind.is_creep()
    {
        return super::rheometer::analyze(dir, &record, &out, args.transient_strain);
    }
    let done = analyze_run(
        dir,
        args.beta,
        &args.fit_options(),
        args.h_sep,
        &out,
        args.plot,
    )?;
    Ok(report(
        &done.series,
        &done.analysis,
        done.record.as_ref(),
        args.h_sep,
        &done.written,
    ))
}

/// `softdyn analyze --series FILE` (and a file given in place of a run folder).
fn analyze_series(path: &Path, args: &Args) -> CmdResult {
    let beta = args.beta.unwrap_or(1.0);
    let series = read_series(path)?;
    let analysis = fit(&series, &with_beta(&args.fit_options(), beta))?;
    let mut written = Vec::new();
    if let Some(out) = &args.out {
        analysis.write_json(out)?;
        written.push(out.clone());
    }
    if args.plot {
        let dir = args
            .out
            .as_deref()
            .unwrap_or(path)
            .parent()
            .unwrap_or(Path::new(""));
        let png = dir.join(GAMMA_PNG);
        gamma_figure(&series, &analysis, &png, &PlotOptions::default())?;
        written.push(png);
    }
    Ok(report(&series, &analysis, None, args.h_sep, &written))
}

/// Reads a series file; a file without a header line (its first line all numbers) is told so.
pub fn read_series(path: &Path) -> Result<Series, BoxError> {
    Series::from_path(path).map_err(|e| match &e {
        AnalysisError::DuplicateColumn { .. } | AnalysisError::MissingColumn { .. } => {
            let first = std::fs::read_to_string(path)
                .ok()
                .and_then(|t| t.lines().next().map(str::to_owned))
                .unwrap_or_default();
            let numbers = !first.trim().is_empty()
                && first.split(',').all(|f| f.trim().parse::<f64>().is_ok());
            if numbers {
                format!(
                    "{}:1: the file has no header line (its first line, `{}`, is numbers): a \
                     series starts with a line naming its columns, at least t and gamma \
                     (`t,gamma,...`)",
                    path.display(),
                    first.trim()
                )
                .into()
            } else {
                BoxError::from(e)
            }
        }
        _ => BoxError::from(e),
    })
}

/// The series of an unfinished run, without the partial last line that a run being written
/// (or killed while writing) may have.
fn read_live_series(path: &Path) -> Result<Series, BoxError> {
    let bytes =
        std::fs::read(path).map_err(|e| format!("cannot read '{}': {e}", path.display()))?;
    let end = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    if end == bytes.len() {
        return read_series(path);
    }
    Ok(Series::from_bytes(
        &path.display().to_string(),
        &bytes[..end],
    )?)
}

/// [`analyze`], with the series' file named in the errors that lack it, and for a series too
/// short after the skipped ramp what can make it fit.
pub fn fit(series: &Series, options: &DeltaOptions) -> Result<Analysis, BoxError> {
    analyze(series, options).map_err(|e| match e {
        AnalysisError::TooShort { needed, .. } => format!(
            "{}: {e}; {}",
            series.source,
            too_short_remedy(series, options, needed)
        )
        .into(),
        other => other.into(),
    })
}

/// What makes a series that is too short for the fit (fewer than `needed` rows past the
/// skipped ramp) fit: a smaller `--skip-ramp` when the whole series holds enough rows, else a
/// longer run.
fn too_short_remedy(series: &Series, o: &DeltaOptions, needed: usize) -> String {
    let t = &series.t;
    let t_end = t.last().copied().unwrap_or(0.0);
    let ramp = if t_end <= o.skip_ramp * o.beta {
        format!(
            "the series ends at t = {} t_St, inside the skipped ramp (t <= {} beta = {} t_St)",
            num(t_end),
            o.skip_ramp,
            num(o.skip_ramp * o.beta)
        )
    } else {
        format!(
            "the series ends at t = {} t_St, soon after the skipped ramp (t <= {} beta = {} t_St)",
            num(t_end),
            o.skip_ramp,
            num(o.skip_ramp * o.beta)
        )
    };
    if t.len() < needed {
        return format!(
            "{ramp} and holds {} rows in all: shear longer (--t-max, --stop-strain) or sample \
             more often (--sample-every)",
            t.len()
        );
    }
    // The latest skip that still leaves `needed` rows, and one that leaves the later half.
    let latest = t[t.len() - needed] / o.beta;
    let skip = crate::ramp::skip_that_fits(t_end, o.beta);
    let skip = if skip.parse::<f64>().is_ok_and(|s| s < latest) {
        skip
    } else {
        "0".to_owned()
    };
    format!(
        "{ramp}: analyse it with --skip-ramp {skip} (the fit then starts during the ramp), or \
         shear again with a lower --tau or a higher --stop-strain"
    )
}

/// Why the run of `record` in `dir` is unfinished (`None`: it has finished): failed, still
/// running (its lock is held by a live process), or stopped without a stop reason (killed,
/// interrupted). `t_end` is where its series ends.
pub fn unfinished(record: &RunRecord, dir: &Path, t_end: f64) -> Option<String> {
    if let Some(f) = &record.failure {
        return Some(format!(
            "the run failed at t = {} t_St (step {}): {}",
            num(f.time),
            f.step,
            f.message
        ));
    }
    if record.stop_reason.is_some() {
        return None;
    }
    let so_far = format!(
        "its series ends at t = {} of t_max = {} t_St",
        num(t_end),
        num(record.protocol.t_max)
    );
    Some(match crate::lock::live_holder(dir) {
        Some(h) => format!("the run is still running ({}); {so_far}", h.describe()),
        None => format!(
            "the run has not finished (no stop reason in run.json: killed or interrupted; \
             `softdyn shear --resume {}` continues it); {so_far}",
            dir.display()
        ),
    })
}

/// A run folder's analysis and what was written.
pub struct RunAnalysis {
    /// The run's series.
    pub series: Series,
    /// Its analysis.
    pub analysis: Analysis,
    /// Its run.json (absent only when `--beta` was given for a folder without one).
    pub record: Option<RunRecord>,
    /// Files written.
    pub written: Vec<PathBuf>,
}

/// Analyses the run in `dir` with the options `base` (beta from its run.json unless `beta` is
/// given), with `t_sep` of Eq. (5) for `h_sep` (d) when run.json gives h0 and kappa, writes the
/// analysis to `out` and, with `plot`, gamma.png beside it.
pub fn analyze_run(
    dir: &Path,
    beta: Option<f64>,
    base: &DeltaOptions,
    h_sep: f64,
    out: &Path,
    plot: bool,
) -> Result<RunAnalysis, BoxError> {
    if !dir.is_dir() {
        return Err(format!("run folder '{}' does not exist", dir.display()).into());
    }
    let record = match (read_record(dir), beta) {
        (Ok(r), _) => Some(r),
        (Err(_), Some(_)) => None,
        // Suggest only what can work: --beta helps a folder that has a series.
        (Err(e), None) if dir.join(files::SERIES).is_file() => {
            return Err(format!("{e} (give --beta to analyse its series.csv anyway)").into());
        }
        (Err(e), None) => {
            return Err(format!(
                "{e}; it has no {} either: give the folder of a `softdyn shear` run, or a series \
                 file with --series",
                files::SERIES
            )
            .into());
        }
    };
    if let Some(r) = &record {
        crate::record::warn_if_packing_changed(dir, r);
    }
    let beta = beta.unwrap_or_else(|| record.as_ref().map_or(1.0, |r| r.protocol.beta));
    // The series of a run that is still running (or was killed) may end in a partial line.
    let live = record
        .as_ref()
        .is_some_and(|r| r.stop_reason.is_none() && r.failure.is_none());
    let series = if live {
        read_live_series(&dir.join(files::SERIES))?
    } else {
        read_series(&dir.join(files::SERIES))?
    };
    let mut analysis = fit(&series, &with_beta(base, beta))?;
    if let Some(r) = &record {
        let m = &r.scene.material;
        if let Ok(t_sep) = t_sep_eq5(m.h0, m.kappa, h_sep) {
            analysis.set_t_sep(t_sep, h_sep);
        }
        let t_end = series.t.last().copied().unwrap_or(0.0);
        analysis.unfinished = unfinished(r, dir, t_end);
        if let Some(why) = &analysis.unfinished {
            warn(&format!(
                "{}: {why}; analysed as it is, the verdict is of the series so far",
                dir.display()
            ));
        }
    }
    analysis.write_json(out)?;
    let mut written = vec![out.to_path_buf()];
    if plot {
        let png = out.parent().unwrap_or(Path::new("")).join(GAMMA_PNG);
        gamma_figure(&series, &analysis, &png, &PlotOptions::default())?;
        written.push(png);
    }
    Ok(RunAnalysis {
        series,
        analysis,
        record,
        written,
    })
}

fn line_text(l: &FitLine) -> String {
    let sign = if l.intercept < 0.0 { '-' } else { '+' };
    format!(
        "gamma = {} t {sign} {}   (t = {} .. {} t_St, {} rows, rms {})",
        num(l.slope),
        num(l.intercept.abs()),
        num(l.t_start),
        num(l.t_end),
        l.points,
        num(l.rms)
    )
}

/// The report of one analysis: state, Delta, both lines, quality, t_sep when the run's scene is
/// known, and the files written.
pub fn report(
    series: &Series,
    a: &Analysis,
    record: Option<&RunRecord>,
    h_sep: f64,
    written: &[PathBuf],
) -> String {
    let mut s = String::new();
    let w = &a.window;
    let _ = writeln!(
        s,
        "{}: {} rows, t = {} .. {} t_St; analysed t = {} .. {} ({} rows; elastic jump and ramp skipped: t <= {} = {} beta)",
        series.source,
        w.rows_total,
        num(series.t.first().copied().unwrap_or(f64::NAN)),
        num(series.t.last().copied().unwrap_or(f64::NAN)),
        num(w.t_start),
        num(w.t_end),
        w.rows,
        num(w.t_skip),
        a.options.skip_ramp
    );
    if let Some(cap) = a.options.max_strain {
        let _ = writeln!(
            s,
            "fit window   ends before the first row with gamma > {} (--max-strain)",
            num(cap)
        );
    }
    let state_note = match a.state {
        State::Flowing => String::new(),
        State::Arrested => format!(
            " (the strain saturates at {} < {}: no flow phase, no Delta)",
            num(a.final_strain),
            a.options.arrest_max_strain
        ),
        State::NoCreep => {
            " (one line fits as well as two: no creep phase to measure, no Delta)".to_owned()
        }
    };
    if let Some(why) = &a.unfinished {
        let _ = writeln!(
            s,
            "unfinished   {why}: the verdict below is of the series so far"
        );
    }
    let _ = writeln!(s, "state        {}{state_note}", a.state);
    if let Some(d) = a.delta {
        let q = a.quality.map_or("-", |q| match q {
            softdyn_analysis::Quality::Good => "good",
            softdyn_analysis::Quality::Poor => "poor",
        });
        let _ = writeln!(s, "Delta        {} t_St (quality {q})", num(d));
    }
    if let Some(l) = &a.creep_line {
        let _ = writeln!(s, "creep line   {}", line_text(l));
    }
    if let Some(l) = &a.flow_line {
        let label = if a.state == State::NoCreep {
            "single line "
        } else {
            "flow line   "
        };
        let _ = writeln!(s, "{label} {}", line_text(l));
    }
    let _ = writeln!(
        s,
        "fit          slope ratio {}, F = {}, rms {}; early rate {} / t_St, late rate {} / t_St, final strain {}",
        num_or_dash(a.slope_ratio),
        num_or_dash(a.f_statistic),
        num_or_dash(a.total_rms),
        num(a.early_rate),
        num(a.late_rate),
        num(a.final_strain)
    );
    if let Some(r) = record {
        let m = &r.scene.material;
        match t_sep_eq5(m.h0, m.kappa, h_sep) {
            Ok(t_sep) => {
                let ratio = a.delta.map_or(String::new(), |d| {
                    format!(": Delta / t_sep = {}", num(d / t_sep))
                });
                let _ = writeln!(
                    s,
                    "t_sep        {} t_St by Eq. (5) (h0 = {}, kappa = {}, h_sep = {h_sep}){ratio}",
                    num(t_sep),
                    m.h0,
                    m.kappa
                );
            }
            Err(e) => {
                let _ = writeln!(s, "t_sep        - ({e})");
            }
        }
    }
    if let Some(r) = &a.rate_rise {
        let at = |t: Option<f64>, g: Option<f64>| match (t, g) {
            (Some(t), Some(g)) => format!("t = {} t_St (gamma {})", num(t), num(g)),
            _ => "never".to_owned(),
        };
        let _ = writeln!(
            s,
            "rate rise    smoothed over {} t_St: from {} / t_St (t = {}) to the flow rate {} / t_St; half at {}, 90 % at {}",
            num(r.smoothing),
            num(r.rate_min),
            num(r.t_min),
            num(r.rate_flow),
            at(r.t_half, r.gamma_half),
            at(r.t_90, r.gamma_90)
        );
    }
    if let Some(d) = &a.dilation {
        let by = match (d.t_90, d.gamma_90) {
            (Some(t), Some(g)) => format!("90 % of it by t = {} t_St (gamma {})", num(t), num(g)),
            _ => "no dilation to time".to_owned(),
        };
        let _ = writeln!(
            s,
            "dilation     H = {} -> {} d ({:+.2} %), {by}",
            num(d.h_start),
            num(d.h_end),
            100.0 * d.relative
        );
    }
    if !a.pair_openings.is_empty() {
        let _ = writeln!(
            s,
            "pairs        half of the pairs load-bearing at t = 0 have opened past (first time, strain, / Delta, / t_sep):"
        );
        let t_sep =
            record.and_then(|r| t_sep_eq5(r.scene.material.h0, r.scene.material.kappa, h_sep).ok());
        for o in &a.pair_openings {
            let label = match o.column.as_str() {
                "open_2h0" => "2 h0",
                "open_10h0" => "10 h0",
                _ => "the cut-off",
            };
            match o.t {
                Some(t) => {
                    let _ = writeln!(
                        s,
                        "  {label:<12} t = {} t_St, gamma = {}, t/Delta = {}, t/t_sep = {}",
                        num(t),
                        num_or_dash(o.gamma),
                        num_or_dash(a.delta.map(|d| t / d)),
                        num_or_dash(t_sep.map(|ts| t / ts))
                    );
                }
                None => {
                    let _ = writeln!(s, "  {label:<12} never within the run");
                }
            }
        }
    }
    for reason in &a.reasons {
        let _ = writeln!(s, "  - {reason}");
    }
    if !written.is_empty() {
        let names: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
        let _ = writeln!(s, "written: {}", names.join(", "));
    }
    s
}

/// The name of a run folder in sweep.csv: the path as given, without a trailing separator.
fn run_name(dir: &Path) -> String {
    let s = dir.display().to_string();
    let trimmed = s.trim_end_matches('/');
    if trimmed.is_empty() {
        s
    } else {
        trimmed.to_owned()
    }
}

/// One run of a sweep: its row, and its series for the overlay (`None` for a folder of light
/// results: run.json and analysis.json without series.csv, whose analysis is used as it is).
fn sweep_run(
    dir: &Path,
    h_sep: f64,
    base: &DeltaOptions,
) -> Result<(SweepRow, Option<Series>), BoxError> {
    let record = read_record(dir)?;
    crate::record::warn_if_packing_changed(dir, &record);
    let series_path = dir.join(files::SERIES);
    let path = dir.join(ANALYSIS);
    let (analysis, series) = if !series_path.exists() && path.is_file() {
        let a = Analysis::read_json(&path)?;
        if with_beta(base, a.options.beta) != a.options {
            warn(&format!(
                "{}: its analysis.json was made with other options (skip_ramp {}, max_strain {}) and \
                 there is no series.csv to redo it: used as it is",
                dir.display(),
                a.options.skip_ramp,
                a.options.max_strain.map_or("none".to_owned(), num)
            ));
        }
        (a, None)
    } else {
        let series = read_series(&series_path)?;
        // An analysis is reused only when it is of the series as it is now, with these options.
        let options = with_beta(base, record.protocol.beta);
        let why = unfinished(&record, dir, series.t.last().copied().unwrap_or(0.0));
        let cached = Analysis::read_json(&path).ok().filter(|a| {
            a.version == ANALYSIS_SCHEMA_VERSION
                && a.window.rows_total == series.len()
                && a.options == options
                && a.unfinished == why
        });
        let analysis = match cached {
            Some(a) => a,
            None => {
                let mut a = fit(&series, &options)?;
                a.unfinished = why;
                a.write_json(&path)?;
                a
            }
        };
        (analysis, Some(series))
    };
    let m = &record.scene.material;
    let params = RunParams {
        h0: m.h0,
        kappa: m.kappa,
        tau: record.protocol.tau,
        beta: record.protocol.beta,
        seed: record.scene.system.seed,
    };
    let t_sep = t_sep_eq5(m.h0, m.kappa, h_sep)?;
    if let Some(why) = &analysis.unfinished {
        warn(&format!("{}: {why}; analysed as it is", dir.display()));
    } else if record.stop_reason.is_none() {
        warn(&format!(
            "{}: the run has not finished (no stop reason in run.json); analysed as it is",
            dir.display()
        ));
    }
    let row = SweepRow::from_analysis(&run_name(dir), params, &analysis, t_sep)?;
    Ok((row, series))
}

fn b_text(fit: &BFit) -> String {
    let mut s = match (fit.b_se, fit.b_interval) {
        (Some(se), Some((lo, hi))) => format!(
            "b = {} ± {} (one sigma [{}, {}]; spread of ln(Delta/t_sep) {})",
            num(fit.b),
            num(se),
            num(lo),
            num(hi),
            fit.ln_ratio_sd.map_or("-".to_owned(), num)
        ),
        _ => format!("b = {} (a single run: no uncertainty)", num(fit.b)),
    };
    let _ = write!(
        s,
        ", n = {} flowing runs ({} poor), {} not used (arrested or no-creep); Delta/t_sep in [{}, {}]; the paper: b ~ 3",
        fit.runs,
        fit.poor,
        fit.excluded,
        num(fit.ratio_min),
        num(fit.ratio_max)
    );
    s
}

/// The legend texts of the runs in gamma_overlay.png: each run's name without the
/// `_`-separated parts that every run shares (`h0-0.1_tau-0.5_seed-1` and
/// `h0-1e-3_tau-0.5_seed-1` become `h0-0.1` and `h0-1e-3`), so that the curves are told apart
/// by what differs; the whole name when nothing is shared or nothing is left. The state is not
/// in the label, as [`gamma_overlay_figure`] adds it itself.
fn overlay_labels(rows: &[SweepRow]) -> Vec<String> {
    let parts: Vec<Vec<&str>> = rows.iter().map(|r| r.run.split('_').collect()).collect();
    let shared = |p: &str| rows.len() > 1 && parts.iter().all(|q| q.contains(&p));
    parts
        .iter()
        .zip(rows)
        .map(|(p, r)| {
            let own: Vec<&str> = p.iter().copied().filter(|x| !shared(x)).collect();
            if own.is_empty() || own.len() == p.len() {
                r.run.clone()
            } else {
                own.join(" ")
            }
        })
        .collect()
}

/// The spread over seeds at each h0 (mean ± sample standard deviation of Delta over the flowing
/// runs, their range, and `3 t_sep`, the paper's curve), when some h0 has several runs and all
/// runs share tau, beta and kappa (otherwise a group would mix them); empty otherwise.
fn seed_statistics(rows: &[SweepRow]) -> String {
    let r0 = &rows[0];
    let shared = rows
        .iter()
        .all(|r| r.tau == r0.tau && r.beta == r0.beta && r.kappa == r0.kappa);
    let groups = group_by_h0(rows);
    if !shared || groups.iter().all(|g| g.runs < 2) {
        return String::new();
    }
    let mut s = format!(
        "spread over seeds per h0 (tau {}, beta {}; Delta over the flowing runs, t_St):\n\
         {:>9} {:>9} {:>22} {:>20} {:>9} {:>9}\n",
        num(r0.tau),
        num(r0.beta),
        "h0",
        "flowing",
        "Delta mean ± sd",
        "range",
        "3 t_sep",
        "Delta/t"
    );
    for g in &groups {
        let mean_sd = match (g.delta_mean, g.delta_std) {
            (Some(m), Some(sd)) => format!("{} ± {}", num(m), num(sd)),
            (m, _) => num_or_dash(m),
        };
        let range = match (g.delta_min, g.delta_max) {
            (Some(lo), Some(hi)) => format!("[{}, {}]", num(lo), num(hi)),
            _ => "-".to_owned(),
        };
        let _ = writeln!(
            s,
            "{:>9} {:>9} {:>22} {:>20} {:>9} {:>9}",
            num(g.key),
            format!("{} / {}", g.flowing, g.runs),
            mean_sd,
            range,
            num(3.0 * g.t_sep_eq5),
            num_or_dash(g.ratio_mean)
        );
    }
    s
}

/// The folders of `dirs`, each once: a folder named twice (`runs/a` and `runs/a/`, or through a
/// link) is counted once, with a warning.
pub(super) fn distinct_folders(dirs: &[PathBuf]) -> Vec<&PathBuf> {
    let mut seen: Vec<PathBuf> = Vec::new();
    let mut out = Vec::new();
    for dir in dirs {
        let key = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.clone());
        if seen.contains(&key) {
            warn(&format!(
                "{} is given more than once: counted once",
                dir.display()
            ));
        } else {
            seen.push(key);
            out.push(dir);
        }
    }
    out
}

/// `softdyn analyze --sweep`.
fn sweep(
    dirs: &[PathBuf],
    out: &Path,
    plot: bool,
    h_sep: f64,
    base: &DeltaOptions,
    reading: Reading,
) -> CmdResult {
    std::fs::create_dir_all(out)
        .map_err(|e| format!("cannot create the folder '{}': {e}", out.display()))?;
    let mut rows = Vec::new();
    let mut curves = Vec::new();
    let mut skipped = 0usize;
    for dir in distinct_folders(dirs) {
        match sweep_run(dir, h_sep, base)
            .and_then(|(row, series)| Ok((reading.apply(row)?, series)))
        {
            Ok((row, series)) => {
                rows.push(row);
                curves.push(series);
            }
            Err(e) => {
                warn(&format!("skipping {}: {e}", dir.display()));
                skipped += 1;
            }
        }
    }
    if rows.is_empty() {
        return Err(format!("none of the {} run folders could be analysed", dirs.len()).into());
    }
    let csv = out.join("sweep.csv");
    write_sweep_csv(&csv, &rows)?;
    let mut written = vec![csv];
    let mut s = String::new();
    if reading != Reading::Lines {
        let _ = writeln!(
            s,
            "reading: {} in the Delta column and the fit",
            reading.label()
        );
    }
    let _ = writeln!(
        s,
        "{:<32} {:>9} {:>9} {:>6} {:>5} {:>6} {:>9} {:>10} {:>9} {:>9}",
        "run", "h0", "kappa", "tau", "beta", "seed", "state", "Delta", "t_sep", "Delta/t"
    );
    for r in &rows {
        let _ = writeln!(
            s,
            "{:<32} {:>9} {:>9} {:>6} {:>5} {:>6} {:>9} {:>10} {:>9} {:>9}",
            r.run,
            num(r.h0),
            num(r.kappa),
            num(r.tau),
            num(r.beta),
            r.seed,
            r.state.as_str(),
            num_or_dash(r.delta),
            num(r.t_sep_eq5),
            num_or_dash(r.ratio)
        );
    }
    if skipped > 0 {
        let _ = writeln!(s, "{skipped} run folder(s) skipped (see the warnings)");
    }
    s.push_str(&seed_statistics(&rows));
    let fit = fit_b(&rows);
    match &fit {
        Ok(f) => {
            let _ = writeln!(s, "fit Delta = b t_sep (h_sep = {h_sep} d): {}", b_text(f));
        }
        Err(e) => {
            let _ = writeln!(s, "fit Delta = b t_sep: not fitted ({e})");
        }
    }
    if plot {
        let kappa = rows[0].kappa;
        if rows.iter().any(|r| r.kappa != kappa) {
            warn(&format!(
                "the runs have several kappa: the t_sep curves of delta_vs_h0.png use kappa = {kappa}"
            ));
        }
        if fit.is_ok() {
            let png = out.join("delta_vs_h0.png");
            delta_vs_h0_figure(
                &rows,
                fit.as_ref().ok(),
                &|h0| t_sep_eq5(h0, kappa, h_sep).ok(),
                &png,
                &PlotOptions {
                    title: (reading != Reading::Lines)
                        .then(|| format!("Creep time read as {} against h0", reading.label())),
                    ..PlotOptions::default()
                },
            )?;
            written.push(png);
        } else {
            let _ = writeln!(s, "delta_vs_h0.png not drawn: no flowing run");
        }
        let labels = overlay_labels(&rows);
        let overlay: Vec<OverlayCurve<'_>> = rows
            .iter()
            .zip(&curves)
            .zip(&labels)
            .filter_map(|((r, series), label)| {
                series.as_ref().map(|series| OverlayCurve {
                    label,
                    series,
                    state: Some(r.state),
                })
            })
            .collect();
        let light = rows.len() - overlay.len();
        if overlay.is_empty() {
            let _ = writeln!(
                s,
                "gamma_overlay.png not drawn: no run folder has a series.csv"
            );
        } else {
            if light > 0 {
                let _ = writeln!(
                    s,
                    "gamma_overlay.png: {light} run(s) without series.csv left out"
                );
            }
            let png = out.join("gamma_overlay.png");
            gamma_overlay_figure(&overlay, &png, &PlotOptions::default())?;
            written.push(png);
        }
    }
    let names: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
    let _ = writeln!(s, "written: {}", names.join(", "));
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overlay_labels_keep_what_differs_and_leave_the_state_to_the_figure() {
        let p = RunParams {
            h0: 0.1,
            kappa: 1e-3,
            tau: 0.5,
            beta: 0.2,
            seed: 1,
        };
        let t_sep = t_sep_eq5(p.h0, p.kappa, 0.2).expect("t_sep");
        let names = [
            "h0-0.1_tau-0.5_beta-1_seed-1",
            "h0-1e-3_tau-0.5_beta-1_seed-1",
            "h0-1e-3_tau-0.2_beta-1_seed-1",
        ];
        for (state, delta) in [
            (State::Flowing, Some(2.0)),
            (State::Arrested, None),
            (State::NoCreep, None),
        ] {
            let rows: Vec<SweepRow> = names
                .iter()
                .map(|n| SweepRow::new(n, p, state, delta, None, t_sep).expect("row"))
                .collect();
            let labels = overlay_labels(&rows);
            assert_eq!(
                labels,
                ["h0-0.1 tau-0.5", "h0-1e-3 tau-0.5", "h0-1e-3 tau-0.2"]
            );
            assert!(labels.iter().all(|l| !l.contains(state.as_str())));
            // One run, or runs with the same name: the whole name.
            assert_eq!(overlay_labels(&rows[..1]), [names[0]]);
            assert_eq!(
                overlay_labels(&[rows[0].clone(), rows[0].clone()]),
                [names[0]; 2]
            );
        }
    }
}
