//! The `simulate` figure: q1 [mm] and q2 [mrad] against time, in two stacked panels.

use super::{LABEL_FONT, TICK_FONT, TITLE_FONT};
use super::{Result, drawing};
use crate::simulate::TimeSeries;
use plotters::prelude::*;

/// Renders the time series as an SVG document.
pub fn timeseries_svg(ts: &TimeSeries) -> Result<String> {
    let mut svg = String::new();
    let mut groups = Vec::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 640)).into_drawing_area();
        root.fill(&WHITE).map_err(drawing)?;
        let x0 = ts.x.first().copied().unwrap_or_default();
        let title = format!(
            "Cooperrider bogie at v = {} m/s from q1 = {} mm, q2 = {} mrad, q1' = {} m/s, q2' = {} rad/s",
            ts.v,
            super::tick_label(x0[0] * 1e3),
            super::tick_label(x0[1] * 1e3),
            super::tick_label(x0[2]),
            super::tick_label(x0[3])
        );
        // The title above both panels on its own strip, clear of the top panel's frame.
        let root = root
            .titled(&title, ("sans-serif", TITLE_FONT))
            .map_err(drawing)?;
        let (top, bottom) = root.split_vertically(300);
        let t_end = ts.t.last().copied().unwrap_or(1.0).max(1e-9);
        let panels = [
            (top, 0usize, 1e3, "lateral displacement q1 [mm]", "mm"),
            (bottom, 1usize, 1e3, "yaw angle q2 [mrad]", "mrad"),
        ];
        for (i, (area, comp, scale, label, _unit)) in panels.into_iter().enumerate() {
            let ys: Vec<f64> = ts.x.iter().map(|x| x[comp] * scale).collect();
            let ymax = ys.iter().fold(0.0f64, |m, y| m.max(y.abs())).max(1e-6) * 1.1;
            let mut chart = ChartBuilder::on(&area)
                .margin(12)
                .x_label_area_size(46)
                .y_label_area_size(80)
                .build_cartesian_2d(0.0..t_end, -ymax..ymax)
                .map_err(drawing)?;
            chart
                .configure_mesh()
                .x_desc("time t [s]")
                .y_desc(label)
                .label_style(("sans-serif", TICK_FONT))
                .axis_desc_style(("sans-serif", LABEL_FONT))
                .light_line_style(RGBColor(235, 235, 235))
                .x_label_formatter(&|v| super::tick_label(*v))
                .y_label_formatter(&|v| super::tick_label(*v))
                .draw()
                .map_err(drawing)?;
            // the trace at sub-pixel precision (see `FineGroup`)
            let mut fine = super::FineGroup::open(&mut chart, &format!("trace-{i}"))?;
            fine.line(
                ts.t.iter().copied().zip(ys.iter().copied()),
                RGBColor(0, 0, 255),
                1.0,
                None,
            );
            groups.push(fine);
        }
        root.present().map_err(drawing)?;
    }
    for g in groups {
        g.write_into(&mut svg)?;
    }
    Ok(svg)
}
