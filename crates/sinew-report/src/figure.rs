//! Figure kinds drawn with plotters on any backend (SVG and PNG): a heatmap with a colour bar
//! and level line, and small multiples of line charts.

use crate::contour::{viridis, Surface};
use crate::{io_err, ReportError, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// Drawing result on backend `DB`.
pub type R<DB> = std::result::Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Font used for all text. The bitmap backend rasterizes it from the embedded DejaVu Sans; the
/// SVG backend only measures with it and leaves rendering to the viewer's sans-serif font.
pub const FONT: &str = "sans-serif";
static FONT_DATA: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

fn register_fonts() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The font is a fixed, known-good file: failure here is a build defect.
        if plotters::style::register_font(FONT, FontStyle::Normal, FONT_DATA).is_err() {
            panic!("embedded DejaVu Sans is not a valid font");
        }
    });
}

/// Something drawable at a fixed pixel size.
pub trait Figure {
    /// Width and height in pixels.
    fn size(&self) -> (u32, u32);
    /// Draws onto `root` (of [`Figure::size`]).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> R<DB>;
}

/// Renders `fig` as `dir/<name>.svg` and `dir/<name>.png`; returns the SVG text.
pub fn render<F: Figure>(fig: &F, dir: &Path, name: &str) -> Result<String> {
    register_fonts();
    let size = fig.size();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        let draw = |e: &dyn std::fmt::Debug| ReportError::Draw { name: format!("{name}.svg"), message: format!("{e:?}") };
        fig.draw(&root).map_err(|e| draw(&e))?;
        root.present().map_err(|e| draw(&e))?;
    }
    // Filled cells and bars without anti-aliased seams between neighbours.
    let svg = svg.replace("<rect ", "<rect shape-rendering=\"crispEdges\" ");
    let svg_path = dir.join(format!("{name}.svg"));
    std::fs::write(&svg_path, &svg).map_err(io_err(&svg_path))?;
    let png = dir.join(format!("{name}.png"));
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        let draw = |e: &dyn std::fmt::Debug| ReportError::Draw { name: png.display().to_string(), message: format!("{e:?}") };
        fig.draw(&root).map_err(|e| draw(&e))?;
        root.present().map_err(|e| draw(&e))?;
    }
    Ok(svg)
}

/// Tick label: up to 4 significant digits, no trailing zeros.
pub fn fmt_num(v: f64) -> String {
    if v.is_nan() {
        return "–".into();
    }
    if v.abs() < 1e-12 {
        return "0".into();
    }
    if v.is_infinite() {
        return if v > 0.0 { "∞".into() } else { "−∞".into() };
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{v:.2e}");
    }
    let decimals = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
    let s = format!("{v:.decimals$}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// Line colours (Tableau 10).
pub const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];
const GREY_TEXT: RGBColor = RGBColor(70, 70, 70);
const MISSING: RGBColor = RGBColor(218, 218, 218);

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stroke {
    /// Solid line.
    Solid,
    /// Dashed line.
    Dashed,
    /// Markers only.
    Dots,
    /// A circled cross (legend of a marked point).
    Marker,
}

/// One legend entry.
#[derive(Clone, Debug)]
pub struct LegendEntry {
    /// Colour.
    pub color: RGBColor,
    /// Stroke.
    pub stroke: Stroke,
    /// Text.
    pub label: String,
}

fn draw_title<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, title: &str, subtitle: &str) -> R<DB> {
    area.draw_text(title, &(FONT, 22).into_font().color(&BLACK), (14, 8))?;
    if !subtitle.is_empty() {
        area.draw_text(subtitle, &(FONT, 14).into_font().color(&GREY_TEXT), (14, 38))?;
    }
    Ok(())
}

fn draw_legend<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, entries: &[LegendEntry], x0: i32) -> R<DB> {
    let style = (FONT, 14).into_font().color(&BLACK);
    let (_, h) = area.dim_in_pixel();
    let y = h as i32 / 2;
    let mut x = x0;
    for e in entries {
        let st = e.color.stroke_width(2);
        match e.stroke {
            Stroke::Solid => area.draw(&PathElement::new(vec![(x, y), (x + 30, y)], st))?,
            Stroke::Dashed => {
                for k in 0..4 {
                    area.draw(&PathElement::new(vec![(x + k * 8, y), (x + k * 8 + 5, y)], st))?;
                }
            }
            Stroke::Dots => {
                for k in 0..3 {
                    area.draw(&Circle::new((x + 5 + k * 10, y), 3, e.color.filled()))?;
                }
            }
            Stroke::Marker => {
                area.draw(&Circle::new((x + 15, y), 9, e.color.stroke_width(2)))?;
                area.draw(&Cross::new((x + 15, y), 5, e.color.stroke_width(2)))?;
            }
        }
        let (tw, th) = area.estimate_text_size(&e.label, &style)?;
        area.draw_text(&e.label, &style, (x + 38, y - th as i32 / 2))?;
        x += 38 + tw as i32 + 28;
    }
    Ok(())
}

