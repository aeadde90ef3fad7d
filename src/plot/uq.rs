//! Figs. 4-6: SCM mean and variance of v_NL against the order with the Monte Carlo
//! estimate and its 95 % band (left), and histograms of direct Monte Carlo values against
//! surrogate samples (right).

use super::{LABEL_FONT, TICK_FONT, draw_legend};
use super::{Result, drawing};
use crate::studies::figures::UqFigure;
use plotters::prelude::*;

const SCM: RGBColor = RGBColor(20, 60, 160);
const MC: RGBColor = RGBColor(200, 30, 30);
const SURR: RGBColor = RGBColor(20, 60, 160);

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let pad = ((hi - lo) * 0.12).max(1e-9 * hi.abs().max(1.0));
    (lo - pad, hi + pad)
}

/// Renders one of Figs. 4-6 as SVG.
pub fn uq_figure_svg(f: &UqFigure) -> Result<String> {
    let e = drawing;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1200, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        let title = format!(
            "v_NL with uncertain {} (5 % std): SCM against Monte Carlo",
            f.params.join(", ")
        );
        let names: Vec<&str> = f.params.iter().map(String::as_str).collect();
        let others =
            super::overrides(&f.base, &names).map(|o| format!("printed parameters except {o}"));
        let root = super::titled(&root, &title, others.as_deref())?;
        let (left, right) = root.split_horizontally(600);
        let (top, bottom) = left.split_vertically(260);
        convergence_panels(f, top, bottom)?;
        histogram_panel(f, &right)?;
        root.present().map_err(e)?;
    }
    Ok(svg)
}

/// The panel's drawing area.
type Area<'b> = DrawingArea<SVGBackend<'b>, plotters::coord::Shift>;

/// The SCM mean (top) and variance (bottom) against the order, with the Monte Carlo
/// estimate and its 95 % band.
fn convergence_panels<'b>(f: &UqFigure, top: Area<'b>, bottom: Area<'b>) -> Result<()> {
    let e = drawing;
    let orders = f.scm.iter().map(|p| p.order as f64);
    let x_max = orders.clone().fold(1.0, f64::max) + 0.5;
    let z = 1.96;
    let panels = [
        (
            top,
            "mean of v_NL [m/s]",
            f.mc.mean,
            f.mc.std_error_mean,
            true,
        ),
        (
            bottom,
            "variance of v_NL [(m/s)²]",
            f.mc.variance,
            f.mc.std_error_variance,
            false,
        ),
    ];
    for (area, label, mc, se, is_mean) in panels {
        let vals: Vec<f64> = f
            .scm
            .iter()
            .map(|p| if is_mean { p.mean } else { p.variance })
            .collect();
        let (lo, hi) = range(vals.iter().copied().chain([mc - z * se, mc + z * se]));
        let mut chart = ChartBuilder::on(&area)
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(90)
            .build_cartesian_2d(0.5..x_max, lo..hi)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("SCM order N ((N+1)ᵈ nodes)")
            .y_desc(label)
            .x_labels(f.scm.len() + 1)
            .x_label_formatter(&|x| format!("{x:.0}"))
            .label_style(("sans-serif", TICK_FONT))
            .axis_desc_style(("sans-serif", LABEL_FONT))
            .light_line_style(RGBColor(238, 238, 238))
            .draw()
            .map_err(e)?;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(0.5, mc - z * se), (x_max, mc + z * se)],
                MC.mix(0.15).filled(),
            )))
            .map_err(e)?
            .label(format!("MC, {} samples, 95 % band", f.mc.samples))
            .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], MC.mix(0.3).filled()));
        chart
            .draw_series(LineSeries::new(
                vec![(0.5, mc), (x_max, mc)],
                MC.stroke_width(2),
            ))
            .map_err(e)?;
        let pts: Vec<(f64, f64)> = f
            .scm
            .iter()
            .zip(&vals)
            .map(|(p, v)| (p.order as f64, *v))
            .collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), SCM.stroke_width(2)))
            .map_err(e)?;
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 5, SCM.filled())))
            .map_err(e)?
            .label("SCM")
            .legend(|(x, y)| Circle::new((x + 10, y), 5, SCM.filled()));
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }

    Ok(())
}

/// Histograms of the direct Monte Carlo values and of the surrogate's samples.
fn histogram_panel(f: &UqFigure, right: &Area<'_>) -> Result<()> {
    let e = drawing;
    let h = &f.histograms;
    let (lo, hi) = (h.edges[0], *h.edges.last().unwrap_or(&1.0));
    let ymax = h
        .mc_density
        .iter()
        .chain(&h.surrogate_density)
        .fold(0.0f64, |a, &b| a.max(b))
        * 1.15;
    let mut chart = ChartBuilder::on(right)
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(lo..hi, 0.0..ymax.max(1e-9))
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("v_NL [m/s]")
        .y_desc("probability density [1/(m/s)]")
        .label_style(("sans-serif", TICK_FONT))
        .axis_desc_style(("sans-serif", LABEL_FONT))
        .light_line_style(RGBColor(238, 238, 238))
        .x_label_formatter(&|v| super::tick_label(*v))
        .y_label_formatter(&|v| super::tick_label(*v))
        .draw()
        .map_err(e)?;
    chart
        .draw_series(h.mc_density.iter().enumerate().map(|(i, &d)| {
            Rectangle::new(
                [(h.edges[i], 0.0), (h.edges[i + 1], d)],
                MC.mix(0.35).filled(),
            )
        }))
        .map_err(e)?
        .label(format!("direct MC, {} values", f.mc.samples))
        .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], MC.mix(0.35).filled()));
    let steps: Vec<(f64, f64)> = h
        .surrogate_density
        .iter()
        .enumerate()
        .flat_map(|(i, &d)| [(h.edges[i], d), (h.edges[i + 1], d)])
        .collect();
    chart
        .draw_series(LineSeries::new(steps, SURR.stroke_width(2)))
        .map_err(e)?
        .label(format!(
            "SCM surrogate, {:.0e} samples",
            h.surrogate_samples as f64
        ))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], SURR.stroke_width(2)));
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    Ok(())
}
