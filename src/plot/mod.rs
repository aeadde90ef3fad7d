//! SVG figures drawn with plotters' SVG backend (real `<text>` elements, no font
//! libraries needed). Every figure has a data sibling (CSV or JSON) written by its command.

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
