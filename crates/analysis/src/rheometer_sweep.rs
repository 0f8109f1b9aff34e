//! A sweep of rheometer runs: one table row per run (`flow_curve.csv` for imposed rates,
//! `moduli.csv` for oscillations) from each run's `analysis.json`, and the flow-curve fits
//! `mu = mu_c + a J^n`, `phi = phi_c - b J^m` per series (`fits.json`).
//!
//! A series is the runs of one (modes, N, kappa, h0): its seeds and rates together. Units are
//! those of `docs/model.md`: stresses in `P`, rates and `omega` in `1/t_St`, `J = eta
//! gamma_dot / P`.

use crate::powerfit::{PowerFit, fit_power};
use serde_json::Value;

/// What a run of a sweep is, from its `run.json`.
#[derive(Clone, Debug, PartialEq)]
pub struct RunLabel {
    /// The run folder as given.
    pub run: String,
    /// The modes sheared: `all`, `normal`, `sliding` or `rotation`.
    pub modes: String,
    /// Particles.
    pub n: usize,
    /// `kappa = P / E`.
    pub kappa: f64,
    /// The steric length, `d`.
    pub h0: f64,
    /// The packing's seed.
    pub seed: u64,
}

impl RunLabel {
    /// The modes' name of a scene's `[modes]` switches.
    pub fn modes_name(sliding: bool, rotation: bool) -> &'static str {
        match (sliding, rotation) {
            (true, true) => "all",
            (false, false) => "normal",
            (true, false) => "sliding",
            (false, true) => "rotation",
        }
    }

    /// The series the run belongs to: (modes, N, kappa, h0).
    fn series(&self) -> (String, usize, u64, u64) {
        (
            self.modes.clone(),
            self.n,
            self.kappa.to_bits(),
            self.h0.to_bits(),
        )
    }
}

/// One imposed-rate run of `flow_curve.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct RateRow {
    /// What the run is.
    pub label: RunLabel,
    /// The imposed shear rate, `1/t_St`.
    pub shear_rate: f64,
    /// Whether the cell's height was held (else the normal stress).
    pub constant_volume: bool,
    /// `J = eta gamma_dot / p_yy`.
    pub viscous_number: f64,
    /// `mu = sigma_xy / p_yy` and its standard error.
    pub mu: f64,
    /// The standard error of `mu`.
    pub mu_err: f64,
    /// The packing fraction.
    pub phi: f64,
    /// The standard error of `phi`.
    pub phi_err: f64,
    /// `N1 = sigma_xx - sigma_yy`, `P`.
    pub n1: f64,
    /// Its standard error.
    pub n1_err: f64,
    /// `N2 = sigma_yy - sigma_zz`, `P`.
    pub n2: f64,
    /// Its standard error.
    pub n2_err: f64,
    /// The coordination number, when measured.
    pub coordination: Option<f64>,
    /// Its standard error.
    pub coordination_err: Option<f64>,
    /// The normal stress `p_yy`, `P`.
    pub p_yy: f64,
    /// Its standard error.
    pub p_yy_err: f64,
    /// The strain at the end of the window.
    pub strain_end: f64,
    /// Rows in the window.
    pub rows: usize,
    /// Whether the window shows no drift (`steady` of the reading).
    pub steady: bool,
    /// The drift of `mu` between the window's halves, in combined errors.
    pub drift_sigma_mu: f64,
    /// The drift of `phi`, the same way.
    pub drift_sigma_phi: f64,
    /// Why the run stopped (`run.json`), if it did.
    pub stop_reason: Option<String>,
    /// Why the analysis is of an unfinished run, if it is.
    pub unfinished: Option<String>,
}

/// One oscillation of `moduli.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct OscillationRow {
    /// What the run is.
    pub label: RunLabel,
    /// `omega`, `1/t_St`.
    pub omega: f64,
    /// `gamma0`.
    pub amplitude: f64,
    /// `G'`, `P`.
    pub g_storage: f64,
    /// The spread (standard deviation) of `G'` over the cycles.
    pub g_storage_sd: Option<f64>,
    /// `G''`, `P`.
    pub g_loss: f64,
    /// The spread of `G''` over the cycles.
    pub g_loss_sd: Option<f64>,
    /// The phase angle, radians.
    pub phase: f64,
    /// The third harmonic's share `I3 / I1`.
    pub third_harmonic: f64,
    /// Whole cycles analysed.
    pub cycles: usize,
    /// Why the run stopped, if it did.
    pub stop_reason: Option<String>,
    /// Why the analysis is of an unfinished run, if it is.
    pub unfinished: Option<String>,
}

