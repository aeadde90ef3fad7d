//! Fig. 3: (left) the Monte Carlo variance of q1(t) for 100, 500 and 1000 realizations
//! against the gPC variance; (right) the gPC mean of q1(t) with a ± one standard
//! deviation band, and the collocation mean overlaid.

use super::{FineGroup, LABEL_FONT, TICK_FONT, TITLE_FONT, draw_legend, draw_mesh, line_legend};
use super::{Result, drawing};
use crate::studies::transient::TransientResult;
use plotters::prelude::*;

const GPC: RGBColor = RGBColor(20, 60, 160);
const SCM: RGBColor = RGBColor(230, 120, 0);
const BAND: RGBColor = RGBColor(150, 180, 235);
const BAND_EDGE: RGBColor = RGBColor(90, 130, 210);
const MC: [RGBColor; 3] = [
    RGBColor(190, 190, 190),
    RGBColor(140, 140, 140),
    RGBColor(60, 60, 60),
];

/// Renders Fig. 3 as SVG.
pub fn fig3_svg(r: &TransientResult) -> Result<String> {
    let e = drawing;
    let mut svg = String::new();
    let mut groups: Vec<FineGroup> = Vec::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1200, 520)).into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        let title = format!(
            "q1(t) at v = {} m/s from q1(0) = {} mm with uncertain {}: gPC order {} ({} equations), collocation on {}{} nodes, Monte Carlo",
            r.options.v,
            super::tick_label(r.options.x0[0] * 1e3),
            r.params.join(", "),
            r.options.order,
            r.equations,
            r.options.scm_points,
            super::superscript(r.params.len() as i32)
        );
        let root = root.titled(&title, ("sans-serif", TITLE_FONT)).map_err(e)?;
        let (left, right) = root.split_horizontally(600);
        groups.push(variance_panel(&left, r)?);
        groups.push(mean_panel(&right, r)?);
        root.present().map_err(e)?;
    }
    for g in groups {
        g.write_into(&mut svg)?;
    }
    Ok(svg)
}

/// The panel's drawing area.
type Area<'b> = DrawingArea<SVGBackend<'b>, plotters::coord::Shift>;

/// The left panel: the Monte Carlo variances against gPC's. The data are drawn at
/// sub-pixel precision (the returned `FineGroup`); the series plotters draws are empty
/// and carry the legend entries.
fn variance_panel(left: &Area<'_>, r: &TransientResult) -> Result<FineGroup> {
    let e = drawing;
    let t_end = *r.t.last().unwrap_or(&1.0);
    // left: variances in mm^2, or in um^2 when they are small (a variance of 1e-3
    // mm^2 reads as 1000 um^2), with room above the data for the legend
    let peak_m2 =
        r.mc.iter()
            .flat_map(|m| m.var_q1.iter())
            .chain(&r.gpc.var_q1)
            .fold(0.0f64, |a, &b| a.max(b));
    let (to_mm2, var_unit) = if peak_m2 * 1e6 >= 0.5 {
        (1e6, "mm²")
    } else {
        (1e12, "µm²")
    };
    let vmax = peak_m2 * to_mm2 * 1.45;
    let mut chart = ChartBuilder::on(left)
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(90)
        .build_cartesian_2d(0.0..t_end, 0.0..vmax.max(1e-12))
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("time t [s]")
        .y_desc(format!("variance of q1 [{var_unit}]"))
        .x_label_formatter(&|v| super::tick_label(*v))
        .y_label_formatter(&|v| super::tick_label(*v))
        .label_style(("sans-serif", TICK_FONT))
        .axis_desc_style(("sans-serif", LABEL_FONT))
        .light_line_style(RGBColor(238, 238, 238))
        .draw()
        .map_err(e)?;
    // the data at sub-pixel precision (see `FineGroup`); the series plotters draws
    // are empty and carry the legend entries
    let mut fine = FineGroup::open(&mut chart, "variance")?;
    for (i, m) in r.mc.iter().enumerate() {
        let c = MC[i.min(2)];
        fine.line(
            r.t.iter().zip(&m.var_q1).map(|(t, v)| (*t, v * to_mm2)),
            c,
            1.0,
            None,
        );
        line_legend(
            &mut chart,
            format!("Monte Carlo, {} realizations", m.solves),
            c.stroke_width(1),
            c,
            2,
        )?;
    }
    fine.line(
        r.t.iter().zip(&r.gpc.var_q1).map(|(t, v)| (*t, v * to_mm2)),
        GPC,
        2.0,
        None,
    );
    line_legend(&mut chart, "gPC (Galerkin)", GPC.stroke_width(2), GPC, 2)?;
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;

    Ok(fine)
}

/// The right panel: the gPC mean with a band of one standard deviation, and the
/// collocation mean, in mm.
fn mean_panel(right: &Area<'_>, r: &TransientResult) -> Result<FineGroup> {
    let e = drawing;
    let t_end = *r.t.last().unwrap_or(&1.0);
    let none = std::iter::empty::<(f64, f64)>;
    let to_mm = 1e3;
    let upper: Vec<f64> = r
        .gpc
        .mean_q1
        .iter()
        .zip(&r.gpc.var_q1)
        .map(|(m, v)| (m + v.sqrt()) * to_mm)
        .collect();
    let lower: Vec<f64> = r
        .gpc
        .mean_q1
        .iter()
        .zip(&r.gpc.var_q1)
        .map(|(m, v)| (m - v.sqrt()) * to_mm)
        .collect();
    let amax = upper
        .iter()
        .chain(&lower)
        .fold(0.0f64, |a, b| a.max(b.abs()))
        * 1.1;
    // room above the data for the legend
    let (y_lo, y_hi) = (-amax, 1.5 * amax);
    let mut chart = ChartBuilder::on(right)
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..t_end, y_lo..y_hi)
        .map_err(e)?;
    draw_mesh(&mut chart, "time t [s]", "q1 [mm]")?;
    let band: Vec<(f64, f64)> =
        r.t.iter()
            .copied()
            .zip(upper.iter().copied())
            .chain(r.t.iter().copied().zip(lower.iter().copied()).rev())
            .collect();
    let mut fine = FineGroup::open(&mut chart, "mean")?;
    fine.polygon(band, BAND, 1.0);
    // the band's edges, so that a narrow band stays visible
    for edge in [&upper, &lower] {
        fine.line(
            r.t.iter().copied().zip(edge.iter().copied()),
            BAND_EDGE,
            1.0,
            None,
        );
    }
    chart
        .draw_series(LineSeries::new(none(), BAND.stroke_width(1)))
        .map_err(e)?
        .label("gPC mean ± one standard deviation")
        .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], BAND.filled()));
    fine.line(
        r.t.iter().zip(&r.gpc.mean_q1).map(|(t, m)| (*t, m * to_mm)),
        GPC,
        2.0,
        None,
    );
    line_legend(&mut chart, "gPC mean", GPC.stroke_width(2), GPC, 2)?;
    fine.line(
        r.t.iter().zip(&r.scm.mean_q1).map(|(t, m)| (*t, m * to_mm)),
        SCM,
        2.0,
        Some((6.0, 4.0)),
    );
    line_legend(
        &mut chart,
        format!("collocation mean, {} nodes", r.scm.solves),
        SCM.stroke_width(2),
        SCM,
        2,
    )?;
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    Ok(fine)
}
