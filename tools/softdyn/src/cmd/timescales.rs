//! `softdyn timescales`: the paper's Eqs. (1)-(4) and Table I from SI inputs.

use super::CmdResult;
use crate::output::{log10_text, sci};
use clap::ValueEnum;
use serde::Serialize;
use softdyn_contact::timescales::{Preset, SiMaterial, TimeScales, log10_or_none};
use std::fmt::Write as _;

/// The four time scales of the paper's Eqs. (1)-(4), from SI inputs
///
/// Inputs are SI: --diameter d (m), --viscosity eta (Pa s), --young E (Pa), --stress P (Pa),
/// --density rho (kg/m^3; 0 for massless bubbles). With m = rho pi d^3 / 6 it prints, in
/// seconds and as log10(seconds):
///
///   t_i  = sqrt(m / (P d))   inertial time            (Eq. 1)
///   t_St = 3 pi eta / P      Stokes time              (Eq. 2)
///   t_c  = sqrt(m / (E d))   sound / collision time   (Eq. 3)
///   t_M  = eta / E           Maxwell relaxation time  (Eq. 4)
///
/// plus kappa = P / E and the Hertz crossover kappa^(2/3) d (m): a steric length h0 below it
/// starts a pair in the Hertz regime of Eq. (5). It also prints t_i/t_St and kappa, the two
/// numbers `softdyn two-body --ti .. --kappa ..` takes in reduced units.
///
/// --preset grains|bubbles gives the two rows of the paper's Table I (d = 1 mm in water);
/// explicit flags override single preset values. Without a preset all five inputs are needed.
///
/// Example: softdyn timescales --diameter 1e-3 --viscosity 1e-3 --young 1e10 --stress 1e7
/// --density 2e3
#[derive(Debug, clap::Args)]
#[command(verbatim_doc_comment)]
pub struct Args {
    /// Start from a row of the paper's Table I (grains: E = 1e10 Pa, P = 1e7 Pa,
    /// rho = 2e3 kg/m^3; bubbles: E = 1e2 Pa, P = 0.1 Pa, rho = 0; both d = 1 mm,
    /// eta = 1e-3 Pa s).
    #[arg(long, value_enum)]
    pub preset: Option<PresetArg>,
    /// Particle diameter d, in metres.
    #[arg(
        long,
        value_name = "M",
        required_unless_present = "preset",
        allow_hyphen_values = true
    )]
    pub diameter: Option<f64>,
    /// Liquid viscosity eta, in Pa s (water: 1e-3).
    #[arg(
        long,
        value_name = "PA_S",
        required_unless_present = "preset",
        allow_hyphen_values = true
    )]
    pub viscosity: Option<f64>,
    /// Young modulus E of the particles, in Pa (effective for bubbles: surface tension / d).
    #[arg(
        long,
        value_name = "PA",
        required_unless_present = "preset",
        allow_hyphen_values = true
    )]
    pub young: Option<f64>,
    /// Confining (osmotic) normal stress P, in Pa.
    #[arg(
        long,
        value_name = "PA",
        required_unless_present = "preset",
        allow_hyphen_values = true
    )]
    pub stress: Option<f64>,
    /// Particle density rho, in kg/m^3 (0: massless particles, t_i = t_c = 0).
    #[arg(
        long,
        value_name = "KG_M3",
        required_unless_present = "preset",
        allow_hyphen_values = true
    )]
    pub density: Option<f64>,
    /// Output format: an aligned table, one JSON object, or CSV with a header line.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

/// CLI spelling of [`Preset`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PresetArg {
    /// Elastic grains of Table I.
    Grains,
    /// Bubbles of Table I.
    Bubbles,
}

impl From<PresetArg> for Preset {
    fn from(p: PresetArg) -> Preset {
        match p {
            PresetArg::Grains => Preset::Grains,
            PresetArg::Bubbles => Preset::Bubbles,
        }
    }
}

/// Output formats of `timescales`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Human-readable table.
    Table,
    /// One JSON object (keys t_i, t_st, t_c, t_m in seconds, ...).
    Json,
    /// Header line and one data line.
    Csv,
}

/// One result line, flat so JSON and CSV share it.
#[derive(Debug, Serialize)]
struct Row {
    preset: Option<&'static str>,
    diameter: f64,
    viscosity: f64,
    young: f64,
    stress: f64,
    density: f64,
    mass: f64,
    t_i: f64,
    t_st: f64,
    t_c: f64,
    t_m: f64,
    log10_t_i: Option<f64>,
    log10_t_st: Option<f64>,
    log10_t_c: Option<f64>,
    log10_t_m: Option<f64>,
    kappa: f64,
    hertz_crossover: f64,
    ti_over_tst: f64,
    tm_over_tst: f64,
}

