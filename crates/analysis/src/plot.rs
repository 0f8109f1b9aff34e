//! PNG figures like the paper's: `gamma.png` (Fig. 2b), `delta_vs_h0.png` (Fig. 3) and a
//! gamma(t) overlay of several runs (Figs. 2a and 4).
//!
//! Pure Rust (plotters' bitmap backend); the text uses DejaVu Sans, embedded from
//! `data/fonts/DejaVuSans.ttf` (licence beside it) and registered once as `sans-serif`.
//! Every PNG is rendered to a temporary file in the destination's folder and renamed over the
//! destination, so a reader never sees half a figure.

use crate::delta::{Analysis, State};
use crate::error::AnalysisError;
use crate::linefit::FitLine;
use crate::series::Series;
use crate::sweep::{BFit, SweepRow, group_by_h0};
use crate::util::{commit_temp, temp_path_beside};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;
use std::sync::OnceLock;

/// DejaVu Sans (Bitstream Vera licence, see `data/fonts/LICENSE-DejaVu.txt`).
static FONT: &[u8] = include_bytes!("../../../data/fonts/DejaVuSans.ttf");

/// Register the embedded font once; later calls return the first outcome.
fn ensure_font() -> Result<(), String> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .map_err(|_| "the embedded DejaVu Sans font could not be parsed".to_string())
    })
    .clone()
}

/// Size and title of a figure.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotOptions {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// Title above the chart (a default one when `None`).
    pub title: Option<String>,
}

impl Default for PlotOptions {
    fn default() -> Self {
        PlotOptions {
            width: 1000,
            height: 700,
            title: None,
        }
    }
}

/// One curve of [`gamma_overlay_figure`].
#[derive(Debug, Clone, Copy)]
pub struct OverlayCurve<'a> {
    /// Legend text (for example `h0 = 2e-3` or `D: tau = 0.2`).
    pub label: &'a str,
    /// The run's series.
    pub series: &'a Series,
    /// The run's state: when the curves' states differ, flowing runs are red and the others
    /// black, as in the paper's Fig. 4; otherwise each curve gets its own colour.
    pub state: Option<State>,
}

type DrawResult = Result<(), String>;

/// A font size in pixels for a 700-pixel-high figure, scaled to the figure's height.
fn fs(opts: &PlotOptions, base: f64) -> f64 {
    base * opts.height as f64 / 700.0
}

fn perr<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Render with `draw` into a temporary PNG beside `path`, then rename it over `path`.
fn render_atomic(
    path: &Path,
    opts: &PlotOptions,
    draw: impl FnOnce(&Path) -> DrawResult,
) -> Result<(), AnalysisError> {
    let fail = |message: String| AnalysisError::Plot {
        path: path.display().to_string(),
        message,
    };
    if opts.width < 200 || opts.height < 150 || opts.width > 10_000 || opts.height > 10_000 {
        return Err(fail(format!(
            "size {}x{} outside 200x150 ..= 10000x10000 pixels",
            opts.width, opts.height
        )));
    }
    ensure_font().map_err(fail)?;
    let tmp = temp_path_beside(path);
    match draw(&tmp) {
        Ok(()) if tmp.is_file() => commit_temp(&tmp, path),
        Ok(()) => Err(fail("the backend wrote no file".to_string())),
        Err(m) => {
            let _ = std::fs::remove_file(&tmp);
            Err(fail(m))
        }
    }
}

/// Keep at most about `4 * buckets` points of a curve for drawing: the minimum and maximum of
/// each of `buckets` consecutive runs of rows, in time order, so the drawn envelope (noise
/// included) is that of the full data.
fn decimate(t: &[f64], g: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let n = t.len().min(g.len());
    if n <= 4 * buckets.max(1) {
        return t.iter().copied().zip(g.iter().copied()).take(n).collect();
    }
    let size = n.div_ceil(buckets.max(1));
    let mut out = Vec::with_capacity(2 * buckets + 2);
    let mut lo = 0;
    while lo < n {
        let hi = (lo + size).min(n);
        let (mut imin, mut imax) = (lo, lo);
        for i in lo..hi {
            if g[i] < g[imin] {
                imin = i;
            }
            if g[i] > g[imax] {
                imax = i;
            }
        }
        let (a, b) = if imin <= imax {
            (imin, imax)
        } else {
            (imax, imin)
        };
        out.push((t[a], g[a]));
        if b != a {
            out.push((t[b], g[b]));
        }
        lo = hi;
    }
    out
}

