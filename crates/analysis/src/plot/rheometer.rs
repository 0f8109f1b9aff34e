//! The rheometer's figures: `mu_phi_vs_J.png` (the flow curve `mu(J)` and `phi(J)` with error
//! bars and the fits `mu_c + a J^n`, `phi_c - b J^m`) and `moduli_vs_omega.png` or
//! `moduli_vs_amplitude.png` (`G'` and `G''` against omega or gamma0).

use super::PlotOptions;
use super::delta_vs_h0::readable_log_range;
use super::frame::{Chart, PALETTE, build_chart, draw_legend, fs, nice, padded};
use super::render::{DrawResult, perr, render_atomic, white_root};
use crate::error::AnalysisError;
use crate::powerfit::PowerFit;
use crate::rheometer_sweep::{OscillationRow, RateFit, RateRow, RunLabel};
use plotters::coord::combinators::LogCoord;
use plotters::coord::ranged1d::Ranged;
use plotters::prelude::*;
use std::path::Path;

/// A series' legend text.
fn series_label(l: &RunLabel) -> String {
    format!("h0 = {}, {} modes", nice_number(l.h0), l.modes)
}

/// A compact number for a legend: `2e-3`, `0.01`, `0.1`.
fn nice_number(x: f64) -> String {
    if x != 0.0 && x.abs() < 5e-3 {
        format!("{x:.0e}")
    } else {
        format!("{x}")
    }
}

/// Whether two labels are of one series (modes, N, kappa, h0).
fn same_series(a: &RunLabel, b: &RunLabel) -> bool {
    a.modes == b.modes && a.n == b.n && a.kappa == b.kappa && a.h0 == b.h0
}

/// One point with its error bar: `(x, y, err, filled)`.
type Point = (f64, f64, f64, bool);

/// The points of one series on a chart with a log x axis: a circle a point (filled when
/// `filled`, open otherwise), a vertical bar of one error either side clipped to `[y0, y1]`,
/// the legend entry `label` (a circle, filled when `legend_filled`).
fn draw_points<Y: Ranged<ValueType = f64>>(
    chart: &mut Chart<'_, '_, LogCoord<f64>, Y>,
    pts: &[Point],
    colour: RGBColor,
    (y0, y1): (f64, f64),
    (label, legend_filled): (&str, bool),
) -> DrawResult {
    let bars: Vec<Vec<(f64, f64)>> = pts
        .iter()
        .filter(|p| p.2 > 0.0)
        .map(|&(x, y, e, _)| vec![(x, (y - e).max(y0)), (x, (y + e).min(y1))])
        .collect();
    chart
        .draw_series(
            bars.into_iter()
                .map(|p| PathElement::new(p, colour.stroke_width(2))),
        )
        .map_err(perr)?;
    chart
        .draw_series(pts.iter().map(|&(x, y, _, filled)| {
            let style = if filled {
                colour.filled()
            } else {
                colour.stroke_width(2)
            };
            Circle::new((x, y), 5, style)
        }))
        .map_err(perr)?
        .label(label)
        .legend(move |(x, y)| {
            let style = if legend_filled {
                colour.filled()
            } else {
                colour.stroke_width(2)
            };
            Circle::new((x + 10, y), 5, style)
        });
    Ok(())
}

/// `fit` drawn as a line over `[j0, j1]` (100 log-spaced points), `sign` times its prefactor
/// (the phi fit is stored as `phi_c + a J^m`), clipped to `[y0, y1]`.
fn draw_fit<Y: Ranged<ValueType = f64>>(
    chart: &mut Chart<'_, '_, LogCoord<f64>, Y>,
    fit: &PowerFit,
    (j0, j1): (f64, f64),
    (y0, y1): (f64, f64),
    colour: RGBColor,
) -> DrawResult {
    let line: Vec<(f64, f64)> = (0..=100)
        .map(|k| j0 * (j1 / j0).powf(k as f64 / 100.0))
        .map(|j| (j, fit.at(j)))
        .filter(|&(_, y)| y.is_finite() && y >= y0 && y <= y1)
        .collect();
    chart
        .draw_series(LineSeries::new(line, colour.stroke_width(1)))
        .map_err(perr)?;
    Ok(())
}

