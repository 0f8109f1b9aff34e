//! The strain history of one run, read from its `series.csv`.
//!
//! The file has a header line and one row per sample. Only `t` (time, t_St) and `gamma` (nominal
//! shear strain, dimensionless) are required; the other columns `softdyn shear` writes
//! (`gamma_dot` in 1/t_St, `height` in d, `tau_applied`, `sigma_xy`, `p_yy` in P, `pairs`,
//! `kinetic_energy` in P d^3, and the separation columns of the pairs load-bearing at t = 0:
//! `open_2h0`, `open_10h0`, `open_cutoff`, `bearing_fraction`, `tension_fraction`,
//! `hertz_fraction` as fractions of that set, `gap_median` in h0, and `coordination`, the
//! number of load-bearing pairs now times 2 / N) are read when present. Unknown
//! columns are ignored, in any order.
//!
//! Checks, each a clear [`AnalysisError`] naming file, line and column:
//! - every field of a known column parses as a finite number (`NaN`, `inf`, `abc` are refused);
//! - every line has as many fields as the header; a short *last* line is reported as
//!   [`AnalysisError::Truncated`] (the file was cut while being written), a short line elsewhere
//!   as [`AnalysisError::Ragged`]. A last line with all its fields but no final newline is
//!   accepted (nothing can tell a cut number from a short one);
//! - `t` increases strictly.
//!
//! A series with few rows is *valid* here; whether it is long enough for a Delta is decided by
//! [`crate::delta::analyze`] (which answers [`AnalysisError::TooShort`]).

use crate::error::{AnalysisError, io_err};
use std::io::Read;
use std::path::Path;

/// The optional columns [`Series`] reads when present, in the order of its fields.
pub const OPTIONAL_COLUMNS: [&str; 15] = [
    "gamma_dot",
    "height",
    "tau_applied",
    "sigma_xy",
    "p_yy",
    "pairs",
    "kinetic_energy",
    "open_2h0",
    "open_10h0",
    "open_cutoff",
    "bearing_fraction",
    "tension_fraction",
    "hertz_fraction",
    "gap_median",
    "coordination",
];

/// One run's time series in MODEL.md units: `t` in t_St, `gamma` the nominal shear strain.
/// All columns have the same length; `t` increases strictly; every value is finite.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Where the series was read from (a path, or a name given by the caller).
    pub source: String,
    /// Time, t_St.
    pub t: Vec<f64>,
    /// Nominal shear strain gamma (1 = 100 %).
    pub gamma: Vec<f64>,
    /// Shear rate d gamma / dt, 1/t_St.
    pub gamma_dot: Option<Vec<f64>>,
    /// Cell height H, d.
    pub height: Option<Vec<f64>>,
    /// Applied shear stress tau(t), P.
    pub tau_applied: Option<Vec<f64>>,
    /// Internal shear stress sigma_xy, P.
    pub sigma_xy: Option<Vec<f64>>,
    /// Internal normal pressure -sigma_yy, P.
    pub p_yy: Option<Vec<f64>>,
    /// Number of pairs within the cut-off.
    pub pairs: Option<Vec<f64>>,
    /// Kinetic energy of the particles, P d^3.
    pub kinetic_energy: Option<Vec<f64>>,
    /// Fraction of the pairs load-bearing at t = 0 (the set S0) whose gap has exceeded 2 h0 at
    /// least once.
    pub open_2h0: Option<Vec<f64>>,
    /// Fraction of S0 whose gap has exceeded 10 h0 at least once.
    pub open_10h0: Option<Vec<f64>>,
    /// Fraction of S0 whose gap has exceeded the interaction cut-off at least once.
    pub open_cutoff: Option<Vec<f64>>,
    /// Fraction of S0 load-bearing now.
    pub bearing_fraction: Option<Vec<f64>>,
    /// Fraction of S0 pulled now (tensile normal force).
    pub tension_fraction: Option<Vec<f64>>,
    /// Fraction of S0 with |delta_n| > h (Hertz side) now.
    pub hertz_fraction: Option<Vec<f64>>,
    /// Median gap h / h0 of the pairs of S0 within the cut-off.
    pub gap_median: Option<Vec<f64>>,
    /// Coordination number now, 2 (load-bearing pairs) / N.
    pub coordination: Option<Vec<f64>>,
}

