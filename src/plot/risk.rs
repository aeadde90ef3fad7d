//! The hunting-risk figure: P(v_NL <= v) and P(v_L <= v) against the speed with their
//! 95 % bands and the direct Monte Carlo checks, on a linear probability axis (left)
//! and a logarithmic one for the small risks a speed limit is set from (right).

use super::{LABEL_FONT, TICK_FONT};
use super::{Result, drawing};
use crate::studies::risk::{Band, RiskResult};
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

const LINEAR: RGBColor = RGBColor(20, 60, 160);
const NONLINEAR: RGBColor = RGBColor(190, 40, 30);

/// A curve: probabilities, their bands, colour, legend label.
type Curve<'a> = (&'a [f64], &'a [Band], RGBColor, &'a str);

/// The chart of one panel: speed against probability on a linear or logarithmic axis.
type Panel<'a, 'b, Y> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, Y>>;

/// What both panels draw: the result, its curves, the speed range and the smallest
/// probability the surrogate's sampling resolves.
struct Figure<'r> {
    r: &'r RiskResult,
    curves: [Curve<'r>; 2],
    speeds: (f64, f64),
    floor: f64,
}

/// Renders the figure as SVG: the same panel on a linear probability axis (left, with
/// the legend) and a logarithmic one (right, with the risk's label).
pub fn risk_svg(r: &RiskResult) -> Result<String> {
    let mut svg = String::new();
    let (v0, v1) = (
        r.speeds.first().copied().unwrap_or(0.0),
        r.speeds.last().copied().unwrap_or(1.0),
    );
    let floor = 0.5 / r.surrogate.samples.max(1) as f64;
    let fig = Figure {
        r,
        curves: [
            (
                &r.p_nonlinear,
                &r.p_nonlinear_band,
                NONLINEAR,
                "P(v_NL ≤ v): a hunting orbit exists",
            ),
            (
                &r.p_linear,
                &r.p_linear_band,
                LINEAR,
                "P(v_L ≤ v): straight running unstable",
            ),
        ],
        speeds: (v0, v1),
        floor,
    };
    {
        let root = SVGBackend::with_string(&mut svg, (1300, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(drawing)?;
        let title = format!(
            "Hunting risk against speed, uncertain {}",
            r.inputs.names().join(", ")
        );
        let subtitle = format!(
            "{} chaos of order {} sampled {:.0e} times, 95 % bands (sampling and truncation); points: {} direct Monte Carlo runs, 95 % intervals",
            r.surrogate.method.title(),
            r.surrogate.order,
            r.surrogate.samples as f64,
            r.monte_carlo_samples
        );
        let root = super::titled(&root, &title, Some(&subtitle))?;
        let (left, right) = root.split_horizontally(650);
        for (area, log) in [(left, false), (right, true)] {
            let mut builder = ChartBuilder::on(&area);
            builder
                .margin(12)
                .margin_right(24)
                .x_label_area_size(44)
                .y_label_area_size(80);
            if log {
                let mut chart = builder
                    .build_cartesian_2d(v0..v1, (floor..1.5).log_scale())
                    .map_err(drawing)?;
                fig.panel(&mut chart, true, |p: f64| p.max(floor))?;
            } else {
                let mut chart = builder
                    .build_cartesian_2d(v0..v1, 0.0..1.0)
                    .map_err(drawing)?;
                fig.panel(&mut chart, false, |p: f64| p)?;
                fig.legend(&mut chart)?;
            }
        }
    }
    Ok(svg)
}

impl Figure<'_> {
    /// One panel: the mesh, the curves with their bands, the Monte Carlo checks and the
    /// risk's speed; `clamp` keeps probabilities on the axis.
    fn panel<Y>(
        &self,
        chart: &mut Panel<'_, '_, Y>,
        log: bool,
        clamp: impl Fn(f64) -> f64,
    ) -> Result<()>
    where
        Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
    {
        chart
            .configure_mesh()
            .x_desc("speed v [m/s]")
            .y_desc(if log {
                "probability (log scale)"
            } else {
                "probability"
            })
            .label_style(("sans-serif", TICK_FONT))
            .axis_desc_style(("sans-serif", LABEL_FONT))
            .light_line_style(RGBColor(238, 238, 238))
            .x_label_formatter(&|v: &f64| super::tick_label(*v))
            .y_label_formatter(&|v: &f64| {
                if log {
                    let k = v.log10().round() as i32;
                    if k == 0 {
                        "1".to_string()
                    } else {
                        format!("10{}", super::superscript(k))
                    }
                } else {
                    super::tick_label(*v)
                }
            })
            .draw()
            .map_err(drawing)?;
        self.curves(chart, log, &clamp)?;
        self.checks(chart, log, &clamp)?;
        self.risk_marks(chart, log, &clamp)
    }

    /// The probability curves and their bands (labelled on the linear panel).
    fn curves<Y>(
        &self,
        chart: &mut Panel<'_, '_, Y>,
        log: bool,
        clamp: &impl Fn(f64) -> f64,
    ) -> Result<()>
    where
        Y: Ranged<ValueType = f64>,
    {
        let speeds = &self.r.speeds;
        for &(p, band, colour, label) in &self.curves {
            let mut poly: Vec<(f64, f64)> = speeds
                .iter()
                .zip(band)
                .map(|(&v, b)| (v, clamp(b.upper)))
                .collect();
            poly.extend(
                speeds
                    .iter()
                    .zip(band)
                    .rev()
                    .map(|(&v, b)| (v, clamp(b.lower))),
            );
            chart
                .draw_series(std::iter::once(Polygon::new(poly, colour.mix(0.22))))
                .map_err(drawing)?;
            let line: Vec<(f64, f64)> =
                speeds.iter().zip(p).map(|(&v, &p)| (v, clamp(p))).collect();
            let s = chart
                .draw_series(LineSeries::new(line, colour.stroke_width(2)))
                .map_err(drawing)?;
            if !log {
                s.label(label).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
            }
        }
        Ok(())
    }

    /// The direct Monte Carlo checks: each probability with its 95 % interval.
    fn checks<Y>(
        &self,
        chart: &mut Panel<'_, '_, Y>,
        log: bool,
        clamp: &impl Fn(f64) -> f64,
    ) -> Result<()>
    where
        Y: Ranged<ValueType = f64>,
    {
        for c in &self.r.monte_carlo {
            for (p, b, colour) in [
                (c.p_nonlinear, c.p_nonlinear_band, NONLINEAR),
                (c.p_linear, c.p_linear_band, LINEAR),
            ] {
                if log && p <= 0.0 {
                    continue;
                }
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(c.speed, clamp(b.lower)), (c.speed, clamp(b.upper))],
                        BLACK.stroke_width(1),
                    )))
                    .map_err(drawing)?;
                chart
                    .draw_series(std::iter::once(Circle::new(
                        (c.speed, clamp(p)),
                        4,
                        colour.stroke_width(2),
                    )))
                    .map_err(drawing)?;
            }
        }
        Ok(())
    }

    /// The speed of the given risk, dashed (and labelled on the logarithmic panel).
    fn risk_marks<Y>(
        &self,
        chart: &mut Panel<'_, '_, Y>,
        log: bool,
        clamp: &impl Fn(f64) -> f64,
    ) -> Result<()>
    where
        Y: Ranged<ValueType = f64>,
    {
        let Some(risk) = &self.r.risk else {
            return Ok(());
        };
        let (v0, v1) = self.speeds;
        let y = clamp(risk.risk);
        let dash: Vec<(f64, f64)> = vec![(v0, y), (risk.v_nonlinear, y)];
        chart
            .draw_series(DashedLineSeries::new(dash, 6, 4, BLACK.stroke_width(1)))
            .map_err(drawing)?;
        let down = vec![(risk.v_nonlinear, y), (risk.v_nonlinear, clamp(self.floor))];
        chart
            .draw_series(DashedLineSeries::new(down, 6, 4, BLACK.stroke_width(1)))
            .map_err(drawing)?;
        if log {
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("risk {:.0e}: v = {:.2} m/s", risk.risk, risk.v_nonlinear),
                    (v0 + 0.02 * (v1 - v0), y * 2.0),
                    ("sans-serif", TICK_FONT),
                )))
                .map_err(drawing)?;
        }
        Ok(())
    }

    /// The legend of the linear panel, with an entry for the Monte Carlo points.
    fn legend<'a, 'b: 'a>(&self, chart: &mut Panel<'a, 'b, RangedCoordf64>) -> Result<()> {
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
            .map_err(drawing)?
            .label("direct Monte Carlo, 95 % interval")
            .legend(|(x, y)| Circle::new((x + 10, y), 4, BLACK.stroke_width(2)));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(("sans-serif", TICK_FONT))
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(180, 180, 180))
            .draw()
            .map_err(drawing)?;
        Ok(())
    }
}
