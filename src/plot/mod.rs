//! SVG figures drawn with plotters' SVG backend (real `<text>` elements, no font
//! libraries needed). Every figure has a data sibling (CSV or JSON) written by its command.

pub mod curve;
pub mod diagram;
pub mod fig3;
pub mod timeseries;
pub mod uq;

/// plotters' SVG backend writes font sizes as requested / 1.24; ask for this to get
/// about 14 px labels.
pub(crate) const LABEL_FONT: f64 = 18.0;
/// Tick label size (about 12 px in the SVG).
pub(crate) const TICK_FONT: f64 = 15.0;
/// Title size (about 16 px in the SVG).
pub(crate) const TITLE_FONT: f64 = 20.0;

use anyhow::{Result, anyhow};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// A chart with f64 axes, the only kind bifur draws.
pub(crate) type Chart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The axes, labels and light grid shared by every figure.
pub(crate) fn draw_mesh(chart: &mut Chart<'_, '_>, x_desc: &str, y_desc: &str) -> Result<()> {
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(("sans-serif", TICK_FONT))
        .axis_desc_style(("sans-serif", LABEL_FONT))
        .light_line_style(RGBColor(238, 238, 238))
        .draw()
        .map_err(|e| anyhow!("drawing: {e}"))
}

/// The legend box of the series labels, in the given corner.
pub(crate) fn draw_legend<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    position: SeriesLabelPosition,
) -> Result<()> {
    chart
        .configure_series_labels()
        .position(position)
        .label_font(("sans-serif", TICK_FONT))
        .background_style(WHITE.mix(0.9))
        .border_style(RGBColor(180, 180, 180))
        .draw()
        .map_err(|e| anyhow!("drawing: {e}"))
}