/// The smallest and largest of `xs` (positive, finite ones).
fn range(xs: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    xs.filter(|x| x.is_finite() && *x > 0.0)
        .fold(None, |r, x| match r {
            None => Some((x, x)),
            Some((a, b)) => Some((a.min(x), b.max(x))),
        })
}

/// `mu_phi_vs_J.png`: `mu(J)` (log-log, left) and `phi(J)` (log J, right) of every series,
/// one colour a series, steady points filled and drifting ones open, bars of one standard
/// error, and each series' fits as lines over the J range they were fitted on.
pub fn flow_curve_figure(
    rows: &[RateRow],
    fits: &[RateFit],
    path: &Path,
    opts: &PlotOptions,
) -> Result<(), AnalysisError> {
    let fail = |message: &str| AnalysisError::Plot {
        path: path.display().to_string(),
        message: message.to_string(),
    };
    let rows: Vec<&RateRow> = rows
        .iter()
        .filter(|r| r.viscous_number > 0.0 && r.mu > 0.0 && r.phi.is_finite())
        .collect();
    let (j0, j1) =
        range(rows.iter().map(|r| r.viscous_number)).ok_or_else(|| fail("no point with J > 0"))?;
    let (m0, m1) = range(rows.iter().map(|r| r.mu)).ok_or_else(|| fail("no point with mu > 0"))?;
    let (p0, p1) = rows
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
            (a.min(r.phi - r.phi_err), b.max(r.phi + r.phi_err))
        });
    let (jx0, jx1) = readable_log_range(j0 / 2.0, j1 * 2.0);
    let (my0, my1) = readable_log_range(m0 / 1.5, m1 * 1.5);
    let (py0, py1) = padded(p0, p1, 0.08);
    let title = opts.title.clone().unwrap_or_else(|| {
        "Flow curve at imposed pressure (filled: steady; open: the window drifts)".to_string()
    });
    render_atomic(path, opts, |tmp| {
        let root = white_root(tmp, opts)?;
        let root = root
            .titled(&title, ("sans-serif", fs(opts, 24.0)))
            .map_err(perr)?;
        let panels = root.split_evenly((1, 2));
        let half = PlotOptions {
            width: opts.width / 2,
            ..opts.clone()
        };
        let mut mu = build_chart(
            &panels[0],
            "μ = σ_xy / p_yy (lines: μ_c + a J^n)",
            18.0,
            &half,
            (jx0..jx1).log_scale(),
            (my0..my1).log_scale(),
        )?;
        let mut phi = build_chart(
            &panels[1],
            "φ (lines: φ_c − b J^m)",
            18.0,
            &half,
            (jx0..jx1).log_scale(),
            py0..py1,
        )?;
        let desc = ("sans-serif", fs(opts, 18.0));
        let labels = ("sans-serif", fs(opts, 14.0));
        mu.configure_mesh()
            .x_desc("J = η γ̇ / P")
            .y_desc("μ")
            .x_label_formatter(&|x| format!("{x:.0e}"))
            .y_label_formatter(&|y| nice(*y))
            .axis_desc_style(desc)
            .label_style(labels)
            .draw()
            .map_err(perr)?;
        phi.configure_mesh()
            .x_desc("J = η γ̇ / P")
            .y_desc("φ")
            .x_label_formatter(&|x| format!("{x:.0e}"))
            .y_label_formatter(&|y| format!("{y:.3}"))
            .axis_desc_style(desc)
            .label_style(labels)
            .draw()
            .map_err(perr)?;
        let mut drawn: Vec<&RunLabel> = Vec::new();
        for r in &rows {
            if drawn.iter().any(|l| same_series(l, &r.label)) {
                continue;
            }
            let colour = PALETTE[drawn.len() % PALETTE.len()];
            drawn.push(&r.label);
            let mine: Vec<&&RateRow> = rows
                .iter()
                .filter(|s| same_series(&s.label, &r.label))
                .collect();
            let label = series_label(&r.label);
            let pts = |y: fn(&RateRow) -> (f64, f64)| -> Vec<Point> {
                mine.iter()
                    .map(|s| {
                        let (v, e) = y(s);
                        (s.viscous_number, v, e, s.steady)
                    })
                    .collect()
            };
            draw_points(
                &mut mu,
                &pts(|s| (s.mu, s.mu_err)),
                colour,
                (my0, my1),
                (&label, true),
            )?;
            draw_points(
                &mut phi,
                &pts(|s| (s.phi, s.phi_err)),
                colour,
                (py0, py1),
                (&label, true),
            )?;
            if let Some(f) = fits.iter().find(|f| same_series(&f.series, &r.label)) {
                // Over the J range fitted only: no extrapolation drawn.
                let span = f.j_range.unwrap_or((j0, j1));
                if let Ok(m) = &f.mu {
                    draw_fit(&mut mu, m, span, (my0, my1), colour)?;
                }
                if let Ok(p) = &f.phi {
                    draw_fit(&mut phi, p, span, (py0, py1), colour)?;
                }
            }
        }
        draw_legend(&mut mu, SeriesLabelPosition::UpperLeft, 13.0, opts)?;
        root.present().map_err(perr)?;
        Ok(())
    })
}