/// The part of the line `y = s x + c` inside the box `[x0, x1] x [y0, y1]`, as two end points.
fn clip_line(line: &FitLine, x0: f64, x1: f64, y0: f64, y1: f64) -> Option<[(f64, f64); 2]> {
    let (s, c) = (line.slope, line.intercept);
    let (mut a, mut b) = (x0, x1);
    if s != 0.0 {
        let (ta, tb) = ((y0 - c) / s, (y1 - c) / s);
        let (lo, hi) = if ta < tb { (ta, tb) } else { (tb, ta) };
        a = a.max(lo);
        b = b.min(hi);
    } else if c < y0 || c > y1 {
        return None;
    }
    (a < b).then_some([(a, s * a + c), (b, s * b + c)])
}

/// A short label for a log axis tick: `0.5`, `2`, `30`, `1e3`.
fn nice(y: f64) -> String {
    if !(1e-2..1e4).contains(&y.abs()) {
        format!("{y:.0e}")
    } else if y.abs() >= 1.0 {
        format!("{:.0}", y)
    } else {
        let s = format!("{y:.2}");
        s.trim_end_matches('0').to_string()
    }
}

/// Data range with a margin, never empty.
fn padded(lo: f64, hi: f64, frac: f64) -> (f64, f64) {
    let span = (hi - lo).abs().max(1e-12 * hi.abs().max(1.0)).max(1e-12);
    (lo - frac * span, hi + frac * span)
}

