//! The stability chart of `bifur curve`: the parameter q on the x axis, speed on the y
//! axis, the v_L and v_NL curves, the bistable band between them shaded, the nominal
//! value marked, and the legend in the corner the data leaves free.

use super::{
    Chart, FineGroup, densify, draw_legend, draw_mesh, free_corner, line_legend, overrides,
    tick_label, titled,
};
use super::{PlotError, Result, drawing};
use crate::curve::CriticalCurve;
use plotters::prelude::*;

const LINEAR: RGBColor = RGBColor(0, 0, 0);
const NONLINEAR: RGBColor = RGBColor(200, 30, 30);
const BAND: RGBColor = RGBColor(250, 200, 120);
const NOMINAL: RGBColor = RGBColor(120, 120, 120);

/// The power of 1000 that brings |x| into [1, 1000), and its factor.
fn engineering(x: f64) -> (i32, f64) {
    if x == 0.0 || !x.is_finite() {
        return (0, 1.0);
    }
    let k = (x.abs().log10() / 3.0).floor() as i32;
    (3 * k, 10f64.powi(3 * k))
}

/// "×10⁶": a power of ten with a real superscript.
fn times_ten_to(e: i32) -> String {
    format!("×10{}", super::superscript(e))
}

/// The chart as an SVG string.
pub fn curve_svg(c: &CriticalCurve) -> Result<String> {
    let e = drawing;
    let (exp, factor) = engineering(c.nominal);
    let q = |v: f64| v / factor;
    let hopf: Vec<(f64, f64)> = c.hopf.iter().map(|h| (q(h.value), h.v_linear)).collect();
    let fold: Vec<(f64, f64)> = c.fold.iter().map(|f| (q(f.value), f.v_nonlinear)).collect();
    if hopf.is_empty() {
        return Err(PlotError::Empty("no Hopf point anywhere on the range"));
    }
    let xs = hopf.iter().chain(&fold).map(|p| p.0);
    let (x0, x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    let ys = hopf.iter().chain(&fold).map(|p| p.1);
    let (y_lo, y_hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
        (a.min(y), b.max(y))
    });
    let pad = 0.08 * (y_hi - y_lo).max(1.0);
    let (y0, y1) = ((y_lo - pad).floor(), (y_hi + 2.0 * pad).ceil());
    let dimensionless = c.unit.is_empty() || c.unit == "-" || c.unit == "1";
    let unit = match (exp == 0, dimensionless) {
        (true, true) => "-".to_string(),
        (true, false) => c.unit.clone(),
        (false, true) => times_ten_to(exp),
        (false, false) => format!("{} {}", times_ten_to(exp), c.unit),
    };
    let mut svg = String::new();
    let mut groups: Vec<FineGroup> = Vec::new();
    {
        let root = SVGBackend::with_string(&mut svg, (960, 640)).into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        let others = overrides(&c.params, &[c.param.as_str()])
            .map(|o| format!("other parameters as printed except {o}"));
        let body = titled(
            &root,
            &format!("Cooperrider bogie: critical speeds against {}", c.param),
            others.as_deref(),
        )?;
        let mut chart: Chart<'_, '_> = ChartBuilder::on(&body)
            .margin(18)
            .margin_right(36)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        draw_mesh(
            &mut chart,
            &format!("{} [{unit}]", c.param),
            "speed v [m/s]",
        )?;
        let fine = draw_speeds(&mut chart, &hopf, &fold)?;
        draw_codim2(&mut chart, c, &q)?;
        let xn = q(c.nominal);
        if xn >= x0 && xn <= x1 {
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(xn, y0), (xn, y1)],
                    6,
                    5,
                    NOMINAL.stroke_width(1),
                ))
                .map_err(e)?
                .label(format!("nominal {} = {} {unit}", c.param, tick_label(xn)))
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], NOMINAL.stroke_width(1))
                });
        }
        let all: Vec<(f64, f64)> = densify(&hopf).into_iter().chain(densify(&fold)).collect();
        draw_legend(&mut chart, free_corner(&all, (x0, x1), (y0, y1)))?;
        root.present().map_err(e)?;
        groups.push(fine);
    }
    for g in groups {
        g.write_into(&mut svg)?;
    }
    Ok(svg)
}

/// The bistable band (v_NL <= v < v_L, where q has both) and the two curves at
/// sub-pixel precision (the returned `FineGroup`); the series plotters draws are empty
/// and carry the legend entries.
fn draw_speeds<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    hopf: &[(f64, f64)],
    fold: &[(f64, f64)],
) -> Result<FineGroup> {
    let e = drawing;
    let mut fine = FineGroup::open(chart, "curve")?;
    let none = std::iter::empty::<(f64, f64)>;
    let band_top: Vec<(f64, f64)> = fold
        .iter()
        .filter_map(|&(x, _)| hopf.iter().find(|h| h.0 == x).copied())
        .collect();
    if band_top.len() >= 2 {
        let mut poly: Vec<(f64, f64)> = fold
            .iter()
            .filter(|f| band_top.iter().any(|h| h.0 == f.0))
            .copied()
            .collect();
        poly.extend(band_top.iter().rev().copied());
        fine.polygon(poly, BAND, 0.45);
        chart
            .draw_series(LineSeries::new(none(), BAND.stroke_width(1)))
            .map_err(e)?
            .label("bistable: stable running and stable hunting")
            .legend(|(x, y)| {
                Rectangle::new([(x, y - 6), (x + 20, y + 6)], BAND.mix(0.45).filled())
            });
    }
    fine.line(hopf.to_vec(), LINEAR, 3.0, None);
    line_legend(
        chart,
        "v_L, linear critical speed (Hopf point)",
        LINEAR.stroke_width(3),
        LINEAR,
        3,
    )?;
    if !fold.is_empty() {
        fine.line(fold.to_vec(), NONLINEAR, 3.0, None);
        line_legend(
            chart,
            "v_NL, nonlinear critical speed (fold of cycles)",
            NONLINEAR.stroke_width(3),
            NONLINEAR,
            3,
        )?;
    }
    Ok(fine)
}

/// The generalized Hopf points, on the v_L curve.
fn draw_codim2(chart: &mut Chart<'_, '_>, c: &CriticalCurve, q: &dyn Fn(f64) -> f64) -> Result<()> {
    let e = drawing;
    let codim2: Vec<(f64, f64)> = c
        .codim2
        .iter()
        .filter_map(|p| {
            c.hopf
                .iter()
                .min_by(|a, b| {
                    (a.value - p.value)
                        .abs()
                        .total_cmp(&(b.value - p.value).abs())
                })
                .map(|h| (q(p.value), h.v_linear))
        })
        .collect();
    if !codim2.is_empty() {
        chart
            .draw_series(
                codim2
                    .iter()
                    .map(|&pt| Circle::new(pt, 7, NONLINEAR.filled())),
            )
            .map_err(e)?
            .label("generalized Hopf point (sub- to supercritical)")
            .legend(|(x, y)| Circle::new((x + 10, y), 6, NONLINEAR.filled()));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_are_clean() {
        assert_eq!(times_ten_to(6), "×10⁶");
        assert_eq!(times_ten_to(-3), "×10⁻³");
        assert_eq!(engineering(2.47e6), (6, 1e6));
        assert_eq!(engineering(1.824e5), (3, 1e3));
    }
}
