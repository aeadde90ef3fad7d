//! SVG figures drawn with plotters' SVG backend (real `<text>` elements, no font
//! libraries needed). Every figure has a data sibling (CSV or JSON) written by its command.

pub mod curve;
pub mod diagram;
pub mod fig3;
pub mod multi_element;
pub mod reliability;
pub mod risk;
pub mod sensitivity;
pub mod timeseries;
pub mod uq;

/// plotters' SVG backend writes font sizes as requested / 1.24; ask for this to get
/// about 14 px labels.
pub(crate) const LABEL_FONT: f64 = 18.0;
/// Tick label size (about 12 px in the SVG).
pub(crate) const TICK_FONT: f64 = 15.0;
/// Title size (about 16 px in the SVG).
pub(crate) const TITLE_FONT: f64 = 20.0;

/// Why a figure could not be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlotError {
    /// plotters' drawing failed.
    #[error("drawing: {0}")]
    Drawing(String),
    /// The data hold nothing to draw.
    #[error("nothing to draw: {0}")]
    Empty(&'static str),
}

/// Results of the plots.
pub type Result<T> = std::result::Result<T, PlotError>;

/// plotters' error as a [`PlotError`].
pub(crate) fn drawing<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> PlotError {
    PlotError::Drawing(e.to_string())
}
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// A chart with f64 axes, the only kind bifur draws.
pub(crate) type Chart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The axes, labels and light grid shared by every figure.
pub(crate) fn draw_mesh(chart: &mut Chart<'_, '_>, x_desc: &str, y_desc: &str) -> Result<()> {
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(("sans-serif", TICK_FONT))
        .axis_desc_style(("sans-serif", LABEL_FONT))
        .light_line_style(RGBColor(238, 238, 238))
        .x_label_formatter(&|v| tick_label(*v))
        .y_label_formatter(&|v| tick_label(*v))
        .draw()
        .map_err(drawing)
}

/// A legend entry without data: an empty series of `series` style labelled `label`,
/// shown as a short line of `colour`, `width` pixels wide (the data themselves are drawn
/// at sub-pixel precision by a [`FineGroup`]).
pub(crate) fn line_legend<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    label: impl Into<String>,
    series: ShapeStyle,
    colour: RGBColor,
    width: u32,
) -> Result<()> {
    chart
        .draw_series(LineSeries::new(std::iter::empty::<(f64, f64)>(), series))
        .map_err(drawing)?
        .label(label)
        .legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(width))
        });
    Ok(())
}

/// The legend box of the series labels, in the given corner.
pub(crate) fn draw_legend<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    position: SeriesLabelPosition,
) -> Result<()> {
    chart
        .configure_series_labels()
        .position(position)
        .label_font(("sans-serif", TICK_FONT))
        .background_style(WHITE.mix(0.9))
        .border_style(RGBColor(180, 180, 180))
        .draw()
        .map_err(drawing)
}

/// Data lines at sub-pixel precision. plotters' SVG backend maps every coordinate to a
/// whole pixel, which draws a gently sloping curve as a staircase; a [`FineGroup`] keeps
/// the float pixel coordinates of its lines and polygons and is written into the SVG in
/// place of a marker drawn where the group was opened, so it keeps its place in the
/// drawing order (under legends drawn later), clipped to the plotting area.
pub(crate) struct FineGroup {
    key: String,
    x: (f64, f64, f64, f64),
    y: (f64, f64, f64, f64),
    clip: (f64, f64, f64, f64),
    body: String,
}

impl FineGroup {
    /// Opens a group in `chart`: `key` must be unique in the figure.
    pub(crate) fn open(chart: &mut Chart<'_, '_>, key: &str) -> Result<Self> {
        let area = chart.plotting_area();
        let (xr, yr) = (area.get_x_range(), area.get_y_range());
        let a = area.map_coordinate(&(xr.start, yr.start));
        let b = area.map_coordinate(&(xr.end, yr.end));
        let marker = format!("fine-group-{key}");
        chart
            .draw_series(std::iter::once(Text::new(
                marker.clone(),
                (xr.start, yr.start),
                ("sans-serif", 1.0).into_font(),
            )))
            .map_err(drawing)?;
        let (x0, x1) = (a.0.min(b.0) as f64, a.0.max(b.0) as f64);
        let (y0, y1) = (a.1.min(b.1) as f64, a.1.max(b.1) as f64);
        Ok(Self {
            key: marker,
            x: (xr.start, xr.end, a.0 as f64, b.0 as f64),
            y: (yr.start, yr.end, a.1 as f64, b.1 as f64),
            clip: (x0, y0, x1 - x0, y1 - y0),
            body: String::new(),
        })
    }

    fn px(&self, (u, v): (f64, f64)) -> (f64, f64) {
        let (u0, u1, p0, p1) = self.x;
        let (v0, v1, q0, q1) = self.y;
        (
            p0 + (u - u0) / (u1 - u0) * (p1 - p0),
            q0 + (v - v0) / (v1 - v0) * (q1 - q0),
        )
    }

