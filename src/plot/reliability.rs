//! The reliability figure: log P against the speed from FORM, SORM and importance
//! sampling (with its 95 % intervals) on the left; the importance factors alpha_i^2 of
//! the design point at the speed of the smallest probability on the right.

use super::{LABEL_FONT, Result, TICK_FONT, drawing};
use crate::studies::reliability::{Quantity, ReliabilityResult};
use crate::studies::risk::RiskResult;
use plotters::prelude::*;

const FORM: RGBColor = RGBColor(20, 60, 160);
const SORM: RGBColor = RGBColor(30, 140, 60);
const IS: RGBColor = RGBColor(190, 40, 30);
const GREY: RGBColor = RGBColor(120, 120, 120);

/// Renders the figure as SVG.
pub fn reliability_svg(r: &ReliabilityResult) -> Result<String> {
    let mut svg = String::new();
    let speeds: Vec<f64> = r.speeds.iter().map(|s| s.speed).collect();
    let (v0, v1) = match (speeds.first(), speeds.last()) {
        // 2 % of margin on each side, so that the points at the ends are not cut.
        (Some(&a), Some(&b)) if b > a => (a - 0.02 * (b - a), b + 0.02 * (b - a)),
        (Some(&a), _) => (a - 1.0, a + 1.0),
        _ => (0.0, 1.0),
    };
    let all: Vec<f64> = r
        .speeds
        .iter()
        .flat_map(|s| {
            [
                s.p_form,
                s.p_sorm.unwrap_or(s.p_form),
                s.p_is.lower.max(s.p_is.value * 1e-3),
            ]
        })
        .filter(|p| *p > 0.0)
        .collect();
    let lo = all.iter().copied().fold(1.0, f64::min);
    let floor = 10f64.powf(lo.log10().floor() - 0.5).max(1e-300);
    {
        let root = SVGBackend::with_string(&mut svg, (1300, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(drawing)?;
        let what = match r.quantity {
            Quantity::VNonlinear => "P(v_NL ≤ v): a hunting orbit exists",
            Quantity::VLinear => "P(v_L ≤ v): straight running unstable",
        };
        let title = format!("{what}, uncertain {}", r.parameters.join(", "));
        let subtitle = if r.surrogate.is_some() {
            "FORM Phi(-beta), SORM (Hohenbichler-Rackwitz), importance sampling at the design point (95 %); beside them bifur risk's surrogate (95 % band) and direct Monte Carlo (95 %)"
        } else {
            "FORM Phi(-beta), SORM (Hohenbichler-Rackwitz), importance sampling at the design point with 95 % intervals"
        };
        let root = super::titled(&root, &title, Some(subtitle))?;
        let (left, right) = root.split_horizontally(800);
        probability_panel(&left, r, (v0, v1), floor)?;
        importance_panel(&right, r)?;
    }
    Ok(svg)
}

/// log P against the speed: FORM and SORM as lines, importance sampling as points with
/// their 95 % intervals; probabilities below `floor` drawn at it.
fn probability_panel(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    r: &ReliabilityResult,
    (v0, v1): (f64, f64),
    floor: f64,
) -> Result<()> {
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .margin_right(24)
        .x_label_area_size(44)
        .y_label_area_size(80)
        .build_cartesian_2d(v0..v1, (floor..1.5).log_scale())
        .map_err(drawing)?;
    chart
        .configure_mesh()
        .x_desc("speed v [m/s]")
        .y_desc("failure probability (log scale)")
        .label_style(("sans-serif", TICK_FONT))
        .axis_desc_style(("sans-serif", LABEL_FONT))
        .light_line_style(RGBColor(238, 238, 238))
        .x_label_formatter(&|v: &f64| super::tick_label(*v))
        .y_label_formatter(&|v: &f64| {
            let k = v.log10().round() as i32;
            if k == 0 {
                "1".to_string()
            } else {
                format!("10{}", super::superscript(k))
            }
        })
        .draw()
        .map_err(drawing)?;
    let clamp = |p: f64| p.max(floor);
    let form: Vec<(f64, f64)> = r
        .speeds
        .iter()
        .map(|s| (s.speed, clamp(s.p_form)))
        .collect();
    chart
        .draw_series(LineSeries::new(form, FORM.stroke_width(2)))
        .map_err(drawing)?
        .label("FORM")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], FORM.stroke_width(2)));
    let sorm: Vec<(f64, f64)> = r
        .speeds
        .iter()
        .filter_map(|s| s.p_sorm.map(|p| (s.speed, clamp(p))))
        .collect();
    chart
        .draw_series(LineSeries::new(sorm, SORM.stroke_width(2)))
        .map_err(drawing)?
        .label("SORM")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], SORM.stroke_width(2)));
    if let Some(sur) = &r.surrogate {
        surrogate_series(&mut chart, r.quantity, sur, clamp)?;
    }
    for s in &r.speeds {
        let (lower, upper) = (clamp(s.p_is.lower), clamp(s.p_is.upper));
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(s.speed, lower), (s.speed, upper)],
                IS.stroke_width(2),
            )))
            .map_err(drawing)?;
    }
    chart
        .draw_series(
            r.speeds
                .iter()
                .map(|s| Circle::new((s.speed, clamp(s.p_is.value)), 4, IS.filled())),
        )
        .map_err(drawing)?
        .label("importance sampling (95 %)")
        .legend(|(x, y)| Circle::new((x + 10, y), 4, IS.filled()));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .label_font(("sans-serif", TICK_FONT))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK.mix(0.4))
        .draw()
        .map_err(drawing)?;
    Ok(())
}