fn padded(lo: f64, hi: f64, frac: f64) -> (f64, f64) {
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * (1.0 + lo.abs().max(hi.abs())) {
        let d = if lo.abs() > 0.0 { 0.05 * lo.abs() } else { 1.0 };
        return (lo - d, hi + d);
    }
    let d = (hi - lo) * frac;
    (lo - d, hi + d)
}

/// Node-centred cell edges: halfway between nodes, half a spacing beyond the ends.
fn cell_edges(nodes: &[f64]) -> Vec<f64> {
    match nodes.len() {
        0 => vec![],
        1 => {
            let (a, b) = padded(nodes[0], nodes[0], 0.0);
            vec![a, b]
        }
        n => {
            let mut e = Vec::with_capacity(n + 1);
            e.push(nodes[0] - 0.5 * (nodes[1] - nodes[0]));
            for k in 0..n - 1 {
                e.push(0.5 * (nodes[k] + nodes[k + 1]));
            }
            e.push(nodes[n - 1] + 0.5 * (nodes[n - 1] - nodes[n - 2]));
            e
        }
    }
}

/// A heatmap of a surface with a colour bar, optional level line, marker and sample points.
pub struct Heatmap {
    /// Title.
    pub title: String,
    /// Line under the title.
    pub subtitle: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// The values.
    pub surface: Surface,
    /// Colour-bar label.
    pub value_label: String,
    /// Level to contour, with its legend text.
    pub level: Option<(f64, String)>,
    /// A marked point (the best design) with its legend text.
    pub marker: Option<((f64, f64), String)>,
    /// Evaluated designs drawn as dots (scattered searches).
    pub points: Vec<(f64, f64)>,
    /// Legend text for the dots.
    pub points_label: String,
    /// Fixed colour range (else the surface's range); values beyond it get the end colours.
    pub value_range: Option<(f64, f64)>,
    /// Legend text of cells without a value.
    pub missing_label: String,
}

impl Heatmap {
    fn vrange(&self) -> (f64, f64) {
        let (lo, hi) = self.value_range.or_else(|| self.surface.range()).unwrap_or((0.0, 1.0));
        if hi - lo < 1e-12 * (1.0 + hi.abs()) {
            padded(lo, hi, 0.0)
        } else {
            (lo, hi)
        }
    }
}