/// What the moduli are drawn against.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModuliAxis {
    /// A frequency sweep: against omega, one curve a series and amplitude.
    Omega,
    /// An amplitude sweep: against gamma0, one curve a series and omega.
    Amplitude,
}

impl ModuliAxis {
    /// The axis of a sweep: the amplitude when the rows have several amplitudes and a single
    /// omega, omega otherwise.
    pub fn of(rows: &[OscillationRow]) -> ModuliAxis {
        let distinct = |f: fn(&OscillationRow) -> f64| {
            let mut v: Vec<u64> = rows.iter().map(|r| f(r).to_bits()).collect();
            v.sort_unstable();
            v.dedup();
            v.len()
        };
        if distinct(|r| r.amplitude) > 1 && distinct(|r| r.omega) == 1 {
            ModuliAxis::Amplitude
        } else {
            ModuliAxis::Omega
        }
    }

    /// The file name of the figure: `moduli_vs_omega.png` or `moduli_vs_amplitude.png`.
    pub fn file_name(self) -> &'static str {
        match self {
            ModuliAxis::Omega => "moduli_vs_omega.png",
            ModuliAxis::Amplitude => "moduli_vs_amplitude.png",
        }
    }

    /// `(the abscissa, the other variable)` of a row.
    fn split(self, r: &OscillationRow) -> (f64, f64) {
        match self {
            ModuliAxis::Omega => (r.omega, r.amplitude),
            ModuliAxis::Amplitude => (r.amplitude, r.omega),
        }
    }
}