/// `bifur risk`'s surrogate curve with its band (grey; dropped below the sampling's
/// resolution, where it is 0) and its direct Monte Carlo checks (black squares with
/// their intervals).
fn surrogate_series(
    chart: &mut LogPanel<'_, '_>,
    quantity: Quantity,
    sur: &RiskResult,
    clamp: impl Fn(f64) -> f64,
) -> Result<()> {
    let pick = |nonlinear: f64, linear: f64| match quantity {
        Quantity::VNonlinear => nonlinear,
        Quantity::VLinear => linear,
    };
    let (p, band) = match quantity {
        Quantity::VNonlinear => (&sur.p_nonlinear, &sur.p_nonlinear_band),
        Quantity::VLinear => (&sur.p_linear, &sur.p_linear_band),
    };
    let resolved = 1.0 / sur.surrogate.samples.max(1) as f64;
    let points: Vec<(f64, f64, f64, f64)> = sur
        .speeds
        .iter()
        .zip(p)
        .zip(band)
        .filter(|((_, p), _)| **p >= resolved)
        .map(|((&v, &p), b)| (v, clamp(p), clamp(b.lower.max(resolved)), clamp(b.upper)))
        .collect();
    let mut poly: Vec<(f64, f64)> = points.iter().map(|q| (q.0, q.3)).collect();
    poly.extend(points.iter().rev().map(|q| (q.0, q.2)));
    chart
        .draw_series(std::iter::once(Polygon::new(poly, GREY.mix(0.25))))
        .map_err(drawing)?;
    chart
        .draw_series(LineSeries::new(
            points.iter().map(|q| (q.0, q.1)),
            GREY.stroke_width(2),
        ))
        .map_err(drawing)?
        .label(format!(
            "chaos surrogate (bifur risk, {} {}, {:.0e} samples)",
            sur.surrogate.method.title(),
            sur.surrogate.order,
            sur.surrogate.samples as f64
        ))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], GREY.stroke_width(2)));
    let checks: Vec<(f64, f64, f64, f64)> = sur
        .monte_carlo
        .iter()
        .map(|c| {
            let b = match quantity {
                Quantity::VNonlinear => c.p_nonlinear_band,
                Quantity::VLinear => c.p_linear_band,
            };
            (c.speed, pick(c.p_nonlinear, c.p_linear), b.lower, b.upper)
        })
        .filter(|c| c.1 > 0.0)
        .collect();
    for &(v, _, lower, upper) in &checks {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(v, clamp(lower)), (v, clamp(upper))],
                BLACK.stroke_width(1),
            )))
            .map_err(drawing)?;
    }
    chart
        .draw_series(checks.iter().map(|&(v, p, _, _)| {
            Rectangle::new(
                [(v - 0.04, clamp(p) * 0.93), (v + 0.04, clamp(p) / 0.93)],
                BLACK.filled(),
            )
        }))
        .map_err(drawing)?
        .label(format!(
            "direct Monte Carlo ({} runs, 95 %)",
            sur.monte_carlo_samples
        ))
        .legend(|(x, y)| Rectangle::new([(x + 6, y - 4), (x + 14, y + 4)], BLACK.filled()));
    Ok(())
}

/// The log-probability panel's chart.
type LogPanel<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<
        plotters::coord::types::RangedCoordf64,
        plotters::coord::combinators::LogCoord<f64>,
    >,
>;

/// The importance factors of the design point at the speed of the smallest FORM
/// probability, one bar per parameter.
fn importance_panel(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    r: &ReliabilityResult,
) -> Result<()> {
    let Some(at) = r.speeds.iter().min_by(|a, b| a.p_form.total_cmp(&b.p_form)) else {
        return Ok(());
    };
    let names: Vec<&String> = at.importance.keys().collect();
    let n = names.len().max(1);
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .margin_right(24)
        .caption(
            format!(
                "importance factors at v = {} m/s (beta {:.3})",
                super::tick_label(at.speed),
                at.beta
            ),
            ("sans-serif", LABEL_FONT),
        )
        .x_label_area_size(44)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.5..n as f64 - 0.5, 0.0..1.0)
        .map_err(drawing)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(n)
        .x_label_formatter(&|x: &f64| {
            let k = x.round();
            let near = (x - k).abs() < 1e-6 && k >= 0.0;
            near.then(|| names.get(k as usize).map(|s| s.to_string()))
                .flatten()
                .unwrap_or_default()
        })
        .y_desc("alpha² (share of beta²)")
        .label_style(("sans-serif", TICK_FONT))
        .axis_desc_style(("sans-serif", LABEL_FONT))
        .draw()
        .map_err(drawing)?;
    chart
        .draw_series(names.iter().enumerate().map(|(k, name)| {
            let value = at.importance[*name];
            Rectangle::new(
                [(k as f64 - 0.3, 0.0), (k as f64 + 0.3, value)],
                FORM.mix(0.7).filled(),
            )
        }))
        .map_err(drawing)?;
    Ok(())
}