impl Figure for Heatmap {
    fn size(&self) -> (u32, u32) {
        (960, 760)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> R<DB> {
        root.fill(&WHITE)?;
        let (w, h) = root.dim_in_pixel();
        let (head, rest) = root.split_vertically(64);
        draw_title(&head, &self.title, &self.subtitle)?;
        let (body, legend) = rest.split_vertically(h - 64 - 44);
        let (main, bar) = body.split_horizontally(w - 150);
        let xe = cell_edges(&self.surface.xs);
        let ye = cell_edges(&self.surface.ys);
        let (x0, x1) = (xe.first().copied().unwrap_or(0.0), xe.last().copied().unwrap_or(1.0));
        let (y0, y1) = (ye.first().copied().unwrap_or(0.0), ye.last().copied().unwrap_or(1.0));
        let (vlo, vhi) = self.vrange();
        let colour = |v: f64| {
            let (r, g, b) = viridis((v - vlo) / (vhi - vlo));
            RGBColor(r, g, b)
        };
        let mut chart = ChartBuilder::on(&main).margin(12).margin_left(6).x_label_area_size(56).y_label_area_size(84).build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .x_labels(8)
            .y_labels(8)
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .x_label_formatter(&|v| fmt_num(*v))
            .y_label_formatter(&|v| fmt_num(*v))
            .draw()?;
        let mut any_missing = false;
        let mut cells = Vec::new();
        for (i, col) in self.surface.z.iter().enumerate() {
            for (j, &v) in col.iter().enumerate() {
                let style = if v.is_finite() {
                    colour(v).filled()
                } else {
                    any_missing = true;
                    MISSING.filled()
                };
                cells.push(Rectangle::new([(xe[i], ye[j]), (xe[i + 1], ye[j + 1])], style));
            }
        }
        chart.draw_series(cells)?;
        // Values in the cells of small grids.
        let (nx, ny) = (self.surface.xs.len(), self.surface.ys.len());
        if nx <= 10 && ny <= 10 {
            for (i, col) in self.surface.z.iter().enumerate() {
                for (j, &v) in col.iter().enumerate() {
                    if !v.is_finite() {
                        continue;
                    }
                    let t = (v - vlo) / (vhi - vlo);
                    let c = if t > 0.6 { BLACK } else { WHITE };
                    let style = (FONT, 14).into_font().color(&c).pos(Pos::new(HPos::Center, VPos::Center));
                    let (px, py) = chart.backend_coord(&(self.surface.xs[i], self.surface.ys[j]));
                    // Below the marker where the marked design sits in this cell.
                    let marked = self.marker.as_ref().is_some_and(|((mx, my), _)| {
                        let (qx, qy) = chart.backend_coord(&(*mx, *my));
                        (qx - px).abs() < 14 && (qy - py).abs() < 14
                    });
                    root.draw(&Text::new(fmt_num(v), (px, if marked { py + 24 } else { py }), style))?;
                }
            }
        }
        // Axis frame over the cells.
        chart.plotting_area().draw(&Rectangle::new([(x0, y0), (x1, y1)], BLACK.stroke_width(1)))?;
        let mut entries = Vec::new();
        if !self.points.is_empty() {
            chart.draw_series(self.points.iter().map(|&p| Circle::new(p, 2, RGBColor(255, 255, 255).mix(0.8).filled())))?;
            chart.draw_series(self.points.iter().map(|&p| Circle::new(p, 2, BLACK.stroke_width(1))))?;
            entries.push(LegendEntry { color: BLACK, stroke: Stroke::Dots, label: self.points_label.clone() });
        }
        if let Some((level, label)) = &self.level {
            let segs = self.surface.contour(*level);
            chart.draw_series(segs.iter().map(|s| PathElement::new(vec![s[0], s[1]], WHITE.stroke_width(5))))?;
            chart.draw_series(segs.iter().map(|s| PathElement::new(vec![s[0], s[1]], BLACK.stroke_width(2))))?;
            entries.push(LegendEntry { color: BLACK, stroke: Stroke::Solid, label: label.clone() });
        }
        if let Some((p, label)) = &self.marker {
            chart.draw_series([Circle::new(*p, 11, WHITE.stroke_width(5))])?;
            chart.draw_series([Circle::new(*p, 11, RED.stroke_width(2))])?;
            chart.draw_series([Cross::new(*p, 6, RED.stroke_width(2))])?;
            entries.push(LegendEntry { color: RED, stroke: Stroke::Marker, label: label.clone() });
        }
        if any_missing {
            entries.push(LegendEntry { color: MISSING, stroke: Stroke::Solid, label: self.missing_label.clone() });
        }
        draw_legend(&legend, &entries, 90)?;

        // Colour bar, aligned with the plot area (same top margin and bottom label area).
        let mut cb = ChartBuilder::on(&bar)
            .margin_top(12)
            .margin_bottom(12)
            .margin_left(8)
            .margin_right(8)
            .x_label_area_size(56)
            .right_y_label_area_size(96)
            .build_cartesian_2d(0.0..1.0, vlo..vhi)?;
        cb.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_labels(8)
            .y_desc(self.value_label.as_str())
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 15))
            .y_label_formatter(&|v| fmt_num(*v))
            .draw()?;
        let n = 120;
        cb.draw_series((0..n).map(|k| {
            let a = vlo + (vhi - vlo) * k as f64 / n as f64;
            let b = vlo + (vhi - vlo) * (k + 1) as f64 / n as f64;
            Rectangle::new([(0.0, a), (1.0, b)], colour(0.5 * (a + b)).filled())
        }))?;
        cb.plotting_area().draw(&Rectangle::new([(0.0, vlo), (1.0, vhi)], BLACK.stroke_width(1)))?;
        if self.surface.range().is_some_and(|(_, hi)| hi > vhi) {
            let (px, py) = cb.backend_coord(&(0.5, vhi));
            root.draw(&Text::new(format!("≥ {}", fmt_num(vhi)), (px, py - 4), (FONT, 13).into_font().color(&BLACK).pos(Pos::new(HPos::Center, VPos::Bottom))))?;
        }
        if let Some((level, _)) = &self.level {
            if *level >= vlo && *level <= vhi {
                cb.draw_series([PathElement::new(vec![(0.0, *level), (1.0, *level)], WHITE.stroke_width(4))])?;
                cb.draw_series([PathElement::new(vec![(0.0, *level), (1.0, *level)], BLACK.stroke_width(2))])?;
            }
        }
        if let Some(((mx, my), _)) = &self.marker {
            // Tick the marked design's value on the bar.
            let i = self.surface.xs.iter().position(|x| (x - mx).abs() <= 1e-9 * (1.0 + mx.abs()));
            let j = self.surface.ys.iter().position(|y| (y - my).abs() <= 1e-9 * (1.0 + my.abs()));
            if let (Some(i), Some(j)) = (i, j) {
                let v = self.surface.z[i][j];
                if v.is_finite() {
                    cb.draw_series([PathElement::new(vec![(0.0, v), (0.35, v)], RED.stroke_width(3))])?;
                }
            }
        }
        Ok(())
    }
}