    fn points(&self, pts: impl IntoIterator<Item = (f64, f64)>) -> String {
        pts.into_iter()
            .filter(|(u, v)| u.is_finite() && v.is_finite())
            .map(|p| {
                let (a, b) = self.px(p);
                format!("{a:.2},{b:.2}")
            })
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// A polyline of `width` px, solid or dashed (dash, gap in px).
    pub(crate) fn line(
        &mut self,
        pts: impl IntoIterator<Item = (f64, f64)>,
        color: RGBColor,
        width: f64,
        dash: Option<(f64, f64)>,
    ) {
        let dash = dash.map_or(String::new(), |(d, g)| {
            format!(" stroke-dasharray=\"{d} {g}\"")
        });
        let RGBColor(r, g, b) = color;
        self.body += &format!(
            "<polyline fill=\"none\" stroke=\"#{r:02X}{g:02X}{b:02X}\" stroke-width=\"{width}\" stroke-linejoin=\"round\"{dash} points=\"{}\"/>\n",
            self.points(pts)
        );
    }

    /// A filled polygon with `opacity`.
    pub(crate) fn polygon(
        &mut self,
        pts: impl IntoIterator<Item = (f64, f64)>,
        color: RGBColor,
        opacity: f64,
    ) {
        let RGBColor(r, g, b) = color;
        self.body += &format!(
            "<polygon fill=\"#{r:02X}{g:02X}{b:02X}\" fill-opacity=\"{opacity}\" stroke=\"none\" points=\"{}\"/>\n",
            self.points(pts)
        );
    }

    /// Writes the group into `svg` in place of its marker.
    pub(crate) fn write_into(self, svg: &mut String) -> Result<()> {
        let at = svg
            .find(&self.key)
            .ok_or_else(|| PlotError::Drawing(format!("the marker of {} is missing", self.key)))?;
        let start = svg[..at].rfind("<text").ok_or_else(|| {
            PlotError::Drawing(format!("the marker of {} is not a text", self.key))
        })?;
        let end =
            at + svg[at..].find("</text>").ok_or_else(|| {
                PlotError::Drawing(format!("the marker of {} is not closed", self.key))
            })? + "</text>".len();
        let (x, y, w, h) = self.clip;
        let id = self.key.replace(' ', "-");
        let group = format!(
            "<clipPath id=\"{id}\"><rect x=\"{x}\" y=\"{y}\" width=\"{w}\" height=\"{h}\"/></clipPath>\n<g clip-path=\"url(#{id})\">\n{}</g>",
            self.body
        );
        svg.replace_range(start..end, &group);
        Ok(())
    }
}

/// Draws a centred title and, when given, a smaller subtitle under it at the top of
/// `root`, and returns the area below them for the chart.
pub(crate) fn titled<'a>(
    root: &DrawingArea<SVGBackend<'a>, plotters::coord::Shift>,
    title: &str,
    subtitle: Option<&str>,
) -> Result<DrawingArea<SVGBackend<'a>, plotters::coord::Shift>> {
    let e = drawing;
    let (w, _) = root.dim_in_pixel();
    let height = if subtitle.is_some() { 56 } else { 34 };
    let (top, body) = root.split_vertically(height);
    let centre = |size: f64| {
        ("sans-serif", size).into_font().into_text_style(&top).pos(
            plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Top,
            ),
        )
    };
    top.draw(&Text::new(
        title.to_string(),
        (w as i32 / 2, 8),
        centre(TITLE_FONT),
    ))
    .map_err(e)?;
    if let Some(sub) = subtitle {
        top.draw(&Text::new(
            sub.to_string(),
            (w as i32 / 2, 34),
            centre(TICK_FONT),
        ))
        .map_err(e)?;
    }
    Ok(body)
}

/// An integer in superscript digits: 3 -> "³", -12 -> "⁻¹²".
pub(crate) fn superscript(e: i32) -> String {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let digits: String = e
        .unsigned_abs()
        .to_string()
        .chars()
        .map(|c| SUP[c.to_digit(10).unwrap_or(0) as usize])
        .collect();
    format!("{}{digits}", if e < 0 { "⁻" } else { "" })
}

