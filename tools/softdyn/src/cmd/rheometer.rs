//! `softdyn analyze` of a rheometer run (imposed rate, stress ramp, oscillation): the reading
//! its protocol calls for, written to `analysis.json` and reported; and `analyze --sweep` of
//! such runs: the flow-curve table with its fits, or the moduli table, and their figures.

use super::CmdResult;
use super::analyze::{distinct_folders, read_series, unfinished};
use crate::output::{BoxError, num, warn};
use crate::record::read_record;
use softdyn_analysis::atomic_write;
use softdyn_analysis::plot::{ModuliAxis, PlotOptions, flow_curve_figure, moduli_figure};
use softdyn_analysis::rheology::{self, Reading, RheometerRun};
use softdyn_analysis::rheometer_sweep::{
    FitSelection, OscillationRow, RateFit, RateRow, RunLabel, rate_fits, sort_rate_rows, table_csv,
};
use softdyn_experiment::shear::{RunRecord, ShearProtocol};
use softdyn_scene::ProtocolKind;
use softdyn_scene::run_folder::{self as files, ANALYSIS};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Analyses the rheometer run in `dir` (its `run.json` is `record`) and writes `out`:
/// `steady` for an imposed rate (after `transient_strain`), `oscillatory` for an oscillation,
/// `flow_curve` for a stress ramp ([`Reading::analysis_json`]).
pub fn analyze(dir: &Path, record: &RunRecord, out: &Path, transient_strain: f64) -> CmdResult {
    let series = read_series(&dir.join(files::SERIES))?;
    let p = &record.protocol;
    let source = dir.display().to_string();
    let Some(run) = RheometerRun::of(
        &source,
        p.kind,
        p.amplitude,
        p.omega,
        p.ramp_time,
        transient_strain,
    )?
    else {
        return Err("a creep run is analysed by the creep reading, not the rheometer's".into());
    };
    let t_end = series.t.last().copied().unwrap_or(0.0);
    let unfinished = unfinished(record, dir, t_end);
    if let Some(why) = &unfinished {
        warn(&format!(
            "{}: {why}; analysed as it is, the reading is of the series so far",
            dir.display()
        ));
    }
    let reading = rheology::read(&series, run)?;
    let json = reading.analysis_json(&series.source, p.kind.name(), unfinished.as_deref());
    let mut bytes = serde_json::to_vec_pretty(&json)?;
    bytes.push(b'\n');
    atomic_write(out, &bytes)?;
    let mut report = describe(&reading, &record.protocol);
    let _ = writeln!(report, "analysis: {}", out.display());
    Ok(report)
}