/// Runs `softdyn timescales`.
pub fn run(args: &Args) -> CmdResult {
    let preset = args.preset.map(Preset::from);
    let base = preset.map(Preset::material);
    let pick = |flag: Option<f64>, from_preset: Option<f64>, name: &str| {
        flag.or(from_preset)
            .ok_or_else(|| format!("--{name} is required without --preset"))
    };
    let material = SiMaterial {
        diameter: pick(args.diameter, base.map(|m| m.diameter), "diameter")?,
        viscosity: pick(args.viscosity, base.map(|m| m.viscosity), "viscosity")?,
        young: pick(args.young, base.map(|m| m.young), "young")?,
        stress: pick(args.stress, base.map(|m| m.stress), "stress")?,
        density: pick(args.density, base.map(|m| m.density), "density")?,
    };
    let ts = TimeScales::from_si(&material)?;
    // The paper's column only when the inputs are exactly a Table I row.
    let paper = preset.filter(|p| p.material() == material);
    let [l_i, l_st, l_c, l_m] = ts.log10_array();
    let row = Row {
        preset: preset.map(Preset::name),
        diameter: material.diameter,
        viscosity: material.viscosity,
        young: material.young,
        stress: material.stress,
        density: material.density,
        mass: ts.mass,
        t_i: ts.t_i,
        t_st: ts.t_st,
        t_c: ts.t_c,
        t_m: ts.t_m,
        log10_t_i: l_i,
        log10_t_st: l_st,
        log10_t_c: l_c,
        log10_t_m: l_m,
        kappa: ts.kappa,
        hertz_crossover: ts.hertz_crossover,
        ti_over_tst: ts.ti_over_tst,
        tm_over_tst: ts.tm_over_tst(),
    };
    match args.format {
        Format::Json => Ok(serde_json::to_string_pretty(&row)? + "\n"),
        Format::Csv => {
            let mut w = csv::Writer::from_writer(Vec::new());
            w.serialize(&row)?;
            Ok(String::from_utf8(w.into_inner()?)?)
        }
        Format::Table => Ok(table(&material, preset, &ts, paper)),
    }
}

fn table(m: &SiMaterial, preset: Option<Preset>, ts: &TimeScales, paper: Option<Preset>) -> String {
    let mut s = String::new();
    let label = preset.map_or(String::new(), |p| format!(" [preset {p}]"));
    let _ = writeln!(
        s,
        "input{label}: d = {} m, eta = {} Pa s, E = {} Pa, P = {} Pa, rho = {} kg/m^3 (m = {} kg)",
        sci(m.diameter),
        sci(m.viscosity),
        sci(m.young),
        sci(m.stress),
        sci(m.density),
        sci(ts.mass)
    );
    let paper_log = paper.map(Preset::paper_table_i_log10);
    let head_paper = if paper.is_some() {
        "  paper Table I"
    } else {
        ""
    };
    let _ = writeln!(
        s,
        "{:<5} {:<16} {:>12} {:>9}{head_paper}",
        "scale", "formula", "seconds", "log10(s)"
    );
    let names = ["t_i", "t_St", "t_c", "t_M"];
    let formulas = ["sqrt(m/(P d))", "3 pi eta/P", "sqrt(m/(E d))", "eta/E"];
    for (k, value) in ts.as_array().iter().enumerate() {
        let paper_cell = paper_log.map_or(String::new(), |row| {
            format!(
                "  {}",
                row[k].map_or_else(|| "0 s".to_owned(), |v| format!("1e{v} s"))
            )
        });
        let _ = writeln!(
            s,
            "{:<5} {:<16} {:>12} {:>9}{paper_cell}",
            names[k],
            formulas[k],
            sci(*value),
            log10_text(log10_or_none(*value))
        );
    }
    let _ = writeln!(s, "kappa = P/E = {}", sci(ts.kappa));
    let _ = writeln!(
        s,
        "Hertz crossover kappa^(2/3) d = {} m (h0 below it: Hertz regime of Eq. 5)",
        sci(ts.hertz_crossover)
    );
    let _ = writeln!(
        s,
        "reduced units (d = P = t_St = 1): t_i/t_St = {}, t_M/t_St = {}, kappa = {}",
        sci(ts.ti_over_tst),
        sci(ts.tm_over_tst()),
        sci(ts.kappa)
    );
    s
}