/// `moduli_vs_omega.png` or `moduli_vs_amplitude.png` ([`ModuliAxis`]): `G'` (filled circles,
/// solid line) and `G''` (open circles, dashed line) against omega or gamma0, log-log, one
/// colour a series and value of the other variable, bars of the spread over the cycles.
/// Values `<= 0` cannot be drawn on the log axis and are left out (the title says how many).
pub fn moduli_figure(
    rows: &[OscillationRow],
    axis: ModuliAxis,
    path: &Path,
    opts: &PlotOptions,
) -> Result<(), AnalysisError> {
    let fail = |message: &str| AnalysisError::Plot {
        path: path.display().to_string(),
        message: message.to_string(),
    };
    let (w0, w1) =
        range(rows.iter().map(|r| axis.split(r).0)).ok_or_else(|| fail("no abscissa > 0"))?;
    let (g0, g1) = range(rows.iter().flat_map(|r| [r.g_storage, r.g_loss]))
        .ok_or_else(|| fail("no modulus > 0"))?;
    let dropped = rows
        .iter()
        .flat_map(|r| [r.g_storage, r.g_loss])
        .filter(|g| !(*g > 0.0 && g.is_finite()))
        .count();
    let mut title = opts
        .title
        .clone()
        .unwrap_or_else(|| "Storage (filled) and loss (open) moduli".to_string());
    if dropped > 0 {
        title.push_str(&format!("; {dropped} value(s) <= 0 not drawn"));
    }
    // Each log axis starts at a power of ten when it spans fewer than two, so that it has ticks.
    let (x0, x1) = readable_log_range(w0 / 2.0, w1 * 2.0);
    let (y0, y1) = readable_log_range(g0 / 2.0, g1 * 2.0);
    render_atomic(path, opts, |tmp| {
        let root = white_root(tmp, opts)?;
        let x_axis = (x0..x1).log_scale();
        let mut chart = build_chart(&root, &title, 22.0, opts, x_axis, (y0..y1).log_scale())?;
        chart
            .configure_mesh()
            .x_desc(match axis {
                ModuliAxis::Omega => "ω (1/t_St)",
                ModuliAxis::Amplitude => "γ0",
            })
            .y_desc("G', G'' (P)")
            .x_label_formatter(&|x| nice(*x))
            .y_label_formatter(&|y| nice(*y))
            .axis_desc_style(("sans-serif", fs(opts, 20.0)))
            .label_style(("sans-serif", fs(opts, 15.0)))
            .draw()
            .map_err(perr)?;
        let mut drawn: Vec<(&RunLabel, f64)> = Vec::new();
        for r in rows {
            let other = axis.split(r).1;
            if drawn
                .iter()
                .any(|(l, o)| same_series(l, &r.label) && *o == other)
            {
                continue;
            }
            let colour = PALETTE[drawn.len() % PALETTE.len()];
            drawn.push((&r.label, other));
            let mut mine: Vec<&OscillationRow> = rows
                .iter()
                .filter(|s| same_series(&s.label, &r.label) && axis.split(s).1 == other)
                .collect();
            mine.sort_by(|a, b| axis.split(a).0.total_cmp(&axis.split(b).0));
            let label = match axis {
                ModuliAxis::Omega => format!("{}, γ0 = {}", series_label(&r.label), other),
                ModuliAxis::Amplitude => format!("{}, ω = {}", series_label(&r.label), other),
            };
            for (storage, name) in [(true, "G'"), (false, "G''")] {
                let pts: Vec<Point> = mine
                    .iter()
                    .map(|s| {
                        let (g, sd) = if storage {
                            (s.g_storage, s.g_storage_sd)
                        } else {
                            (s.g_loss, s.g_loss_sd)
                        };
                        (axis.split(s).0, g, sd.unwrap_or(0.0), storage)
                    })
                    .filter(|p| p.1 > 0.0 && p.1.is_finite())
                    .collect();
                let line: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.1)).collect();
                if storage {
                    chart
                        .draw_series(LineSeries::new(line, colour.stroke_width(2)))
                        .map_err(perr)?;
                } else {
                    chart
                        .draw_series(DashedLineSeries::new(line, 8, 6, colour.stroke_width(2)))
                        .map_err(perr)?;
                }
                let entry = format!("{name}: {label}");
                draw_points(&mut chart, &pts, colour, (y0, y1), (&entry, storage))?;
            }
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 14.0, opts)?;
        root.present().map_err(perr)?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(omega: f64, amplitude: f64) -> OscillationRow {
        OscillationRow {
            label: RunLabel {
                run: format!("w-{omega}_a-{amplitude}"),
                modes: "normal".into(),
                n: 1000,
                kappa: 1e-3,
                h0: 2e-3,
                seed: 1,
            },
            omega,
            amplitude,
            g_storage: 5.0 / (1.0 + amplitude),
            g_storage_sd: Some(0.1),
            g_loss: 2.0,
            g_loss_sd: None,
            phase: 0.4,
            third_harmonic: amplitude,
            cycles: 4,
            stop_reason: None,
            unfinished: None,
        }
    }

    /// One omega and several amplitudes is an amplitude sweep, drawn against gamma0; anything
    /// else against omega; both figures are written.
    #[test]
    fn the_axis_follows_what_the_sweep_varies() {
        let amplitudes: Vec<_> = [1e-3, 1e-2, 0.1].iter().map(|&a| row(0.12, a)).collect();
        let omegas: Vec<_> = [0.01, 0.1, 1.0].iter().map(|&w| row(w, 0.01)).collect();
        assert_eq!(ModuliAxis::of(&amplitudes), ModuliAxis::Amplitude);
        assert_eq!(ModuliAxis::of(&omegas), ModuliAxis::Omega);
        assert_eq!(ModuliAxis::of(&amplitudes[..1]), ModuliAxis::Omega);
        let dir = std::env::temp_dir().join(format!("softdyn-moduli-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for (rows, axis) in [
            (&amplitudes, ModuliAxis::Amplitude),
            (&omegas, ModuliAxis::Omega),
        ] {
            let path = dir.join(axis.file_name());
            moduli_figure(rows, axis, &path, &PlotOptions::default()).unwrap();
            assert!(std::fs::read(&path).unwrap().starts_with(b"\x89PNG"));
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