/// What `softdyn analyze` prints of a rheometer reading.
fn describe(reading: &Reading, p: &ShearProtocol) -> String {
    let mut report = String::new();
    match reading {
        Reading::Steady(s) => {
            let _ = writeln!(
                report,
                "steady shear: J = {} (gamma_dot = {} / t_St, p_yy = {} +- {} P), strain {} .. {} \
                 ({} rows)",
                num(s.viscous_number),
                num(s.shear_rate),
                num(s.p_yy.mean),
                num(s.p_yy.err),
                num(s.strain_window[0]),
                num(s.strain_window[1]),
                s.rows
            );
            for (name, e) in [("mu", s.mu), ("phi", s.phi), ("N1", s.n1), ("N2", s.n2)] {
                let _ = writeln!(report, "  {name} = {} +- {}", num(e.mean), num(e.err));
            }
            if let Some(c) = s.coordination {
                let _ = writeln!(report, "  coordination = {} +- {}", num(c.mean), num(c.err));
            }
            if !s.steady {
                let _ = writeln!(
                    report,
                    "  not steady: the halves of the window differ by {} (mu) and {} (phi) \
                     errors; run to a larger strain or drop a longer transient",
                    num(s.drift_sigma[0]),
                    num(s.drift_sigma[1])
                );
            }
        }
        Reading::Oscillatory(o) => {
            let _ = writeln!(
                report,
                "oscillation gamma0 = {}, omega = {} / t_St, {} cycles after the first:\n  G' = {} P, \
                 G'' = {} P, phase {} rad, I3/I1 = {}",
                num(o.amplitude),
                num(o.omega),
                o.cycles,
                num(o.g_storage),
                num(o.g_loss),
                num(o.phase),
                num(o.third_harmonic)
            );
        }
        Reading::FlowCurve(c) => {
            let _ = writeln!(
                report,
                "stress ramp {} .. {} P over {} t_St each way: {} points up, {} down",
                num(p.tau_min.unwrap_or(f64::NAN)),
                num(p.tau_max.unwrap_or(f64::NAN)),
                num(p.ramp_time.unwrap_or(f64::NAN)),
                c.up.len(),
                c.down.len()
            );
            for (branch, fit) in [("up", &c.fit_up), ("down", &c.fit_down)] {
                match fit {
                    Some(f) => {
                        let _ = writeln!(
                            report,
                            "  {branch}: Herschel-Bulkley tau_y = {} P, K = {}, n = {} (rms {} P, \
                             {} points)",
                            num(f.tau_y),
                            num(f.k),
                            num(f.n),
                            num(f.rms),
                            f.points
                        );
                    }
                    None => {
                        let _ = writeln!(report, "  {branch}: fewer than 3 flowing points, no fit");
                    }
                }
            }
        }
    }
    report
}

/// The runs of a rheometer sweep, of one protocol.
enum SweepRows {
    /// Imposed-rate runs.
    Rate(Vec<RateRow>),
    /// Oscillations.
    Oscillatory(Vec<OscillationRow>),
}

/// The `analysis.json` of the rheometer run in `dir`: the stored one when it is not older than
/// the series (or there is no series: light results), otherwise analysed now.
fn stored_or_fresh_analysis(
    dir: &Path,
    record: &RunRecord,
    transient_strain: f64,
) -> Result<serde_json::Value, BoxError> {
    let path = dir.join(ANALYSIS);
    let series = dir.join(files::SERIES);
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    let stale = series.is_file()
        && (!path.is_file() || modified(&series).is_none_or(|s| modified(&path) < Some(s)));
    if stale {
        analyze(dir, record, &path, transient_strain)?;
    }
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let json: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| format!("{}: not an analysis: {e}", path.display()))?;
    let stored = json["steady"]["transient_strain"].as_f64();
    if stored.is_some_and(|t| t != transient_strain) && !series.is_file() {
        warn(&format!(
            "{}: its analysis dropped a transient strain of {} (not {transient_strain}) and \
             there is no series.csv to redo it: used as it is",
            dir.display(),
            num(stored.unwrap_or(f64::NAN))
        ));
    } else if stored.is_some_and(|t| t != transient_strain) {
        analyze(dir, record, &path, transient_strain)?;
        return stored_or_fresh_analysis(dir, record, transient_strain);
    }
    Ok(json)
}

/// The table row of one rheometer run folder.
fn sweep_row(dir: &Path, transient_strain: f64, rows: &mut SweepRows) -> Result<(), BoxError> {
    let record = read_record(dir)?;
    let scene = &record.scene;
    let label = RunLabel {
        run: dir.display().to_string().trim_end_matches('/').to_owned(),
        modes: RunLabel::modes_name(scene.modes.sliding, scene.modes.rotation).to_owned(),
        n: scene.system.n,
        kappa: scene.material.kappa,
        h0: scene.material.h0,
        seed: scene.system.seed,
    };
    let kind = record.protocol.kind;
    let analysis = stored_or_fresh_analysis(dir, &record, transient_strain)?;
    let stop = record
        .stop_reason
        .and_then(|s| serde_json::to_value(s).ok())
        .and_then(|v| v.as_str().map(str::to_owned));
    match (rows, kind) {
        (SweepRows::Rate(v), ProtocolKind::Rate) => v.push(
            RateRow::from_analysis(
                label,
                record.protocol.shear_rate.unwrap_or(f64::NAN),
                record.protocol.constant_volume,
                stop,
                &analysis,
            )
            .map_err(|e| format!("{}/{ANALYSIS}: {e}", dir.display()))?,
        ),
        (SweepRows::Oscillatory(v), ProtocolKind::Oscillatory) => v.push(
            OscillationRow::from_analysis(label, stop, &analysis)
                .map_err(|e| format!("{}/{ANALYSIS}: {e}", dir.display()))?,
        ),
        (_, other) => {
            return Err(format!(
                "a {} run, not of the sweep's protocol (its first run's): sweep the protocols \
                 one at a time",
                other.name()
            )
            .into());
        }
    }
    Ok(())
}

