//! The chart frame the figures share: font sizes, the caption and label areas, the gamma(t)
//! axes, the legend box, and the axis-range and tick-label helpers.

use super::PlotOptions;
use super::render::{DrawResult, Root, perr};
use plotters::coord::CoordTranslate;
use plotters::coord::combinators::LogCoord;
use plotters::coord::ranged1d::AsRangedCoord;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// Colours of curves and series in turn (colour-blind-safe Okabe-Ito palette).
pub(super) const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
];

/// A chart on a PNG picture, with the axes `X` and `Y`.
pub(super) type Chart<'a, 'b, X, Y> = ChartContext<'a, BitMapBackend<'b>, Cartesian2d<X, Y>>;

/// A chart with linear axes (t in t_St against gamma).
pub(super) type LinearChart<'a, 'b> = Chart<'a, 'b, RangedCoordf64, RangedCoordf64>;

/// A chart with logarithmic axes on both sides.
pub(super) type LogLogChart<'a, 'b> = Chart<'a, 'b, LogCoord<f64>, LogCoord<f64>>;

/// The box a chart draws, in data units: `[x0, x1] x [y0, y1]`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Bounds {
    /// Left end of the x axis.
    pub x0: f64,
    /// Right end of the x axis.
    pub x1: f64,
    /// Bottom of the y axis.
    pub y0: f64,
    /// Top of the y axis.
    pub y1: f64,
}

/// A font size in pixels for a 700-pixel-high figure, scaled to the figure's height.
pub(super) fn fs(opts: &PlotOptions, base: f64) -> f64 {
    base * opts.height as f64 / 700.0
}

/// The chart every figure draws in: `title` above it (`caption_px` pixels at a 700-pixel
/// height), a 20-pixel margin, room for the tick labels, and the axes `x` and `y`.
pub(super) fn build_chart<'a, 'b, X: AsRangedCoord, Y: AsRangedCoord>(
    root: &'a Root<'b>,
    title: &str,
    caption_px: f64,
    opts: &PlotOptions,
    x: X,
    y: Y,
) -> Result<Chart<'a, 'b, X::CoordDescType, Y::CoordDescType>, String> {
    ChartBuilder::on(root)
        .caption(title, ("sans-serif", fs(opts, caption_px)))
        .margin(20)
        .x_label_area_size(fs(opts, 55.0) as u32)
        .y_label_area_size(fs(opts, 80.0) as u32)
        .build_cartesian_2d(x, y)
        .map_err(perr)
}

/// The axes of a gamma(t) chart: `t / t_St` against `γ`, without the light grid lines.
pub(super) fn draw_strain_axes(chart: &mut LinearChart<'_, '_>, opts: &PlotOptions) -> DrawResult {
    chart
        .configure_mesh()
        .x_desc("t / t_St")
        .y_desc("γ")
        .axis_desc_style(("sans-serif", fs(opts, 22.0)))
        .label_style(("sans-serif", fs(opts, 16.0)))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(perr)
}

/// The legend box of the labelled series, in `corner`, text of `font_px` pixels at a 700-pixel
/// height, on a light white background with a black border.
pub(super) fn draw_legend<'a, 'b: 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, BitMapBackend<'b>, CT>,
    corner: SeriesLabelPosition,
    font_px: f64,
    opts: &PlotOptions,
) -> DrawResult {
    chart
        .configure_series_labels()
        .position(corner)
        .label_font(("sans-serif", fs(opts, font_px)))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(perr)
}

/// A short label for a log axis tick: `0.5`, `2`, `30`, `1e3`.
pub(super) fn nice(y: f64) -> String {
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
pub(super) fn padded(lo: f64, hi: f64, frac: f64) -> (f64, f64) {
    let span = (hi - lo).abs().max(1e-12 * hi.abs().max(1.0)).max(1e-12);
    (lo - frac * span, hi + frac * span)
}