/// `gamma.png` like the paper's Fig. 2b: the data gamma(t), the ramp skipped by the analysis
/// shaded, both fitted lines dashed, and Delta marked by a vertical line with its value. An
/// arrested run shows the data and its state; a no-creep run shows its single line.
pub fn gamma_figure(
    series: &Series,
    analysis: &Analysis,
    path: &Path,
    opts: &PlotOptions,
) -> Result<(), AnalysisError> {
    if series.len() < 2 {
        return Err(AnalysisError::Plot {
            path: path.display().to_string(),
            message: format!("{} rows: nothing to draw", series.len()),
        });
    }
    let title = opts.title.clone().unwrap_or_else(|| match analysis.delta {
        Some(d) => format!("γ(t), {}: Δ = {d:.3} t_St", analysis.state),
        None => format!("γ(t), {}: no Δ", analysis.state.as_str()),
    });
    let (t, g) = (&series.t, &series.gamma);
    let (tmin, tmax) = (t[0].min(0.0), t[t.len() - 1]);
    let gmin = g.iter().copied().fold(f64::INFINITY, f64::min).min(0.0);
    let gmax = g.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (y0, y1) = padded(gmin, gmax, 0.05);
    let (x0, x1) = (tmin, tmax);
    let pts = decimate(t, g, opts.width as usize);
    render_atomic(path, opts, |tmp| {
        let root = BitMapBackend::new(tmp, (opts.width, opts.height)).into_drawing_area();
        root.fill(&WHITE).map_err(perr)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&title, ("sans-serif", fs(opts, 26.0)))
            .margin(20)
            .x_label_area_size(fs(opts, 55.0) as u32)
            .y_label_area_size(fs(opts, 80.0) as u32)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(perr)?;
        chart
            .configure_mesh()
            .x_desc("t / t_St")
            .y_desc("γ")
            .axis_desc_style(("sans-serif", fs(opts, 22.0)))
            .label_style(("sans-serif", fs(opts, 16.0)))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(perr)?;
        let skip = analysis.window.t_skip.min(x1);
        if skip > x0 {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x0, y0), (skip, y1)],
                    RGBColor(225, 225, 225).filled(),
                )))
                .map_err(perr)?
                .label(format!("skipped ramp, t ≤ {skip:.3}"))
                .legend(|(x, y)| {
                    Rectangle::new(
                        [(x, y - 6), (x + 20, y + 6)],
                        RGBColor(225, 225, 225).filled(),
                    )
                });
        }
        let data_colour = RGBColor(30, 90, 200);
        chart
            .draw_series(LineSeries::new(pts, data_colour.stroke_width(2)))
            .map_err(perr)?
            .label(format!("data ({} rows)", series.len()))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], data_colour.stroke_width(2))
            });
        let lines = [
            (analysis.creep_line, "creep line", RGBColor(0, 140, 60)),
            (
                analysis.flow_line,
                if analysis.state == State::Flowing {
                    "flow line"
                } else {
                    "single line"
                },
                RGBColor(210, 40, 40),
            ),
        ];
        for (line, name, colour) in lines {
            let Some(line) = line else { continue };
            let Some(ends) = clip_line(&line, x0, x1, y0, y1) else {
                continue;
            };
            chart
                .draw_series(DashedLineSeries::new(ends, 12, 8, colour.stroke_width(2)))
                .map_err(perr)?
                .label(format!(
                    "{name}: slope {:.3e}, rms {:.2e}",
                    line.slope, line.rms
                ))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
        }
        if let Some(d) = analysis.delta.filter(|d| *d > x0 && *d < x1) {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(d, y0), (d, y1)],
                    BLACK.stroke_width(2),
                )))
                .map_err(perr)?;
            // The label sits right of the line, under the meeting point of the two lines
            // (below the creep line, where gamma(t) is not drawn after Delta).
            let y_meet = analysis.creep_line.map_or(y0, |l| l.at(d));
            if y_meet > y0 && y_meet < y1 {
                chart
                    .draw_series(std::iter::once(Circle::new((d, y_meet), 5, BLACK.filled())))
                    .map_err(perr)?;
            }
            let y_label = (y_meet - 0.06 * (y1 - y0)).max(y0 + 0.08 * (y1 - y0));
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("Δ = {d:.3} t_St"),
                    (d + 0.012 * (x1 - x0), y_label),
                    ("sans-serif", fs(opts, 22.0)).into_font().color(&BLACK),
                )))
                .map_err(perr)?;
        }
        if analysis.state != State::Flowing {
            let msg = match analysis.state {
                State::Arrested => format!(
                    "arrested: final strain {:.3}, late rate {:.2e} /t_St",
                    analysis.final_strain, analysis.late_rate
                ),
                _ => "no creep phase: one line fits as well as two".to_string(),
            };
            // A legend entry without a glyph carries the state.
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(perr)?
                .label(msg);
        }
        // gamma(t) rises from the lower left: the legend goes upper left, except for an
        // arrested run, whose plateau fills the top.
        let corner = if analysis.state == State::Arrested {
            SeriesLabelPosition::LowerRight
        } else {
            SeriesLabelPosition::UpperLeft
        };
        chart
            .configure_series_labels()
            .position(corner)
            .label_font(("sans-serif", fs(opts, 16.0)))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(perr)?;
        root.present().map_err(perr)?;
        Ok(())
    })
}

/// Colours for curves without a state (colour-blind-safe Okabe-Ito palette).
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
];