/// `softdyn analyze --sweep` of rheometer runs (the protocol of the first run): imposed rates
/// give `flow_curve.csv`, `fits.json` and with `plot` `mu_phi_vs_J.png`; oscillations
/// `moduli.csv` and `moduli_vs_omega.png` (`moduli_vs_amplitude.png` for an amplitude sweep at
/// one omega). A folder that cannot be read is skipped with a
/// warning; a sweep of stress ramps is refused (each ramp is a flow curve of its own).
pub fn sweep(
    dirs: &[PathBuf],
    out: &Path,
    plot: bool,
    transient_strain: f64,
    selection: FitSelection,
) -> CmdResult {
    let first = read_record(&dirs[0])?;
    let mut rows = match first.protocol.kind {
        ProtocolKind::Rate => SweepRows::Rate(Vec::new()),
        ProtocolKind::Oscillatory => SweepRows::Oscillatory(Vec::new()),
        other => {
            return Err(format!(
                "{}: a {} run: --sweep tabulates imposed-rate runs or oscillations (analyse a \
                 stress ramp on its own: `softdyn analyze RUN_DIR`)",
                dirs[0].display(),
                other.name()
            )
            .into());
        }
    };
    std::fs::create_dir_all(out)
        .map_err(|e| format!("cannot create the folder '{}': {e}", out.display()))?;
    let mut skipped = 0usize;
    for dir in distinct_folders(dirs) {
        if let Err(e) = sweep_row(dir, transient_strain, &mut rows) {
            warn(&format!("skipping {}: {e}", dir.display()));
            skipped += 1;
        }
    }
    let mut report = String::new();
    let mut written = Vec::new();
    match &mut rows {
        SweepRows::Rate(rows) => {
            if rows.is_empty() {
                return Err(format!("none of the {} run folders could be read", dirs.len()).into());
            }
            sort_rate_rows(rows);
            let fits = rate_fits(rows, selection);
            let table = out.join("flow_curve.csv");
            atomic_write(&table, table_csv(rows)?.as_bytes())?;
            written.push(table);
            let json = serde_json::json!({
                "include_drifting": selection.include_drifting,
                "fit_j_max": selection.j_max,
                "fits": fits.iter().map(RateFit::to_json).collect::<Vec<_>>(),
            });
            let path = out.join("fits.json");
            let mut bytes = serde_json::to_vec_pretty(&json)?;
            bytes.push(b'\n');
            atomic_write(&path, &bytes)?;
            written.push(path);
            report.push_str(&rate_report(rows, &fits, selection));
            let png = out.join("mu_phi_vs_J.png");
            if plot {
                flow_curve_figure(
                    rows,
                    &fits,
                    &png,
                    &PlotOptions {
                        width: 1400,
                        height: 620,
                        title: None,
                    },
                )?;
                written.push(png);
            }
        }
        SweepRows::Oscillatory(rows) => {
            if rows.is_empty() {
                return Err(format!("none of the {} run folders could be read", dirs.len()).into());
            }
            rows.sort_by(|a, b| {
                (
                    a.label.h0,
                    a.label.modes.as_str(),
                    a.amplitude,
                    a.omega,
                    a.label.seed,
                )
                    .partial_cmp(&(
                        b.label.h0,
                        b.label.modes.as_str(),
                        b.amplitude,
                        b.omega,
                        b.label.seed,
                    ))
                    .unwrap_or(std::cmp::Ordering::Equal)
            });
            let table = out.join("moduli.csv");
            atomic_write(&table, table_csv(rows)?.as_bytes())?;
            written.push(table);
            report.push_str(&moduli_report(rows));
            let axis = ModuliAxis::of(rows);
            let png = out.join(axis.file_name());
            if plot {
                moduli_figure(rows, axis, &png, &PlotOptions::default())?;
                written.push(png);
            }
        }
    }
    if skipped > 0 {
        let _ = writeln!(report, "{skipped} run folder(s) skipped (see the warnings)");
    }
    for w in &written {
        let _ = writeln!(report, "written: {}", w.display());
    }
    Ok(report)
}