/// A number of `analysis.json` under `section.key`, or the key's name as the error.
fn number(section: &Value, key: &str) -> Result<f64, String> {
    section
        .get(key)
        .and_then(Value::as_f64)
        .ok_or_else(|| format!("`{key}` missing or not a number"))
}

/// The `unfinished` note of an `analysis.json`.
fn unfinished(analysis: &Value) -> Option<String> {
    analysis
        .get("unfinished")
        .and_then(Value::as_str)
        .map(str::to_owned)
}

impl RateRow {
    /// The row of an imposed-rate run from its `analysis.json` (its `steady` reading); errors
    /// name the key that is missing.
    pub fn from_analysis(
        label: RunLabel,
        shear_rate: f64,
        constant_volume: bool,
        stop_reason: Option<String>,
        analysis: &Value,
    ) -> Result<RateRow, String> {
        let s = analysis
            .get("steady")
            .ok_or("no `steady` reading (run `softdyn analyze` on the run)")?;
        let at = |key: &str| number(s, key).map_err(|e| format!("steady.{e}"));
        let window = s
            .get("strain_window")
            .and_then(Value::as_array)
            .and_then(|w| w.get(1))
            .and_then(Value::as_f64)
            .ok_or("steady.strain_window missing")?;
        Ok(RateRow {
            label,
            shear_rate,
            constant_volume,
            viscous_number: at("viscous_number")?,
            mu: at("mu")?,
            mu_err: at("mu_err")?,
            phi: at("phi")?,
            phi_err: at("phi_err")?,
            n1: at("n1")?,
            n1_err: at("n1_err")?,
            n2: at("n2")?,
            n2_err: at("n2_err")?,
            coordination: s.get("coordination").and_then(Value::as_f64),
            coordination_err: s.get("coordination_err").and_then(Value::as_f64),
            p_yy: at("p_yy")?,
            p_yy_err: at("p_yy_err")?,
            strain_end: window,
            rows: at("rows")? as usize,
            steady: s
                .get("steady")
                .and_then(Value::as_bool)
                .ok_or("steady.steady missing")?,
            drift_sigma_mu: at("drift_sigma_mu")?,
            drift_sigma_phi: at("drift_sigma_phi")?,
            stop_reason,
            unfinished: unfinished(analysis),
        })
    }
}

impl OscillationRow {
    /// The row of an oscillation from its `analysis.json` (its `oscillatory` reading).
    pub fn from_analysis(
        label: RunLabel,
        stop_reason: Option<String>,
        analysis: &Value,
    ) -> Result<OscillationRow, String> {
        let o = analysis
            .get("oscillatory")
            .ok_or("no `oscillatory` reading (run `softdyn analyze` on the run)")?;
        let at = |key: &str| number(o, key).map_err(|e| format!("oscillatory.{e}"));
        let cycles: Vec<[f64; 2]> = o
            .get("per_cycle")
            .and_then(|c| serde_json::from_value(c.clone()).ok())
            .unwrap_or_default();
        let spread =
            |i: usize| standard_deviation(&cycles.iter().map(|c| c[i]).collect::<Vec<_>>());
        Ok(OscillationRow {
            label,
            omega: at("omega")?,
            amplitude: at("amplitude")?,
            g_storage: at("g_storage")?,
            g_storage_sd: spread(0),
            g_loss: at("g_loss")?,
            g_loss_sd: spread(1),
            phase: at("phase")?,
            third_harmonic: at("third_harmonic")?,
            cycles: at("cycles")? as usize,
            stop_reason,
            unfinished: unfinished(analysis),
        })
    }
}