/// A tick label without needless digits: "2.5", "60", "-1.25", never "-0" or "10.0".
pub(crate) fn tick_label(v: f64) -> String {
    let r = (v * 1e6).round() / 1e6;
    let r = if r == 0.0 { 0.0 } else { r };
    let s = format!("{r:.6}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// The parameters that differ from the printed bogie's, as "name = value, ..." (without
/// `except`), or None when there are none: the subtitle of a figure.
pub(crate) fn overrides(params: &crate::model::BogieParams, except: &[&str]) -> Option<String> {
    let printed = crate::model::BogieParams::default();
    let list: Vec<String> = crate::model::BogieParams::names()
        .into_iter()
        .filter(|n| !except.contains(n) && !crate::model::BogieParams::is_derived(n))
        .filter_map(|n| {
            let (a, b) = (params.get(n)?, printed.get(n)?);
            (a != b).then(|| format!("{n} = {a}"))
        })
        .collect();
    (!list.is_empty()).then(|| list.join(", "))
}

/// The corners a legend box of size (w, h) (fractions of the plot) may take, as the
/// fractions (x0, y0) of its lower-left corner, with plotters' names for them: upper
/// left, upper right, lower right, lower left, in that order of preference.
fn legend_corners((w, h): (f64, f64)) -> [((f64, f64), SeriesLabelPosition); 4] {
    [
        ((0.01, 0.99 - h), SeriesLabelPosition::UpperLeft),
        ((0.99 - w, 0.99 - h), SeriesLabelPosition::UpperRight),
        ((0.99 - w, 0.03), SeriesLabelPosition::LowerRight),
        ((0.01, 0.03), SeriesLabelPosition::LowerLeft),
    ]
}

/// The corner of [`legend_corners`] whose box covers the fewest of `points` (data
/// coordinates in `x` x `y`; polylines should be [`densify`]d first).
fn best_corner(
    points: &[(f64, f64)],
    x: (f64, f64),
    y: (f64, f64),
    size: (f64, f64),
) -> ((f64, f64), SeriesLabelPosition) {
    let (w, h) = size;
    let covered = |(cx, cy): (f64, f64)| {
        points
            .iter()
            .filter(|(px, py)| {
                let fx = (px - x.0) / (x.1 - x.0);
                let fy = (py - y.0) / (y.1 - y.0);
                fx >= cx && fx <= cx + w && fy >= cy && fy <= cy + h
            })
            .count()
    };
    legend_corners(size)
        .into_iter()
        .min_by_key(|(c, _)| covered(*c))
        .expect("four corners")
}

/// The lower-left corner (fractions of the plot) of a hand-drawn legend box of `size`
/// that covers the fewest data points (see [`best_corner`]).
pub(crate) fn free_box(
    points: &[(f64, f64)],
    x: (f64, f64),
    y: (f64, f64),
    size: (f64, f64),
) -> (f64, f64) {
    best_corner(points, x, y, size).0
}

/// The position of plotters' legend box that covers the fewest data points, for a box
/// of about 40 % x 30 % of the plot (see [`best_corner`]).
pub(crate) fn free_corner(
    points: &[(f64, f64)],
    x: (f64, f64),
    y: (f64, f64),
) -> SeriesLabelPosition {
    best_corner(points, x, y, (0.4, 0.3)).1
}

/// The points of a polyline with extra points on long segments (for the legend's
/// search for free space: a long straight segment crosses boxes its ends miss).
pub(crate) fn densify(run: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for w in run.windows(2) {
        for k in 0..16 {
            let t = k as f64 / 16.0;
            out.push((
                w[0].0 + t * (w[1].0 - w[0].0),
                w[0].1 + t * (w[1].1 - w[0].1),
            ));
        }
    }
    out.extend(run.last());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fine group's line keeps fractional pixel coordinates, maps the data corners to
    /// the plotting area's corners, and replaces its marker in the SVG.
    #[test]
    fn fine_groups_draw_at_sub_pixel_precision() {
        let mut svg = String::new();
        let mut groups = Vec::new();
        {
            let root = SVGBackend::with_string(&mut svg, (200, 100)).into_drawing_area();
            let mut chart = ChartBuilder::on(&root)
                .build_cartesian_2d(0.0..1.0, 0.0..1.0)
                .unwrap();
            let mut g = FineGroup::open(&mut chart, "t").unwrap();
            g.line(
                [(0.0, 0.0), (0.5, 0.333), (1.0, 1.0)],
                RGBColor(1, 2, 3),
                2.0,
                None,
            );
            groups.push(g);
            root.present().unwrap();
        }
        for g in groups {
            g.write_into(&mut svg).unwrap();
        }
        assert!(!svg.contains(">fine-group-t<"), "{svg}");
        assert!(svg.contains("stroke=\"#010203\""), "{svg}");
        // (0, 0) is the lower left pixel (0, 99), (1, 1) the upper right (199, 0), as
        // plotters maps them; 0.333 of 99 px is 32.967 px, not a whole 33
        assert!(
            svg.contains("points=\"0.00,99.00 99.50,66.03 199.00,0.00\""),
            "{svg}"
        );
    }

    #[test]
    fn ticks_and_subtitles() {
        assert_eq!(tick_label(10.0), "10");
        assert_eq!(tick_label(2.5), "2.5");
        assert_eq!(tick_label(-1e-9), "0");
        let mut p = crate::model::BogieParams::default();
        assert_eq!(overrides(&p, &[]), None);
        p.set("k6", 3e6).unwrap();
        assert_eq!(overrides(&p, &[]).as_deref(), Some("k6 = 3000000"));
        assert_eq!(overrides(&p, &["k6"]), None);
        // a cloud in the upper left sends the legend to the upper right
        let pts: Vec<(f64, f64)> = (0..20).map(|i| (0.1 + 0.01 * i as f64, 0.9)).collect();
        assert_eq!(
            free_box(&pts, (0.0, 1.0), (0.0, 1.0), (0.4, 0.3)),
            (0.59, 0.69)
        );
    }
}