/// One series of a chart.
#[derive(Clone, Debug)]
pub struct Line {
    /// x values.
    pub xs: Vec<f64>,
    /// y values (non-finite values break the line).
    pub ys: Vec<f64>,
    /// Colour.
    pub color: RGBColor,
    /// Stroke.
    pub stroke: Stroke,
    /// Width in pixels.
    pub width: u32,
}

/// One chart of a [`Panels`] figure.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    /// Title above the chart.
    pub title: String,
    /// y axis label.
    pub y_label: String,
    /// Series.
    pub lines: Vec<Line>,
    /// Fixed y range (else from the data).
    pub y_range: Option<(f64, f64)>,
    /// Horizontal reference line (value, colour).
    pub hline: Option<f64>,
}

/// Small multiples: a grid of line charts sharing the x axis label, with one legend.
pub struct Panels {
    /// Title.
    pub title: String,
    /// Line under the title.
    pub subtitle: String,
    /// x axis label (under the bottom row).
    pub x_label: String,
    /// Charts, row by row.
    pub panels: Vec<Panel>,
    /// Columns.
    pub columns: usize,
    /// Pixel size of one chart.
    pub panel_size: (u32, u32),
    /// Legend.
    pub legend: Vec<LegendEntry>,
}

const HEAD: u32 = 64;
const LEGEND: u32 = 34;