/// gamma(t) of several runs on one chart (the paper's Fig. 2a: several h0; Fig. 4: several tau,
/// flowing runs red and arrested ones black when the states are given).
pub fn gamma_overlay_figure(
    curves: &[OverlayCurve<'_>],
    path: &Path,
    opts: &PlotOptions,
) -> Result<(), AnalysisError> {
    let curves: Vec<&OverlayCurve<'_>> = curves.iter().filter(|c| c.series.len() >= 2).collect();
    if curves.is_empty() {
        return Err(AnalysisError::Plot {
            path: path.display().to_string(),
            message: "no curve with two rows or more to draw".to_string(),
        });
    }
    // Colour by state (the paper's Fig. 4) only when the states differ; curves of one state
    // (Fig. 2a: all flowing) get a colour each.
    let by_state = curves.iter().any(|c| c.state != curves[0].state);
    let mut tmax = f64::NEG_INFINITY;
    let (mut gmin, mut gmax) = (0.0f64, f64::NEG_INFINITY);
    let mut tmin = 0.0f64;
    for c in &curves {
        let s = c.series;
        tmin = tmin.min(s.t[0]);
        tmax = tmax.max(s.t[s.len() - 1]);
        for &x in &s.gamma {
            gmin = gmin.min(x);
            gmax = gmax.max(x);
        }
    }
    let (y0, y1) = padded(gmin, gmax, 0.05);
    let title = opts
        .title
        .clone()
        .unwrap_or_else(|| "γ(t) after a step of shear stress".to_string());
    render_atomic(path, opts, |tmp| {
        let root = BitMapBackend::new(tmp, (opts.width, opts.height)).into_drawing_area();
        root.fill(&WHITE).map_err(perr)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&title, ("sans-serif", fs(opts, 26.0)))
            .margin(20)
            .x_label_area_size(fs(opts, 55.0) as u32)
            .y_label_area_size(fs(opts, 80.0) as u32)
            .build_cartesian_2d(tmin..tmax, y0..y1)
            .map_err(perr)?;
        chart
            .configure_mesh()
            .x_desc("t / t_St")
            .y_desc("γ")
            .axis_desc_style(("sans-serif", fs(opts, 22.0)))
            .label_style(("sans-serif", fs(opts, 16.0)))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(perr)?;
        for (i, c) in curves.iter().enumerate() {
            let colour = if by_state {
                if c.state == Some(State::Flowing) {
                    RGBColor(210, 30, 30)
                } else {
                    BLACK
                }
            } else {
                PALETTE[i % PALETTE.len()]
            };
            let pts = decimate(&c.series.t, &c.series.gamma, opts.width as usize);
            let label = match c.state {
                Some(s) => format!("{} ({s})", c.label),
                None => c.label.to_string(),
            };
            let end = pts.last().copied();
            chart
                .draw_series(LineSeries::new(pts, colour.stroke_width(2)))
                .map_err(perr)?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
            // Name the curve at its end, as the paper's letters A-G do.
            if let Some((te, ge)) = end {
                // Left of the end point, unless that would leave the plot on the left.
                let anchor = if te - tmin < 0.3 * (tmax - tmin) {
                    HPos::Left
                } else {
                    HPos::Right
                };
                let style = ("sans-serif", fs(opts, 16.0))
                    .into_font()
                    .color(&colour)
                    .pos(Pos::new(anchor, VPos::Bottom));
                chart
                    .draw_series(std::iter::once(Text::new(
                        c.label.to_string(),
                        (te, ge),
                        style,
                    )))
                    .map_err(perr)?;
            }
        }
        chart
            .configure_series_labels()
            // Rising curves leave the lower right empty (under the slowest one).
            .position(SeriesLabelPosition::LowerRight)
            .label_font(("sans-serif", fs(opts, 16.0)))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(perr)?;
        root.present().map_err(perr)?;
        Ok(())
    })
}

/// The axes and curves of [`delta_vs_h0_figure`], from its rows (only the flowing ones with a
/// positive Delta and h0 count), the fit and `t_sep(h0)` (t_St).
#[derive(Debug, Clone, PartialEq)]
pub struct DeltaVsH0Layout {
    /// The h0 axis (d): `[hmin / 2, hmax * 2]` over the drawn rows.
    pub x: (f64, f64),
    /// The Delta axis (t_St): `[Delta_min / 3, Delta_max * 3]`, widened by the curve points
    /// that lie within `[Delta_min / 10, Delta_max * 10]`, never further.
    pub y: (f64, f64),
    /// The paper's `3 t_sep(h0)`, `(h0, Delta)` at up to 200 log-spaced h0 inside the box.
    pub paper: Vec<(f64, f64)>,
    /// The fitted `b t_sep(h0)`, the same way (empty without a fit).
    pub fit: Vec<(f64, f64)>,
}

/// A curve value `b t_sep` below this fraction of the smallest Delta is dropped before the
/// range is computed (t_sep -> 0 as h0 -> h_sep).
const TINY_T_SEP: f64 = 1e-9;

