//! Writing result files atomically: into a temporary file beside the target, then a
//! rename, so that a reader never sees a half-written file and a failed run leaves none.

use anyhow::{Context, Result};
use std::path::Path;

/// Writes `bytes` to `path` atomically (`uq::engine::checkpoint::write_atomic`, with
/// the path in the error).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    uq::engine::checkpoint::write_atomic(path, bytes)
        .with_context(|| format!("cannot write '{}'", path.display()))
}

/// Writes a figure's data as pretty JSON and the figure as SVG (drawn by `draw`), each
/// where a path is given.
pub fn write_figure<T: serde::Serialize>(
    figure: &super::input::FigureArgs,
    data: &T,
    draw: impl FnOnce(&T) -> std::result::Result<String, crate::plot::PlotError>,
) -> Result<()> {
    if let Some(p) = &figure.out {
        write_output(p, draw(data)?.as_bytes())?;
    }
    if let Some(p) = &figure.json {
        write_output(p, serde_json::to_string_pretty(data)?.as_bytes())?;
    }
    Ok(())
}

/// Writes a result file atomically and says so on stderr ("wrote PATH"), as every
/// command does for each file it writes.
pub fn write_output(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic(path, bytes)?;
    eprintln!("wrote {}", path.display());
    Ok(())
}
