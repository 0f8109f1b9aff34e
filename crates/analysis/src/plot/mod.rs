//! PNG figures like the paper's: `gamma.png` (Fig. 2b), `delta_vs_h0.png` (Fig. 3) and a
//! gamma(t) overlay of several runs (Figs. 2a and 4).
//!
//! Pure Rust (plotters' bitmap backend); the text uses DejaVu Sans, embedded from
//! `data/fonts/DejaVuSans.ttf` (licence beside it) and registered once as `sans-serif`.
//! Every PNG is rendered to a temporary file in the destination's folder and renamed over the
//! destination, so a reader never sees half a figure.
//!
//! One file per figure kind ([`gamma_figure`], [`gamma_overlay_figure`],
//! [`delta_vs_h0_figure`], [`loglog_scatter_figure`], the rheometer's [`flow_curve_figure`] and
//! [`moduli_figure`]); the font, the atomic rendering, the chart
//! frame, the legend box and the axis helpers they share are in `render`, `frame` and `curves`.

mod curves;
mod delta_vs_h0;
mod frame;
mod gamma;
mod overlay;
mod render;
mod rheometer;
mod scatter;

pub use delta_vs_h0::{
    DeltaVsH0Layout, delta_vs_h0_figure, delta_vs_h0_layout, readable_log_range,
};
pub use gamma::gamma_figure;
pub use overlay::{OverlayCurve, gamma_overlay_figure};
pub use rheometer::{ModuliAxis, flow_curve_figure, moduli_figure};
pub use scatter::{Marker, ScatterGroup, loglog_scatter_figure, scatter_marker};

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
