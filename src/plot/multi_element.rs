//! The multi-element study of one wide input: v_NL against the input, element by
//! element, with the located boundaries and the nodes (left), and the density of v_NL
//! from the elements against a direct Monte Carlo histogram (right).

use super::{Result, draw_legend, draw_mesh, drawing};
use crate::studies::multi_element::MultiElementFigure;
use plotters::prelude::*;

const PALETTE: [RGBColor; 4] = [
    RGBColor(20, 60, 160),
    RGBColor(200, 120, 20),
    RGBColor(30, 140, 60),
    RGBColor(150, 40, 150),
];
const MC: RGBColor = RGBColor(200, 30, 30);

/// Renders the figure as SVG.
pub fn multi_element_svg(f: &MultiElementFigure) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1300, 580)).into_drawing_area();
        root.fill(&WHITE).map_err(drawing)?;
        let title = format!(
            "v_NL under a wide {}: {} elements split at the located boundaries ({} analyses)",
            f.split,
            f.elements.len(),
            f.evaluations
        );
        let sub = match (f.mc_mean, f.mc_variance) {
            (Some(m), Some(v)) => format!(
                "multi-element: mean {:.4} m/s, variance {:.2} (m/s)²;  Monte Carlo ({} samples): mean {:.4} ± {:.4}, variance {:.2} ± {:.2} (1 s.e.)",
                f.mean, f.variance, f.mc_samples, m[0], m[1], v[0], v[1]
            ),
            _ => format!("mean {:.4} m/s, variance {:.2} (m/s)²", f.mean, f.variance),
        };
        let root = super::titled(&root, &title, Some(&sub))?;
        let (left, right) = root.split_horizontally(690);
        curve_panel(f, &left)?;
        density_panel(f, &right)?;
        root.present().map_err(drawing)?;
    }
    Ok(svg)
}

type Area<'b> = DrawingArea<SVGBackend<'b>, plotters::coord::Shift>;

fn curve_panel(f: &MultiElementFigure, area: &Area<'_>) -> Result<()> {
    let xs = f.elements.iter().flat_map(|e| e.curve.iter().map(|p| p[0]));
    let (x_lo, x_hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    let vs = f.elements.iter().flat_map(|e| e.curve.iter().map(|p| p[1]));
    let (v_lo, v_hi) = vs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let pad = 0.06 * (v_hi - v_lo);
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(x_lo..x_hi, (v_lo - pad)..(v_hi + pad))
        .map_err(drawing)?;
    draw_mesh(&mut chart, &format!("{} [-]", f.split), "v_NL [m/s]")?;
    for b in &f.boundaries {
        chart
            .draw_series(LineSeries::new(
                vec![(b.location, v_lo - pad), (b.location, v_hi + pad)],
                BLACK.mix(0.5).stroke_width(1),
            ))
            .map_err(drawing)?;
    }
    for (k, e) in f.elements.iter().enumerate() {
        let c = PALETTE[k % PALETTE.len()];
        let pts: Vec<(f64, f64)> = e.curve.iter().map(|p| (p[0], p[1])).collect();
        chart
            .draw_series(LineSeries::new(pts, c.stroke_width(3)))
            .map_err(drawing)?
            .label(format!("element {}: {}", k + 1, describe(&e.label)))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(3)));
        chart
            .draw_series(
                e.nodes
                    .iter()
                    .map(|p| Circle::new((p[0], p[1]), 3, c.filled())),
            )
            .map_err(drawing)?;
    }
    chart
        .draw_series(LineSeries::new(
            std::iter::empty::<(f64, f64)>(),
            BLACK.mix(0.5),
        ))
        .map_err(drawing)?
        .label("located boundary (kind change, kink)")
        .legend(|(x, y)| PathElement::new(vec![(x + 10, y - 7), (x + 10, y + 7)], BLACK.mix(0.5)));
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)
}

fn density_panel(f: &MultiElementFigure, area: &Area<'_>) -> Result<()> {
    let (lo, hi) = (f.edges[0], *f.edges.last().unwrap_or(&1.0));
    let top = f
        .density
        .iter()
        .chain(f.mc_density.iter().flatten())
        .fold(0.0f64, |a, &b| a.max(b))
        * 1.12;
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(lo..hi, 0.0..top.max(1e-9))
        .map_err(drawing)?;
    draw_mesh(&mut chart, "v_NL [m/s]", "probability density [1/(m/s)]")?;
    if let Some(mc) = &f.mc_density {
        chart
            .draw_series(mc.iter().enumerate().map(|(i, &d)| {
                Rectangle::new(
                    [(f.edges[i], 0.0), (f.edges[i + 1], d)],
                    MC.mix(0.3).filled(),
                )
            }))
            .map_err(drawing)?
            .label(format!("direct Monte Carlo, {} values", f.mc_samples))
            .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], MC.mix(0.3).filled()));
    }
    let steps: Vec<(f64, f64)> = f
        .density
        .iter()
        .enumerate()
        .flat_map(|(i, &d)| [(f.edges[i], d), (f.edges[i + 1], d)])
        .collect();
    chart
        .draw_series(LineSeries::new(steps, PALETTE[0].stroke_width(2)))
        .map_err(drawing)?
        .label("multi-element surrogate")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], PALETTE[0].stroke_width(2)));
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)
}

/// A character label in words: "fold/subcritical/0" is "v_NL a fold (the 1st below
/// v_L), subcritical Hopf point".
fn describe(label: &str) -> String {
    let parts: Vec<&str> = label.split('/').collect();
    match parts.as_slice() {
        ["fold", kind, i] => {
            let n = i.parse::<usize>().map_or(0, |i| i + 1);
            format!("v_NL the fold no. {n} below v_L, {kind} Hopf point")
        }
        ["hopf_point", kind] => format!("v_NL = v_L, {kind} Hopf point"),
        [case, kind] => format!("v_NL a {} point, {kind} Hopf point", case.replace('_', "-")),
        _ => label.replace('_', " "),
    }
}