impl Figure for Panels {
    fn size(&self) -> (u32, u32) {
        let rows = self.panels.len().div_ceil(self.columns.max(1)) as u32;
        (self.panel_size.0 * self.columns.max(1) as u32 + 20, HEAD + LEGEND + rows * self.panel_size.1 + 8)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> R<DB> {
        root.fill(&WHITE)?;
        let cols = self.columns.max(1);
        let rows = self.panels.len().div_ceil(cols);
        let (head, rest) = root.split_vertically(HEAD);
        draw_title(&head, &self.title, &self.subtitle)?;
        let (legend, grid) = rest.split_vertically(LEGEND);
        draw_legend(&legend, &self.legend, 20)?;
        let grid = grid.margin(0, 8, 10, 10);
        let areas = grid.split_evenly((rows.max(1), cols));
        for (k, (p, area)) in self.panels.iter().zip(areas.iter()).enumerate() {
            let bottom = k + cols >= self.panels.len();
            let finite = |v: &&f64| v.is_finite();
            let (mut xlo, mut xhi) = (f64::INFINITY, f64::NEG_INFINITY);
            let (mut ylo, mut yhi) = (f64::INFINITY, f64::NEG_INFINITY);
            for l in &p.lines {
                for x in l.xs.iter().filter(finite) {
                    xlo = xlo.min(*x);
                    xhi = xhi.max(*x);
                }
                for y in l.ys.iter().filter(finite) {
                    ylo = ylo.min(*y);
                    yhi = yhi.max(*y);
                }
            }
            if let Some(h) = p.hline {
                ylo = ylo.min(h);
                yhi = yhi.max(h);
            }
            let (xlo, xhi) = if xlo.is_finite() { padded(xlo, xhi, 0.0) } else { (0.0, 1.0) };
            let (ylo, yhi) = p.y_range.unwrap_or_else(|| padded(ylo, yhi, 0.06));
            let mut chart = ChartBuilder::on(area)
                .caption(p.title.as_str(), (FONT, 14))
                .margin(6)
                .margin_right(14)
                .x_label_area_size(40)
                .y_label_area_size(66)
                .build_cartesian_2d(xlo..xhi, ylo..yhi)?;
            let mut mesh = chart.configure_mesh();
            mesh.light_line_style(RGBColor(244, 244, 244))
                .max_light_lines(1)
                .bold_line_style(RGBColor(215, 215, 215))
                .x_labels(6)
                .y_labels(5)
                .label_style((FONT, 12))
                .axis_desc_style((FONT, 13))
                .x_label_formatter(&|v| fmt_num(*v))
                .y_label_formatter(&|v| fmt_num(*v));
            if bottom {
                mesh.x_desc(self.x_label.as_str());
            }
            if !p.y_label.is_empty() {
                mesh.y_desc(p.y_label.as_str());
            }
            mesh.draw()?;
            if let Some(h) = p.hline {
                chart.draw_series([PathElement::new(vec![(xlo, h), (xhi, h)], BLACK.mix(0.6).stroke_width(1))])?;
            }
            for l in &p.lines {
                let pts: Vec<(f64, f64)> = l.xs.iter().copied().zip(l.ys.iter().copied()).collect();
                match l.stroke {
                    Stroke::Dots => {
                        chart.draw_series(
                            pts.iter().filter(|p| p.0.is_finite() && p.1.is_finite()).map(|&p| Circle::new(p, l.width, l.color.mix(0.7).filled())),
                        )?;
                    }
                    _ => {
                        let runs = pts.split(|p| !(p.0.is_finite() && p.1.is_finite())).filter(|r| !r.is_empty());
                        let runs: Vec<Vec<(f64, f64)>> = runs.flat_map(|r| split_sharp(r, &|p| chart.backend_coord(p))).collect();
                        for run in &runs {
                            let style = l.color.stroke_width(l.width);
                            if l.stroke == Stroke::Dashed {
                                chart.draw_series(DashedLineSeries::new(run.iter().copied(), 7, 5, style))?;
                            } else {
                                chart.draw_series(LineSeries::new(run.iter().copied(), style))?;
                            }
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

type Polyline = Vec<(f64, f64)>;
type ToPixel<'a> = dyn Fn(&(f64, f64)) -> (i32, i32) + 'a;

/// Splits a polyline where it turns sharply (in pixels), so that thick lines get no long
/// miter spikes at the turns (the bitmap rasterizer has no miter limit).
fn split_sharp(pts: &[(f64, f64)], px: &ToPixel<'_>) -> Vec<Polyline> {
    let mut out = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let mut last_dir: Option<(f64, f64)> = None;
    let mut last_px: Option<(i32, i32)> = None;
    for p in pts {
        let q = px(p);
        if let Some(lp) = last_px {
            if q == lp {
                continue;
            }
            let d = ((q.0 - lp.0) as f64, (q.1 - lp.1) as f64);
            let n = (d.0 * d.0 + d.1 * d.1).sqrt();
            let d = (d.0 / n, d.1 / n);
            if let Some(ld) = last_dir {
                // Direction change above ~100 degrees: start a new polyline at the vertex.
                if ld.0 * d.0 + ld.1 * d.1 < -0.17 && cur.len() >= 2 {
                    let v = *cur.last().unwrap();
                    out.push(std::mem::take(&mut cur));
                    cur.push(v);
                }
            }
            last_dir = Some(d);
        }
        cur.push(*p);
        last_px = Some(q);
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn number_format() {
        assert_eq!(fmt_num(0.0), "0");
        assert_eq!(fmt_num(0.05), "0.05");
        assert_eq!(fmt_num(-0.12000000000000001), "-0.12");
        assert_eq!(fmt_num(476.0875), "476.1");
        assert_eq!(fmt_num(12345.0), "12345");
        assert_eq!(fmt_num(1e-5), "1.00e-5");
        assert_eq!(fmt_num(-1.3877787807814457e-17), "0");
        assert_eq!(fmt_num(f64::NAN), "–");
    }

    #[test]
    fn sharp_turns_split_lines() {
        let px = |p: &(f64, f64)| (p.0 as i32, p.1 as i32);
        let zigzag = [(0.0, 0.0), (10.0, 100.0), (20.0, 0.0), (30.0, 100.0)];
        let runs = split_sharp(&zigzag, &px);
        assert_eq!(runs.len(), 3);
        assert_eq!(runs[1], vec![(10.0, 100.0), (20.0, 0.0)]);
        let smooth = [(0.0, 0.0), (10.0, 1.0), (20.0, 3.0), (30.0, 2.0)];
        assert_eq!(split_sharp(&smooth, &px).len(), 1);
    }

    #[test]
    fn edges_are_centred_on_nodes() {
        assert_eq!(cell_edges(&[0.0, 1.0, 2.0]), vec![-0.5, 0.5, 1.5, 2.5]);
    }
}
