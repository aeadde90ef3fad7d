//! Fig. 2: max |q1| [mm] against v [m/s]. Stable solutions solid, unstable dashed; the
//! Hopf and fold points marked and labelled with their speeds; an optional ramping
//! trajectory in grey.

use super::{
    Chart, FineGroup, LABEL_FONT, TICK_FONT, densify, draw_mesh, free_box, overrides, titled,
};
use super::{Result, drawing};
use crate::diagram::Diagram;
use plotters::prelude::*;

const BRANCH: RGBColor = RGBColor(20, 60, 160);
const TRIVIAL: RGBColor = RGBColor(0, 0, 0);
const RAMP: RGBColor = RGBColor(150, 150, 150);
const MARK: RGBColor = RGBColor(200, 30, 30);

/// Splits the periodic branch into runs of equal stability, joined at the folds, with the
/// Hopf point (amplitude 0) in front. Coordinates (v [m/s], max |q1| [mm]).
fn stability_runs(d: &Diagram) -> Vec<(bool, Vec<(f64, f64)>)> {
    let b = &d.branch;
    let mut pts: Vec<(f64, f64, bool)> = Vec::with_capacity(b.orbits.len() + b.folds.len() + 1);
    let first_stable = b.orbits.first().is_some_and(|o| o.stable);
    pts.push((d.v_linear, 0.0, first_stable));
    for (i, o) in b.orbits.iter().enumerate() {
        pts.push((o.v, o.amplitude_q1 * 1e3, o.stable));
        for (f, &after) in b.folds.iter().zip(&b.fold_after) {
            if after == i {
                // the fold joins both runs: mark it as belonging to the run before
                pts.push((f.v, f.amplitude_q1 * 1e3, o.stable));
                pts.push((f.v, f.amplitude_q1 * 1e3, !o.stable));
            }
        }
    }
    let mut runs: Vec<(bool, Vec<(f64, f64)>)> = Vec::new();
    for (v, a, s) in pts {
        match runs.last_mut() {
            Some((stable, run)) if *stable == s => run.push((v, a)),
            _ => {
                // start a new run from the previous run's last point, so the curve is unbroken
                let start = runs.last().and_then(|(_, r)| r.last().copied());
                let mut run = Vec::new();
                if let Some(p) = start {
                    if p != (v, a) {
                        run.push(p);
                    }
                }
                run.push((v, a));
                runs.push((s, run));
            }
        }
    }
    // The branch is followed beyond the plotted speeds (the window of `bifur critical`):
    // clip each run to [v_min, v_max], cutting segments at the edges.
    let (lo, hi) = (d.v_min, d.v_max);
    let mut clipped = Vec::new();
    for (stable, run) in runs {
        let mut part: Vec<(f64, f64)> = Vec::new();
        for w in run.windows(2) {
            let ((v0, a0), (v1, a1)) = (w[0], w[1]);
            let cut = |v: f64| (v, a0 + (a1 - a0) * (v - v0) / (v1 - v0));
            let inside = |v: f64| (lo..=hi).contains(&v);
            match (inside(v0), inside(v1)) {
                (true, true) => {
                    if part.is_empty() {
                        part.push((v0, a0));
                    }
                    part.push((v1, a1));
                }
                (true, false) => {
                    if part.is_empty() {
                        part.push((v0, a0));
                    }
                    part.push(cut(if v1 > hi { hi } else { lo }));
                    clipped.push((stable, std::mem::take(&mut part)));
                }
                (false, true) => {
                    part.push(cut(if v0 > hi { hi } else { lo }));
                    part.push((v1, a1));
                }
                (false, false) => {}
            }
        }
        if run.len() == 1 && (lo..=hi).contains(&run[0].0) {
            part.push(run[0]);
        }
        if !part.is_empty() {
            clipped.push((stable, part));
        }
    }
    clipped
}