/// The sample standard deviation, `None` for fewer than two values.
fn standard_deviation(x: &[f64]) -> Option<f64> {
    (x.len() >= 2).then(|| {
        let m = x.iter().sum::<f64>() / x.len() as f64;
        (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt()
    })
}

/// The flow-curve fits of one series.
#[derive(Clone, Debug, PartialEq)]
pub struct RateFit {
    /// The series: its first run's label (modes, N, kappa, h0 are the series').
    pub series: RunLabel,
    /// Runs fitted.
    pub runs: usize,
    /// Runs of the series left out (drifting, unfinished, above `j_max`, or with a
    /// non-positive J).
    pub left_out: usize,
    /// `mu = mu_c + a J^n` (`c = mu_c`, `p = n`), or why there is none.
    pub mu: Result<PowerFit, String>,
    /// `phi = phi_c - b J^m` fitted as `phi_c + a J^m` (`b = -a`), or why there is none.
    pub phi: Result<PowerFit, String>,
    /// The smallest and largest J fitted (`None` without a run fitted).
    pub j_range: Option<(f64, f64)>,
}

/// The rows sorted by series, then J, then seed.
pub fn sort_rate_rows(rows: &mut [RateRow]) {
    rows.sort_by(|a, b| {
        (a.label.series(), a.viscous_number.to_bits(), a.label.seed).cmp(&(
            b.label.series(),
            b.viscous_number.to_bits(),
            b.label.seed,
        ))
    });
}

/// The fraction by which a run's J may exceed [`FitSelection::j_max`] and still be fitted: J is
/// measured (`gamma_dot / (3 pi p_yy)`), and `p_yy` is held at `P` to a fraction of a percent.
pub const J_MAX_SLACK: f64 = 0.01;

/// Which runs of a series [`rate_fits`] fits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitSelection {
    /// Fit the drifting windows too (a drifting window still has a mean, with an error that
    /// understates its uncertainty); otherwise the steady ones only.
    pub include_drifting: bool,
    /// Fit only the runs with `J <= j_max` (within [`J_MAX_SLACK`]; the power law describes the approach to the
    /// quasi-static limit, not the jump to a jammed branch at large J).
    pub j_max: Option<f64>,
}

/// The fits of every series of `rows` over its finished runs that `selection` takes.
pub fn rate_fits(rows: &[RateRow], selection: FitSelection) -> Vec<RateFit> {
    let mut keys: Vec<_> = rows.iter().map(|r| r.label.series()).collect();
    keys.sort();
    keys.dedup();
    keys.into_iter()
        .map(|key| {
            let mine: Vec<&RateRow> = rows.iter().filter(|r| r.label.series() == key).collect();
            let used: Vec<&RateRow> = mine
                .iter()
                .copied()
                .filter(|r| (r.steady || selection.include_drifting) && r.unfinished.is_none())
                .filter(|r| r.viscous_number > 0.0)
                .filter(|r| {
                    selection
                        .j_max
                        .is_none_or(|j| r.viscous_number <= j * (1.0 + J_MAX_SLACK))
                })
                .collect();
            let points = |y: fn(&RateRow) -> (f64, f64)| -> Vec<(f64, f64, Option<f64>)> {
                used.iter()
                    .map(|r| {
                        let (v, e) = y(r);
                        (r.viscous_number, v, Some(e))
                    })
                    .collect()
            };
            let j_range = used
                .iter()
                .map(|r| r.viscous_number)
                .fold(None, |acc, j| match acc {
                    None => Some((j, j)),
                    Some((lo, hi)) => Some((f64::min(lo, j), f64::max(hi, j))),
                });
            RateFit {
                j_range,
                series: mine[0].label.clone(),
                runs: used.len(),
                left_out: mine.len() - used.len(),
                mu: fit_power(&points(|r| (r.mu, r.mu_err))),
                phi: fit_power(&points(|r| (r.phi, r.phi_err))),
            }
        })
        .collect()
}