impl Series {
    /// Build a series from its two required columns (`t` in t_St, `gamma`), checking lengths,
    /// finiteness and that `t` increases strictly ([`Series::validate`]). `source` names it in error messages, whose
    /// line numbers are those of the equivalent CSV file (row `i`, 0-based, on line `i + 2`).
    pub fn from_columns(
        source: &str,
        t: Vec<f64>,
        gamma: Vec<f64>,
    ) -> Result<Series, AnalysisError> {
        let s = Series::bare(source.to_string(), t, gamma);
        s.validate()?;
        Ok(s)
    }

    /// Check what every reader guarantees (the fields are public, so a series built by hand may
    /// break it): all columns as long as `t`, `t` and `gamma` finite, `t` strictly increasing.
    /// Line numbers in the errors are those of the equivalent CSV file (row `i` on line `i + 2`).
    pub fn validate(&self) -> Result<(), AnalysisError> {
        let source = &self.source;
        let (t, gamma) = (&self.t, &self.gamma);
        let optional = [
            ("gamma_dot", &self.gamma_dot),
            ("height", &self.height),
            ("tau_applied", &self.tau_applied),
            ("sigma_xy", &self.sigma_xy),
            ("p_yy", &self.p_yy),
            ("pairs", &self.pairs),
            ("kinetic_energy", &self.kinetic_energy),
            ("open_2h0", &self.open_2h0),
            ("open_10h0", &self.open_10h0),
            ("open_cutoff", &self.open_cutoff),
            ("bearing_fraction", &self.bearing_fraction),
            ("tension_fraction", &self.tension_fraction),
            ("hertz_fraction", &self.hertz_fraction),
            ("gap_median", &self.gap_median),
            ("coordination", &self.coordination),
        ];
        let lengths = std::iter::once(("gamma", gamma.len())).chain(
            optional
                .iter()
                .filter_map(|(n, c)| c.as_ref().map(|c| (*n, c.len()))),
        );
        for (name, len) in lengths {
            if len != t.len() {
                return Err(AnalysisError::LengthMismatch {
                    what: format!("{source}: columns t and {name}"),
                    left: t.len(),
                    right: len,
                });
            }
        }
        for (col, name, v) in [(1usize, "t", t), (2, "gamma", gamma)] {
            if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(AnalysisError::NonFinite {
                    file: source.clone(),
                    line: i as u64 + 2,
                    column: col,
                    name: name.to_string(),
                    value: x.to_string(),
                });
            }
        }
        if let Some(i) = (1..t.len()).find(|&i| t[i] <= t[i - 1]) {
            return Err(AnalysisError::TimeNotIncreasing {
                file: source.clone(),
                line: i as u64 + 2,
                previous: t[i - 1],
                t: t[i],
            });
        }
        Ok(())
    }

    /// The series of `t` and `gamma` alone, unchecked.
    fn bare(source: String, t: Vec<f64>, gamma: Vec<f64>) -> Series {
        Series {
            source,
            t,
            gamma,
            gamma_dot: None,
            height: None,
            tau_applied: None,
            sigma_xy: None,
            p_yy: None,
            pairs: None,
            kinetic_energy: None,
            open_2h0: None,
            open_10h0: None,
            open_cutoff: None,
            bearing_fraction: None,
            tension_fraction: None,
            hertz_fraction: None,
            gap_median: None,
            coordination: None,
        }
    }

    /// Read a `series.csv` file (see the module documentation for the checks).
    pub fn from_path(path: &Path) -> Result<Series, AnalysisError> {
        let bytes = std::fs::read(path).map_err(|e| io_err(path, e))?;
        Series::from_bytes(&path.display().to_string(), &bytes)
    }

    /// Read a series from any reader; `source` names it in error messages.
    pub fn from_reader<R: Read>(source: &str, mut reader: R) -> Result<Series, AnalysisError> {
        let mut bytes = Vec::new();
        reader
            .read_to_end(&mut bytes)
            .map_err(|e| AnalysisError::Io {
                path: source.to_string(),
                message: e.to_string(),
            })?;
        Series::from_bytes(source, &bytes)
    }

    /// Parse the bytes of a `series.csv` file; `source` names it in error messages.
    pub fn from_bytes(source: &str, bytes: &[u8]) -> Result<Series, AnalysisError> {
        let file = source.to_string();
        let csv_err = |e: csv::Error| AnalysisError::Csv {
            file: file.clone(),
            line: e.position().map(|p| p.line()),
            message: e.to_string(),
        };
        let mut rdr = csv::ReaderBuilder::new()
            .has_headers(true)
            .flexible(true)
            .trim(csv::Trim::All)
            .from_reader(bytes);
        let header: Vec<String> = rdr
            .headers()
            .map_err(csv_err)?
            .iter()
            .map(str::to_string)
            .collect();
        if header.is_empty() || (header.len() == 1 && header[0].is_empty()) {
            return Err(AnalysisError::Empty { file });
        }
        for (i, name) in header.iter().enumerate() {
            if header[..i].contains(name) {
                return Err(AnalysisError::DuplicateColumn {
                    file,
                    column: name.clone(),
                });
            }
        }
        let find = |name: &str| header.iter().position(|h| h == name);
        let required = |name: &str| {
            find(name).ok_or_else(|| AnalysisError::MissingColumn {
                file: file.clone(),
                column: name.to_string(),
                header: header.clone(),
            })
        };
        let i_t = required("t")?;
        let i_gamma = required("gamma")?;
        // (column index in the file, destination slot) for every column we read.
        let mut wanted: Vec<(usize, &str)> = vec![(i_t, "t"), (i_gamma, "gamma")];
        for name in OPTIONAL_COLUMNS {
            if let Some(i) = find(name) {
                wanted.push((i, name));
            }
        }
        let mut cols: Vec<Vec<f64>> = vec![Vec::new(); wanted.len()];
        let expected = header.len();
        let mut record = csv::ByteRecord::new();
        // A short line is an error; which one (Truncated or Ragged) depends on whether
        // another line follows it.
        let mut short: Option<(u64, usize)> = None;
        let mut last_line = 1u64;
        loop {
            let more = rdr.read_byte_record(&mut record).map_err(csv_err)?;
            if !more {
                break;
            }
            let line = record.position().map_or(last_line + 1, |p| p.line());
            last_line = line;
            if let Some((l, found)) = short {
                return Err(AnalysisError::Ragged {
                    file,
                    line: l,
                    found,
                    expected,
                });
            }
            if record.len() != expected {
                if record.len() > expected {
                    return Err(AnalysisError::Ragged {
                        file,
                        line,
                        found: record.len(),
                        expected,
                    });
                }
                short = Some((line, record.len()));
                continue;
            }
            for (slot, &(ci, name)) in wanted.iter().enumerate() {
                let raw = &record[ci];
                let text = String::from_utf8_lossy(raw);
                let value: f64 = text.parse().map_err(|_| AnalysisError::NotANumber {
                    file: file.clone(),
                    line,
                    column: ci + 1,
                    name: name.to_string(),
                    value: text.to_string(),
                })?;
                if !value.is_finite() {
                    return Err(AnalysisError::NonFinite {
                        file: file.clone(),
                        line,
                        column: ci + 1,
                        name: name.to_string(),
                        value: text.to_string(),
                    });
                }
                cols[slot].push(value);
            }
            let t = &cols[0];
            let n = t.len();
            if n >= 2 && t[n - 1] <= t[n - 2] {
                return Err(AnalysisError::TimeNotIncreasing {
                    file,
                    line,
                    previous: t[n - 2],
                    t: t[n - 1],
                });
            }
        }
        if let Some((line, found)) = short {
            return Err(AnalysisError::Truncated {
                file,
                line,
                found,
                expected,
            });
        }
        let mut it = cols.into_iter();
        let t = it.next().unwrap_or_default();
        let gamma = it.next().unwrap_or_default();
        let mut s = Series::bare(file, t, gamma);
        for (&(_, name), col) in wanted[2..].iter().zip(it) {
            let slot = match name {
                "gamma_dot" => &mut s.gamma_dot,
                "height" => &mut s.height,
                "tau_applied" => &mut s.tau_applied,
                "sigma_xy" => &mut s.sigma_xy,
                "p_yy" => &mut s.p_yy,
                "pairs" => &mut s.pairs,
                "kinetic_energy" => &mut s.kinetic_energy,
                "open_2h0" => &mut s.open_2h0,
                "open_10h0" => &mut s.open_10h0,
                "open_cutoff" => &mut s.open_cutoff,
                "bearing_fraction" => &mut s.bearing_fraction,
                "tension_fraction" => &mut s.tension_fraction,
                "hertz_fraction" => &mut s.hertz_fraction,
                "gap_median" => &mut s.gap_median,
                "coordination" => &mut s.coordination,
                _ => continue,
            };
            *slot = Some(col);
        }
        Ok(s)
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when the series has no row.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}