/// Renders the diagram as an SVG document: the trivial and periodic branches solid where
/// stable and dashed where not, the ramp, the Hopf and fold markers with their speeds,
/// and a legend where the data leave room.
pub fn diagram_svg(d: &Diagram) -> Result<String> {
    let e = drawing;
    let mut svg = String::new();
    let mut groups: Vec<FineGroup> = Vec::new();
    {
        let root = SVGBackend::with_string(&mut svg, (960, 640)).into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        let others = overrides(&d.params, &[]).map(|o| format!("printed parameters except {o}"));
        let body = titled(
            &root,
            "Cooperrider bogie: bifurcation diagram (cf. the paper's Fig. 2)",
            others.as_deref(),
        )?;
        let a_max = d
            .branch
            .orbits
            .iter()
            .filter(|o| o.v >= d.v_min && o.v <= d.v_max)
            .map(|o| o.amplitude_q1 * 1e3)
            .chain(
                d.ramp
                    .iter()
                    .flat_map(|r| r.peaks.iter().map(|p| p.amplitude * 1e3)),
            )
            .fold(1.0, f64::max)
            * 1.12;
        let mut chart = ChartBuilder::on(&body)
            .margin(16)
            .margin_right(36)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(d.v_min..d.v_max, -0.02 * a_max..a_max)
            .map_err(e)?;
        draw_mesh(&mut chart, "speed v [m/s]", "amplitude max |q1| [mm]")?;
        groups.push(data_lines(&mut chart, d)?);
        draw_markers(&mut chart, d, a_max)?;
        draw_diagram_legend(&mut chart, d, a_max)?;
        root.present().map_err(e)?;
    }
    for g in groups {
        g.write_into(&mut svg)?;
    }
    Ok(svg)
}

/// The data lines at sub-pixel precision (see `FineGroup`): the ramp, the trivial
/// branch (stable below v_L, unstable above) and the periodic branch's stability runs.
fn data_lines(chart: &mut Chart<'_, '_>, d: &Diagram) -> Result<FineGroup> {
    let mut fine = FineGroup::open(chart, "diagram")?;
    if let Some(r) = &d.ramp {
        fine.line(
            r.peaks
                .iter()
                .filter(|p| p.v >= d.v_min)
                .map(|p| (p.v, p.amplitude * 1e3)),
            RAMP,
            1.0,
            None,
        );
    }
    let v_l = d.v_linear.clamp(d.v_min, d.v_max);
    fine.line([(d.v_min, 0.0), (v_l, 0.0)], TRIVIAL, 3.0, None);
    fine.line([(v_l, 0.0), (d.v_max, 0.0)], TRIVIAL, 2.0, Some((8.0, 6.0)));
    for (stable, run) in stability_runs(d) {
        if stable {
            fine.line(run, BRANCH, 3.0, None);
        } else {
            fine.line(run, BRANCH, 2.0, Some((8.0, 6.0)));
        }
    }
    Ok(fine)
}

/// The Hopf point and the folds with their speeds.
fn draw_markers(chart: &mut Chart<'_, '_>, d: &Diagram, a_max: f64) -> Result<()> {
    let e = drawing;
    let font = ("sans-serif", LABEL_FONT).into_font().color(&MARK);
    let w = d.v_max - d.v_min;
    if (d.v_min..=d.v_max).contains(&d.v_linear) {
        chart
            .draw_series(std::iter::once(Circle::new(
                (d.v_linear, 0.0),
                6,
                MARK.filled(),
            )))
            .map_err(e)?;
        // the label to the right of the marker, or to its left near the right edge
        let x = if d.v_linear < d.v_max - 0.3 * w {
            d.v_linear + 0.012 * w
        } else {
            d.v_linear - 0.3 * w
        };
        chart
            .draw_series(std::iter::once(Text::new(
                format!("Hopf v_L = {:.3} m/s", d.v_linear),
                (x, 0.05 * a_max),
                font.clone(),
            )))
            .map_err(e)?;
    } else {
        let side = if d.v_linear < d.v_min {
            "below"
        } else {
            "above"
        };
        chart
            .draw_series(std::iter::once(Text::new(
                format!("Hopf v_L = {:.3} m/s, {side} the plotted range", d.v_linear),
                (d.v_min + 0.012 * w, 0.05 * a_max),
                font.clone(),
            )))
            .map_err(e)?;
    }
    for f in d
        .branch
        .folds
        .iter()
        .filter(|f| f.v >= d.v_min && f.v <= d.v_max)
    {
        let a = f.amplitude_q1 * 1e3;
        let is_vnl = d.v_nonlinear == Some(f.v);
        chart
            .draw_series(std::iter::once(TriangleMarker::new(
                (f.v, a),
                8,
                MARK.filled(),
            )))
            .map_err(e)?;
        chart
            .draw_series(std::iter::once(Text::new(
                if is_vnl {
                    format!("fold v_NL = {:.3} m/s", f.v)
                } else {
                    format!("fold {:.3} m/s", f.v)
                },
                (f.v + 0.012 * (d.v_max - d.v_min), a + 0.12 * a_max),
                font.clone(),
            )))
            .map_err(e)?;
    }
    Ok(())
}