/// `value +- err`, both as [`num`] prints them (`-` for a missing error).
fn pm(value: f64, err: f64) -> String {
    if err.is_finite() {
        format!("{} +- {}", num(value), num(err))
    } else {
        format!("{} +- -", num(value))
    }
}

/// The table and the fits of an imposed-rate sweep as `softdyn analyze --sweep` prints them.
fn rate_report(rows: &[RateRow], fits: &[RateFit], selection: FitSelection) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<44} {:>6} {:>7} {:>9} {:>4} {:>18} {:>20} {:>6}",
        "run", "modes", "h0", "J", "seed", "mu", "phi", "steady"
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{:<44} {:>6} {:>7} {:>9} {:>4} {:>18} {:>20} {:>6}",
            r.label.run,
            r.label.modes,
            num(r.label.h0),
            num(r.viscous_number),
            r.label.seed,
            pm(r.mu, r.mu_err),
            pm(r.phi, r.phi_err),
            r.steady
        );
    }
    for f in fits {
        let l = &f.series;
        let _ = writeln!(
            s,
            "{} modes, N = {}, kappa = {}, h0 = {}: {} {} runs{} fitted{}",
            l.modes,
            l.n,
            num(l.kappa),
            num(l.h0),
            f.runs,
            if selection.include_drifting {
                "finished"
            } else {
                "steady"
            },
            selection
                .j_max
                .map_or(String::new(), |j| format!(" at J <= {}", num(j))),
            if f.left_out > 0 {
                format!(" ({} left out)", f.left_out)
            } else {
                String::new()
            }
        );
        for (name, fit, names, sign) in [
            ("mu ", &f.mu, ["mu_c", "a", "n"], 1.0),
            ("phi", &f.phi, ["phi_c", "b", "m"], -1.0),
        ] {
            match fit {
                Ok(p) => {
                    let _ = writeln!(
                        s,
                        "  {name}: {} = {}, {} = {}, {} = {} (chi2/dof = {}, {} points{})",
                        names[0],
                        pm(p.c, p.c_err),
                        names[1],
                        pm(sign * p.a, p.a_err),
                        names[2],
                        pm(p.p, p.p_err),
                        num(p.chi2_red),
                        p.points,
                        if p.at_bound {
                            ", exponent at the end of the scan"
                        } else {
                            ""
                        }
                    );
                }
                Err(why) => {
                    let _ = writeln!(s, "  {name}: not fitted: {why}");
                }
            }
        }
    }
    s
}

/// The moduli table as `softdyn analyze --sweep` prints it.
fn moduli_report(rows: &[OscillationRow]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<48} {:>7} {:>9} {:>9} {:>4} {:>9} {:>9} {:>7} {:>8}",
        "run", "h0", "omega", "gamma0", "seed", "G'", "G''", "phase", "I3/I1"
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{:<48} {:>7} {:>9} {:>9} {:>4} {:>9} {:>9} {:>7} {:>8}",
            r.label.run,
            num(r.label.h0),
            num(r.omega),
            num(r.amplitude),
            r.label.seed,
            num(r.g_storage),
            num(r.g_loss),
            num(r.phase),
            num(r.third_harmonic)
        );
    }
    s
}