/// The layout of [`delta_vs_h0_figure`] (see [`DeltaVsH0Layout`]): the y-range comes from the
/// data, so that `t_sep(h0) -> 0` near `h0 = h_sep` (which the x-range may reach) does not
/// stretch the log axis; curve points outside the box are dropped. `None` when no row is
/// flowing with a positive Delta and h0.
pub fn delta_vs_h0_layout(
    rows: &[SweepRow],
    fit: Option<&BFit>,
    t_sep: &dyn Fn(f64) -> Option<f64>,
) -> Option<DeltaVsH0Layout> {
    let pts: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.h0 > 0.0 && r.h0.is_finite())
        .filter_map(|r| {
            r.delta
                .filter(|d| *d > 0.0 && d.is_finite())
                .map(|d| (r.h0, d))
        })
        .collect();
    if pts.is_empty() {
        return None;
    }
    let (mut hmin, mut hmax) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut dmin, mut dmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for &(h, d) in &pts {
        (hmin, hmax) = (hmin.min(h), hmax.max(h));
        (dmin, dmax) = (dmin.min(d), dmax.max(d));
    }
    let (x0, x1) = (hmin / 2.0, hmax * 2.0);
    // Curves sampled at 200 log-spaced h0; non-positive or tiny t_sep dropped.
    let hs: Vec<f64> = (0..200)
        .map(|i| (x0.ln() + (x1 / x0).ln() * i as f64 / 199.0).exp())
        .collect();
    let curve = |b: f64| -> Vec<(f64, f64)> {
        hs.iter()
            .filter_map(|&h| t_sep(h).map(|ts| (h, b * ts)))
            .filter(|(_, y)| y.is_finite() && *y > TINY_T_SEP * dmin)
            .collect()
    };
    let mut paper = curve(3.0);
    let mut ours = fit
        .filter(|f| f.b.is_finite() && f.b > 0.0)
        .map(|f| curve(f.b))
        .unwrap_or_default();
    // y = [dmin / 3, dmax * 3], widened by the curve points within a factor 10 of the data.
    let (mut y0, mut y1) = (dmin / 3.0, dmax * 3.0);
    for &(_, y) in paper.iter().chain(ours.iter()) {
        if y >= dmin / 10.0 && y <= dmax * 10.0 {
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    paper.retain(|&(_, y)| y >= y0 && y <= y1);
    ours.retain(|&(_, y)| y >= y0 && y <= y1);
    Some(DeltaVsH0Layout {
        x: (x0, x1),
        y: (y0, y1),
        paper,
        fit: ours,
    })
}

/// `delta_vs_h0.png` like the paper's Fig. 3, log-log: the mean Delta over seeds at each h0 with
/// a bar of one standard deviation (circles; single runs as small grey dots), the fitted
/// `b t_sep(h0)` curve when `fit` is given, and the paper's `3 t_sep(h0)`. `t_sep` gives the
/// separation time (t_St) at a steric length h0 (d) at the sweep's kappa, `None` where it is not
/// defined; usually `&|h0| t_sep_eq5(h0, kappa, h_sep).ok()` ([`crate::sweep::t_sep_eq5`]).
/// When all rows share one
/// kappa, the Poiseuille/Hertz crossover `h0 = kappa^(2/3) d` is marked. Only flowing rows with a
/// Delta are drawn. Axes and curves as [`delta_vs_h0_layout`] computes them.
pub fn delta_vs_h0_figure(
    rows: &[SweepRow],
    fit: Option<&BFit>,
    t_sep: &dyn Fn(f64) -> Option<f64>,
    path: &Path,
    opts: &PlotOptions,
) -> Result<(), AnalysisError> {
    let fail = |message: String| AnalysisError::Plot {
        path: path.display().to_string(),
        message,
    };
    let flowing: Vec<SweepRow> = rows
        .iter()
        .filter(|r| r.delta.is_some_and(|d| d > 0.0) && r.h0 > 0.0)
        .cloned()
        .collect();
    if flowing.is_empty() {
        return Err(fail(format!(
            "no flowing run with a Delta among {} rows",
            rows.len()
        )));
    }
    let groups = group_by_h0(&flowing);
    let DeltaVsH0Layout {
        x: (x0, x1),
        y: (y0, y1),
        paper,
        fit: ours,
    } = delta_vs_h0_layout(&flowing, fit, t_sep)
        .ok_or_else(|| fail("no flowing run with a Delta".to_string()))?;
    let kappa = flowing[0].kappa;
    let one_kappa = flowing
        .iter()
        .all(|r| (r.kappa - kappa).abs() <= 1e-12 * kappa);
    let title = opts
        .title
        .clone()
        .unwrap_or_else(|| "Creep time Δ against the steric length h0".to_string());
    render_atomic(path, opts, |tmp| {
        let root = BitMapBackend::new(tmp, (opts.width, opts.height)).into_drawing_area();
        root.fill(&WHITE).map_err(perr)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&title, ("sans-serif", fs(opts, 26.0)))
            .margin(20)
            .x_label_area_size(fs(opts, 55.0) as u32)
            .y_label_area_size(fs(opts, 80.0) as u32)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
            .map_err(perr)?;
        chart
            .configure_mesh()
            .x_desc("h0 / d")
            .y_desc("Δ / t_St")
            .x_labels(12)
            .y_labels(12)
            .x_label_formatter(&|x| format!("{x:.0e}"))
            .y_label_formatter(&|y| nice(*y))
            .axis_desc_style(("sans-serif", fs(opts, 22.0)))
            .label_style(("sans-serif", fs(opts, 16.0)))
            .draw()
            .map_err(perr)?;
        if one_kappa {
            let hc = kappa.powf(2.0 / 3.0);
            if hc > x0 && hc < x1 {
                chart
                    .draw_series(DashedLineSeries::new(
                        [(hc, y0), (hc, y1)],
                        4,
                        6,
                        RGBColor(120, 120, 120).stroke_width(1),
                    ))
                    .map_err(perr)?
                    .label(format!("h0 = κ^(2/3) d = {hc:.2e}: Hertz ← | → Poiseuille"))
                    .legend(|(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], RGBColor(120, 120, 120))
                    });
            }
        }
        let grey = RGBColor(150, 150, 150);
        chart
            .draw_series(
                flowing
                    .iter()
                    .filter_map(|r| r.delta.map(|d| Circle::new((r.h0, d), 3, grey.filled()))),
            )
            .map_err(perr)?
            .label("single runs")
            .legend(move |(x, y)| Circle::new((x + 10, y), 3, grey.filled()));
        let blue = RGBColor(0, 90, 190);
        for gr in &groups {
            let (Some(m), sd) = (gr.delta_mean, gr.delta_std) else {
                continue;
            };
            if let Some(s) = sd {
                let lo = (m - s).max(y0);
                let hi = (m + s).min(y1);
                let cap = (gr.key * 0.93, gr.key / 0.93);
                let bars = [
                    vec![(gr.key, lo), (gr.key, hi)],
                    vec![(cap.0, lo), (cap.1, lo)],
                    vec![(cap.0, hi), (cap.1, hi)],
                ];
                chart
                    .draw_series(
                        bars.into_iter()
                            .map(|p| PathElement::new(p, blue.stroke_width(2))),
                    )
                    .map_err(perr)?;
            }
        }
        chart
            .draw_series(groups.iter().filter_map(|gr| {
                gr.delta_mean
                    .map(|m| Circle::new((gr.key, m), 7, blue.stroke_width(2)))
            }))
            .map_err(perr)?
            .label("softdyn: mean ± sd over seeds")
            .legend(move |(x, y)| Circle::new((x + 10, y), 6, blue.stroke_width(2)));
        if let Some(f) = fit.filter(|_| !ours.is_empty()) {
            let red = RGBColor(210, 30, 30);
            let label = match f.b_se {
                Some(se) => format!("b t_sep, b = {:.3} ± {:.3} ({} runs)", f.b, se, f.runs),
                None => format!("b t_sep, b = {:.3} (1 run)", f.b),
            };
            chart
                .draw_series(LineSeries::new(ours.clone(), red.stroke_width(2)))
                .map_err(perr)?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], red.stroke_width(2))
                });
        }
        if !paper.is_empty() {
            chart
                .draw_series(DashedLineSeries::new(
                    paper.clone(),
                    12,
                    8,
                    BLACK.stroke_width(2),
                ))
                .map_err(perr)?
                .label("3 t_sep (paper, Eq. 5)")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", fs(opts, 16.0)))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(perr)?;
        root.present().map_err(perr)?;
        Ok(())
    })
}