/// The legend, drawn in data coordinates so that dashed entries look dashed, in the
/// corner of the plot the data leave free.
fn draw_diagram_legend(chart: &mut Chart<'_, '_>, d: &Diagram, a_max: f64) -> Result<()> {
    let e = drawing;
    let (w, h) = (d.v_max - d.v_min, a_max);
    let mut entries: Vec<(String, RGBColor, bool)> = vec![
        ("trivial solution x = 0, stable".into(), TRIVIAL, true),
        ("trivial solution x = 0, unstable".into(), TRIVIAL, false),
        ("hunting orbits, stable".into(), BRANCH, true),
        ("hunting orbits, unstable".into(), BRANCH, false),
    ];
    if let Some(r) = &d.ramp {
        entries.push((
            format!(
                "ramp, {} m/s²: below {} mm at {:.3} m/s",
                r.options.rate,
                r.options.threshold * 1e3,
                r.v_drop
            ),
            RAMP,
            true,
        ));
    }
    let rows = entries.len() + 1;
    let row_h = 0.055;
    let size = (0.42, row_h * rows as f64 + 0.03);
    let mut data: Vec<(f64, f64)> = stability_runs(d)
        .into_iter()
        .flat_map(|(_, run)| densify(&run))
        .collect();
    data.extend(densify(&[(d.v_min, 0.0), (d.v_max, 0.0)]));
    if let Some(r) = &d.ramp {
        data.extend(r.peaks.iter().map(|p| (p.v, p.amplitude * 1e3)));
    }
    for f in &d.branch.folds {
        // the fold labels, to the upper right of each fold marker
        for k in 0..10 {
            data.push((f.v + 0.03 * w * k as f64, f.amplitude_q1 * 1e3 + 0.12 * h));
        }
    }
    let y_lo = -0.02 * a_max;
    let (fx, fy) = free_box(&data, (d.v_min, d.v_max), (y_lo, a_max), size);
    let at = |x: f64, y: f64| (d.v_min + x * w, y_lo + y * (a_max - y_lo));
    let top = fy + size.1;
    let (x0, x1, xt) = (fx + 0.01, fx + 0.06, fx + 0.075);
    let text = ("sans-serif", TICK_FONT).into_font();
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [at(fx, top), at(fx + size.0, fy)],
            ShapeStyle::from(&WHITE.mix(0.92)).filled(),
        )))
        .map_err(e)?;
    for (i, (label, color, solid)) in entries.iter().enumerate() {
        let y = top - row_h * (i as f64 + 0.8);
        let seg = vec![at(x0, y), at(x1, y)];
        if *solid {
            chart
                .draw_series(LineSeries::new(seg, color.stroke_width(3)))
                .map_err(e)?;
        } else {
            chart
                .draw_series(DashedLineSeries::new(seg, 8, 6, color.stroke_width(2)))
                .map_err(e)?;
        }
        chart
            .draw_series(std::iter::once(Text::new(
                label.clone(),
                at(xt, y + 0.018),
                text.clone(),
            )))
            .map_err(e)?;
    }
    let y = top - row_h * (entries.len() as f64 + 0.8);
    chart
        .draw_series([
            Circle::new(at(x0 + 0.012, y), 5, MARK.filled()).into_dyn(),
            TriangleMarker::new(at(x0 + 0.035, y), 7, MARK.filled()).into_dyn(),
        ])
        .map_err(e)?;
    chart
        .draw_series(std::iter::once(Text::new(
            "Hopf point (v_L), fold (v_NL)",
            at(xt, y + 0.018),
            text,
        )))
        .map_err(e)?;
    Ok(())
}
