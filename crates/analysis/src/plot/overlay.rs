//! `gamma_overlay.png`, gamma(t) of several runs on one chart (the paper's Figs. 2a and 4).

use super::PlotOptions;
use super::curves::decimate;
use super::frame::{
    Bounds, LinearChart, PALETTE, build_chart, draw_legend, draw_strain_axes, fs, padded,
};
use super::render::{DrawResult, perr, render_atomic, white_root};
use crate::delta::State;
use crate::error::AnalysisError;
use crate::series::Series;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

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
    let bounds = overlay_bounds(&curves);
    let title = opts
        .title
        .clone()
        .unwrap_or_else(|| "γ(t) after a step of shear stress".to_string());
    render_atomic(path, opts, |tmp| {
        let root = white_root(tmp, opts)?;
        let Bounds { x0, x1, y0, y1 } = bounds;
        let mut chart = build_chart(&root, &title, 26.0, opts, x0..x1, y0..y1)?;
        draw_strain_axes(&mut chart, opts)?;
        for (i, c) in curves.iter().enumerate() {
            let colour = curve_colour(by_state, c.state, i);
            draw_curve(&mut chart, c, colour, &bounds, opts)?;
        }
        // Rising curves leave the lower right empty (under the slowest one).
        draw_legend(&mut chart, SeriesLabelPosition::LowerRight, 16.0, opts)?;
        root.present().map_err(perr)?;
        Ok(())
    })
}

/// The chart's box over all curves: t (t_St) from `min(t_first, 0)` to the latest end, gamma
/// from `min(gamma, 0)` to its maximum with a 5 % margin.
fn overlay_bounds(curves: &[&OverlayCurve<'_>]) -> Bounds {
    let mut tmax = f64::NEG_INFINITY;
    let (mut gmin, mut gmax) = (0.0f64, f64::NEG_INFINITY);
    let mut tmin = 0.0f64;
    for c in curves {
        let s = c.series;
        tmin = tmin.min(s.t[0]);
        tmax = tmax.max(s.t[s.len() - 1]);
        for &x in &s.gamma {
            gmin = gmin.min(x);
            gmax = gmax.max(x);
        }
    }
    let (y0, y1) = padded(gmin, gmax, 0.05);
    Bounds {
        x0: tmin,
        x1: tmax,
        y0,
        y1,
    }
}

/// The colour of curve `i`: by its state (flowing red, others black) when `by_state`,
/// otherwise the palette's `i`-th.
fn curve_colour(by_state: bool, state: Option<State>, i: usize) -> RGBColor {
    if by_state {
        if state == Some(State::Flowing) {
            RGBColor(210, 30, 30)
        } else {
            BLACK
        }
    } else {
        PALETTE[i % PALETTE.len()]
    }
}

/// One curve's gamma(t) in `colour`, with its legend entry (label and state) and its label
/// at its end point.
fn draw_curve(
    chart: &mut LinearChart<'_, '_>,
    c: &OverlayCurve<'_>,
    colour: RGBColor,
    bounds: &Bounds,
    opts: &PlotOptions,
) -> DrawResult {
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
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
    // Name the curve at its end, as the paper's letters A-G do.
    if let Some(end) = end {
        draw_end_label(chart, c.label, colour, end, bounds, opts)?;
    }
    Ok(())
}

/// `label` in `colour` just above the curve's end point `(te, ge)` (t_St, gamma): left of it,
/// unless that would leave the plot on the left.
fn draw_end_label(
    chart: &mut LinearChart<'_, '_>,
    label: &str,
    colour: RGBColor,
    (te, ge): (f64, f64),
    bounds: &Bounds,
    opts: &PlotOptions,
) -> DrawResult {
    let (tmin, tmax) = (bounds.x0, bounds.x1);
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
            label.to_string(),
            (te, ge),
            style,
        )))
        .map_err(perr)?;
    Ok(())
}