impl RateFit {
    /// The fit as `fits.json` holds it: `modes`, `n`, `kappa`, `h0`, `runs`, `left_out`, and
    /// `mu` (`model`, `mu_c`, `mu_c_err`, `a`, `a_err`, `n`, `n_err`) and `phi` (`model`,
    /// `phi_c`, `phi_c_err`, `b`, `b_err`, `m`, `m_err`), each with `chi2`, `dof`, `chi2_red`,
    /// `points`, `weighted`, `at_bound`; or `{"reason": ...}` where there is no fit.
    pub fn to_json(&self) -> Value {
        let part = |fit: &Result<PowerFit, String>, names: [&str; 4], sign: f64| match fit {
            Err(reason) => serde_json::json!({ "reason": reason }),
            Ok(f) => {
                let mut m = serde_json::Map::new();
                let mut put = |k: &str, v: Value| {
                    m.insert(k.to_owned(), v);
                };
                put("model", names[0].into());
                put(names[1], f.c.into());
                put(&format!("{}_err", names[1]), finite(f.c_err));
                put(names[2], (sign * f.a).into());
                put(&format!("{}_err", names[2]), finite(f.a_err));
                put(names[3], f.p.into());
                put(&format!("{}_err", names[3]), finite(f.p_err));
                put("chi2", f.chi2.into());
                put("dof", f.dof.into());
                put("chi2_red", f.chi2_red.into());
                put("points", f.points.into());
                put("weighted", f.weighted.into());
                put("at_bound", f.at_bound.into());
                Value::Object(m)
            }
        };
        serde_json::json!({
            "modes": self.series.modes,
            "n": self.series.n,
            "kappa": self.series.kappa,
            "h0": self.series.h0,
            "runs": self.runs,
            "left_out": self.left_out,
            "mu": part(&self.mu, ["mu = mu_c + a J^n", "mu_c", "a", "n"], 1.0),
            "phi": part(&self.phi, ["phi = phi_c - b J^m", "phi_c", "b", "m"], -1.0),
        })
    }
}

/// A number for JSON, `null` when not finite.
fn finite(x: f64) -> Value {
    if x.is_finite() { x.into() } else { Value::Null }
}

/// A row of a sweep table: its columns' names and its cells.
pub trait TableRow {
    /// The header line's names, in order.
    const COLUMNS: &'static [&'static str];
    /// The cells, in the order of [`TableRow::COLUMNS`]; an absent value is an empty cell.
    fn cells(&self) -> Vec<String>;
}

/// A number as a cell: the shortest text that reads back to the same `f64` (with an exponent
/// below 1e-5 and above 1e16).
fn cell(x: f64) -> String {
    format!("{x:?}")
}

/// An optional value as a cell (empty when absent).
fn cell_of<T: ToString>(x: &Option<T>) -> String {
    x.as_ref().map_or(String::new(), ToString::to_string)
}

impl RunLabel {
    /// The label's cells: run, modes, n, kappa, h0, seed.
    fn cells(&self) -> Vec<String> {
        vec![
            self.run.clone(),
            self.modes.clone(),
            self.n.to_string(),
            cell(self.kappa),
            cell(self.h0),
            self.seed.to_string(),
        ]
    }
}

impl TableRow for RateRow {
    const COLUMNS: &'static [&'static str] = &[
        "run",
        "modes",
        "n",
        "kappa",
        "h0",
        "seed",
        "shear_rate",
        "constant_volume",
        "J",
        "mu",
        "mu_err",
        "phi",
        "phi_err",
        "n1",
        "n1_err",
        "n2",
        "n2_err",
        "coordination",
        "coordination_err",
        "p_yy",
        "p_yy_err",
        "strain_end",
        "rows",
        "steady",
        "drift_sigma_mu",
        "drift_sigma_phi",
        "stop_reason",
        "unfinished",
    ];
    fn cells(&self) -> Vec<String> {
        let mut c = self.label.cells();
        c.push(cell(self.shear_rate));
        c.push(self.constant_volume.to_string());
        for x in [
            self.viscous_number,
            self.mu,
            self.mu_err,
            self.phi,
            self.phi_err,
            self.n1,
            self.n1_err,
            self.n2,
            self.n2_err,
        ] {
            c.push(cell(x));
        }
        c.push(self.coordination.map_or(String::new(), cell));
        c.push(self.coordination_err.map_or(String::new(), cell));
        for x in [self.p_yy, self.p_yy_err, self.strain_end] {
            c.push(cell(x));
        }
        c.push(self.rows.to_string());
        c.push(self.steady.to_string());
        c.push(cell(self.drift_sigma_mu));
        c.push(cell(self.drift_sigma_phi));
        c.push(cell_of(&self.stop_reason));
        c.push(cell_of(&self.unfinished));
        c
    }
}

impl TableRow for OscillationRow {
    const COLUMNS: &'static [&'static str] = &[
        "run",
        "modes",
        "n",
        "kappa",
        "h0",
        "seed",
        "omega",
        "amplitude",
        "g_storage",
        "g_storage_sd",
        "g_loss",
        "g_loss_sd",
        "phase",
        "third_harmonic",
        "cycles",
        "stop_reason",
        "unfinished",
    ];
    fn cells(&self) -> Vec<String> {
        let mut c = self.label.cells();
        for x in [self.omega, self.amplitude, self.g_storage] {
            c.push(cell(x));
        }
        c.push(self.g_storage_sd.map_or(String::new(), cell));
        c.push(cell(self.g_loss));
        c.push(self.g_loss_sd.map_or(String::new(), cell));
        c.push(cell(self.phase));
        c.push(cell(self.third_harmonic));
        c.push(self.cycles.to_string());
        c.push(cell_of(&self.stop_reason));
        c.push(cell_of(&self.unfinished));
        c
    }
}