/// The marker shapes of [`loglog_scatter_figure`], used in turn once the colours run out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// A filled circle (the first `colours` groups).
    Circle,
    /// A filled triangle (the next `colours`).
    Triangle,
    /// A cross (the next `colours`; then circles again).
    Cross,
}

/// The marker of group `k` when `colours` colours are cycled: the colour repeats every
/// `colours` groups, the shape changes then, so that groups up to `3 colours` apart are told
/// apart.
pub fn scatter_marker(k: usize, colours: usize) -> Marker {
    match (k / colours.max(1)) % 3 {
        0 => Marker::Circle,
        1 => Marker::Triangle,
        _ => Marker::Cross,
    }
}

/// One group of points of [`loglog_scatter_figure`] (one colour, one legend entry).
#[derive(Debug, Clone)]
pub struct ScatterGroup {
    /// Legend text.
    pub label: String,
    /// Points `(x, y)`, both positive (others are skipped).
    pub points: Vec<(f64, f64)>,
}

/// A log-log scatter plot of labelled point groups (e.g. error against cost in
/// `docs/accuracy.md`), written atomically as PNG.
pub fn loglog_scatter_figure(
    groups: &[ScatterGroup],
    x_desc: &str,
    y_desc: &str,
    path: &Path,
    opts: &PlotOptions,
) -> Result<(), AnalysisError> {
    let fail = |message: String| AnalysisError::Plot {
        path: path.display().to_string(),
        message,
    };
    let all: Vec<(f64, f64)> = groups
        .iter()
        .flat_map(|g| g.points.iter().copied())
        .filter(|&(x, y)| x > 0.0 && y > 0.0 && x.is_finite() && y.is_finite())
        .collect();
    if all.is_empty() {
        return Err(fail("no positive point to draw".to_string()));
    }
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, 0.0_f64, f64::INFINITY, 0.0_f64);
    for &(x, y) in &all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    let (x0, x1, y0, y1) = (x0 / 2.0, x1 * 2.0, y0 / 3.0, y1 * 3.0);
    let title = opts.title.clone().unwrap_or_default();
    let palette = [
        RGBColor(0, 90, 190),
        RGBColor(200, 30, 30),
        RGBColor(20, 140, 40),
        RGBColor(150, 60, 170),
        RGBColor(230, 130, 0),
        RGBColor(0, 150, 160),
        RGBColor(90, 90, 90),
    ];
    render_atomic(path, opts, |tmp| {
        let root = BitMapBackend::new(tmp, (opts.width, opts.height)).into_drawing_area();
        root.fill(&WHITE).map_err(perr)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&title, ("sans-serif", fs(opts, 24.0)))
            .margin(20)
            .x_label_area_size(fs(opts, 55.0) as u32)
            .y_label_area_size(fs(opts, 80.0) as u32)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
            .map_err(perr)?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc(y_desc)
            .x_label_formatter(&|x| nice(*x))
            .y_label_formatter(&|y| format!("{y:.0e}"))
            .axis_desc_style(("sans-serif", fs(opts, 20.0)))
            .label_style(("sans-serif", fs(opts, 15.0)))
            .draw()
            .map_err(perr)?;
        for (k, g) in groups.iter().enumerate() {
            // Colours first, then the marker: group k and k + 7 differ in shape.
            let (c, shape) = (palette[k % palette.len()], scatter_marker(k, palette.len()));
            let pts: Vec<(f64, f64)> = g
                .points
                .iter()
                .copied()
                .filter(|&(x, y)| x > 0.0 && y > 0.0 && x.is_finite() && y.is_finite())
                .collect();
            let label = g.label.clone();
            match shape {
                Marker::Circle => chart
                    .draw_series(pts.iter().map(|&p| Circle::new(p, 6, c.filled())))
                    .map_err(perr)?
                    .label(label)
                    .legend(move |(x, y)| Circle::new((x + 10, y), 6, c.filled())),
                Marker::Triangle => chart
                    .draw_series(pts.iter().map(|&p| TriangleMarker::new(p, 8, c.filled())))
                    .map_err(perr)?
                    .label(label)
                    .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 8, c.filled())),
                Marker::Cross => chart
                    .draw_series(pts.iter().map(|&p| Cross::new(p, 6, c.stroke_width(3))))
                    .map_err(perr)?
                    .label(label)
                    .legend(move |(x, y)| Cross::new((x + 10, y), 6, c.stroke_width(3))),
            };
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", fs(opts, 15.0)))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(perr)?;
        root.present().map_err(perr)?;
        Ok(())
    })
}
