//! The sensitivity figure: first-order and total Sobol indices of v_L and v_NL by
//! parameter (bars from the adaptive grid's chaos), with the pick-freeze estimates and
//! their 95 % intervals over them, parameters ordered by their total index for v_NL.

use super::{Chart, LABEL_FONT, TICK_FONT, draw_legend};
use super::{Result, drawing};
use crate::studies::sensitivity::{SampledIndices, SensitivityResult, SpectralIndices};
use plotters::prelude::*;

const LINEAR: RGBColor = RGBColor(20, 60, 160);
const NONLINEAR: RGBColor = RGBColor(190, 40, 30);

/// One output's indices, their pick-freeze check, colour, bar offset and label.
type Output<'a> = (
    &'a SpectralIndices,
    Option<&'a SampledIndices>,
    RGBColor,
    f64,
    &'a str,
);

/// Half the width of a total index's bar.
const HALF: f64 = 0.17;

/// Renders the figure as SVG.
pub fn sensitivity_svg(r: &SensitivityResult) -> Result<String> {
    let mut names: Vec<String> = r.v_nonlinear.total.keys().cloned().collect();
    names.sort_by(|a, b| r.v_nonlinear.total[b].total_cmp(&r.v_nonlinear.total[a]));
    let y_max = r
        .v_linear
        .total
        .values()
        .chain(r.v_nonlinear.total.values())
        .chain(r.sampled.iter().flat_map(|s| {
            s.iter()
                .flat_map(|o| o.total.values().chain(o.first.values()))
                .map(|w| &w.value)
        }))
        .fold(0.0f64, |a, &b| a.max(b))
        * 1.18;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1200, 620)).into_drawing_area();
        root.fill(&WHITE).map_err(drawing)?;
        let title = format!(
            "Sobol indices of the critical speeds, {} uncertain parameters",
            names.len()
        );
        let root = super::titled(&root, &title, Some(&subtitle(r, names.len())))?;
        let n = names.len() as f64;
        let mut chart = ChartBuilder::on(&root)
            .margin(12)
            .margin_right(24)
            .x_label_area_size(44)
            .y_label_area_size(80)
            .build_cartesian_2d(-0.5..n - 0.5, 0.0..y_max)
            .map_err(drawing)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .y_max_light_lines(1)
            .x_labels(names.len() * 2 + 1)
            .x_label_formatter(&|x| {
                let k = x.round();
                if (x - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < names.len() {
                    names[k as usize].clone()
                } else {
                    String::new()
                }
            })
            .y_label_formatter(&|v| super::tick_label(*v))
            .x_desc("parameter (ordered by its total index for v_NL)")
            .y_desc("Sobol index")
            .label_style(("sans-serif", TICK_FONT))
            .axis_desc_style(("sans-serif", LABEL_FONT))
            .light_line_style(RGBColor(238, 238, 238))
            .draw()
            .map_err(drawing)?;
        let outputs: [Output; 2] = [
            (
                &r.v_linear,
                r.sampled.as_ref().map(|s| &s[0]),
                LINEAR,
                -0.19,
                "v_L",
            ),
            (
                &r.v_nonlinear,
                r.sampled.as_ref().map(|s| &s[1]),
                NONLINEAR,
                0.19,
                "v_NL",
            ),
        ];
        for output in outputs {
            draw_bars(&mut chart, &names, &output)?;
            if let (Some(s), offset) = (output.1, output.3) {
                draw_checks(&mut chart, &names, s, offset)?;
            }
        }
        if r.sampled.is_some() {
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(drawing)?
                .label("pick-freeze: first-order (filled), total (open), 95 %")
                .legend(|(x, y)| Circle::new((x + 8, y), 4, BLACK.filled()));
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    Ok(svg)
}

/// The inputs' families and spread ("with 5 % standard deviation" when every input has
/// the same relative spread), the grid's nodes and the check's runs.
fn subtitle(r: &SensitivityResult, parameters: usize) -> String {
    let mut families: Vec<&str> = r
        .inputs
        .inputs
        .iter()
        .map(|g| g.distribution.family())
        .collect();
    families.sort();
    families.dedup();
    let cvs: Vec<f64> = r
        .inputs
        .inputs
        .iter()
        .map(|g| g.distribution.variance().sqrt() / g.distribution.mean().abs())
        .collect();
    let spread = if cvs.iter().all(|c| (c / cvs[0] - 1.0).abs() < 1e-9) {
        format!(
            " with {} % standard deviation",
            super::tick_label(100.0 * cvs[0])
        )
    } else {
        String::new()
    };
    let check = match &r.sampled {
        Some(_) => format!(
            "; points: pick-freeze estimates from {} x {} model runs, 95 % intervals",
            r.check_samples,
            parameters + 2
        ),
        None => String::new(),
    };
    format!(
        "{} inputs{spread}; bars: chaos of the adaptive sparse grid ({} nodes){check}",
        families.join("/"),
        r.adaptive.nodes
    )
}

/// One output's bars (total light, first-order dark) and its legend entry.
fn draw_bars<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    names: &[String],
    output: &Output<'_>,
) -> Result<()> {
    let &(idx, _, colour, offset, label) = output;
    for (k, name) in names.iter().enumerate() {
        let x = k as f64 + offset;
        let (first, total) = (idx.first[name], idx.total[name]);
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(x - HALF, 0.0), (x + HALF, total)],
                colour.mix(0.3).filled(),
            )))
            .map_err(drawing)?;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(x - HALF * 0.6, 0.0), (x + HALF * 0.6, first)],
                colour.filled(),
            )))
            .map_err(drawing)?;
    }
    chart
        .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
        .map_err(drawing)?
        .label(format!("{label}: first-order (dark), total (light)"))
        .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 16, y + 6)], colour.filled()));
    Ok(())
}

/// One output's pick-freeze estimates with their 95 % intervals over its bars.
fn draw_checks(
    chart: &mut Chart<'_, '_>,
    names: &[String],
    s: &SampledIndices,
    offset: f64,
) -> Result<()> {
    for (k, name) in names.iter().enumerate() {
        let x = k as f64 + offset;
        for (w, dx, filled) in [(s.first[name], -0.06, true), (s.total[name], 0.06, false)] {
            let (lo, hi) = (
                (w.value - 1.96 * w.std_error).max(0.0),
                w.value + 1.96 * w.std_error,
            );
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(x + dx, lo), (x + dx, hi)],
                    BLACK.stroke_width(1),
                )))
                .map_err(drawing)?;
            let style = if filled {
                BLACK.filled()
            } else {
                BLACK.stroke_width(2)
            };
            chart
                .draw_series(std::iter::once(Circle::new(
                    (x + dx, w.value.max(0.0)),
                    4,
                    style,
                )))
                .map_err(drawing)?;
        }
    }
    Ok(())
}