/// The rows as CSV text with a header line ([`TableRow::COLUMNS`]).
pub fn table_csv<T: TableRow>(rows: &[T]) -> Result<String, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(T::COLUMNS).map_err(|e| e.to_string())?;
    for r in rows {
        w.write_record(r.cells()).map_err(|e| e.to_string())?;
    }
    let bytes = w.into_inner().map_err(|e| e.to_string())?;
    String::from_utf8(bytes).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn label(h0: f64, seed: u64) -> RunLabel {
        RunLabel {
            run: format!("runs/h0-{h0}_seed-{seed}"),
            modes: "normal".into(),
            n: 1000,
            kappa: 1e-3,
            h0,
            seed,
        }
    }

    fn analysis(j: f64, mu: f64, steady: bool) -> Value {
        serde_json::json!({"protocol": "rate", "steady": {
            "viscous_number": j, "shear_rate": 3.0 * std::f64::consts::PI * j,
            "mu": mu, "mu_err": 0.002, "phi": 0.65 - 0.3 * j.sqrt(), "phi_err": 1e-4,
            "n1": 0.0, "n1_err": 0.01, "n2": 0.0, "n2_err": 0.01, "p_yy": 1.0, "p_yy_err": 1e-6,
            "steady": steady, "drift_sigma_mu": 0.5, "drift_sigma_phi": 0.5,
            "transient_strain": 1.0, "strain_window": [1.0, 2.0], "rows": 200}})
    }

    /// Rows of two series are fitted apart, drifting runs left out unless asked, and a
    /// missing key names itself.
    #[test]
    fn series_are_fitted_apart_and_drifting_runs_left_out() {
        let mut rows = Vec::new();
        for (h0, mu_c) in [(2e-3, 0.1), (1e-2, 0.06)] {
            for (k, j) in [1e-5, 3e-5, 1e-4, 3e-4, 1e-3].into_iter().enumerate() {
                let mu = mu_c + 2.0 * f64::powf(j, 0.5);
                let a = analysis(j, mu, k != 2);
                rows.push(RateRow::from_analysis(label(h0, 1), 0.0, false, None, &a).unwrap());
            }
        }
        sort_rate_rows(&mut rows);
        let steady = FitSelection {
            include_drifting: false,
            j_max: None,
        };
        let fits = rate_fits(&rows, steady);
        assert_eq!(fits.len(), 2);
        for f in &fits {
            assert_eq!((f.runs, f.left_out), (4, 1));
            let want = if f.series.h0 == 2e-3 { 0.1 } else { 0.06 };
            let mu = f.mu.as_ref().unwrap();
            assert!(
                (mu.c - want).abs() < 1e-6 && (mu.p - 0.5).abs() < 1e-5,
                "{mu:?}"
            );
            let phi = f.phi.as_ref().unwrap();
            assert!((phi.c - 0.65).abs() < 1e-6, "{phi:?}");
            let json = f.to_json();
            assert!(
                (json["phi"]["b"].as_f64().unwrap() - 0.3).abs() < 1e-4,
                "{json}"
            );
        }
        let all = FitSelection {
            include_drifting: true,
            ..steady
        };
        assert_eq!(rate_fits(&rows, all)[0].runs, 5);
        let below = FitSelection {
            j_max: Some(1e-4),
            ..all
        };
        assert_eq!(rate_fits(&rows, below)[0].runs, 3);
        let mut bad = analysis(1e-3, 0.2, true);
        bad["steady"].as_object_mut().unwrap().remove("phi_err");
        let e = RateRow::from_analysis(label(2e-3, 1), 0.0, false, None, &bad).unwrap_err();
        assert!(e.contains("steady.`phi_err`"), "{e}");
        let csv = table_csv(&rows).unwrap();
        assert!(csv.starts_with("run,modes,n,kappa,h0,seed,shear_rate,constant_volume,J,mu,"));
        assert_eq!(csv.lines().count(), 11);
    }
}
