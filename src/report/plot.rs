//! SVG line charts (plotters) for reports.
//!
//! The axes, ticks and legend are laid out here rather than by plotters'
//! defaults: ticks at 1, 2, 5 × 10ⁿ printed with no trailing zeros ("50",
//! "0.25"), a legend whose samples are drawn like their series (dashes,
//! markers) and placed where it covers no data: the first free corner or
//! edge of the plotting area, else a band below the chart.

use crate::Result;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// A named line.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text; an empty name leaves the series out of the legend.
    pub name: String,
    /// (x, y) points; non-finite points are skipped.
    pub points: Vec<(f64, f64)>,
    /// Dashed instead of solid.
    pub dashed: bool,
    /// Colour index into the palette; default the series' position.
    pub color: Option<usize>,
    /// A marker at each point instead of a line.
    pub markers: bool,
}

impl Series {
    /// A solid line.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            name: name.into(),
            points,
            dashed: false,
            color: None,
            markers: false,
        }
    }

    /// The same line in palette colour `i`.
    pub fn color(mut self, i: usize) -> Self {
        self.color = Some(i);
        self
    }

    /// The same line, dashed.
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }

    /// The same data as markers (filled circles) without a line.
    pub fn markers(mut self) -> Self {
        self.markers = true;
        self
    }
}

/// A filled polygon drawn under the lines (a terrain patch), with a label.
#[derive(Debug, Clone)]
pub struct Area {
    /// Label.
    pub name: String,
    /// Outline (x, y).
    pub outline: Vec<(f64, f64)>,
    /// Grey level 0 (black) to 1 (white), from μ.
    pub shade: f64,
}

/// A chart: title, axis labels, lines, optional areas, optional equal scale.
#[derive(Debug, Clone, Default)]
pub struct Chart {
    /// Title.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// Lines.
    pub series: Vec<Series>,
    /// Areas below the lines.
    pub areas: Vec<Area>,
    /// Same metres per pixel on both axes (for paths).
    pub equal_aspect: bool,
    /// Logarithmic y axis; points with y ≤ 0 are skipped.
    pub log_y: bool,
}

const COLORS: [RGBColor; 8] = [
    RGBColor(0, 0, 0),
    RGBColor(214, 39, 40),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
];

const SIZE: (u32, u32) = (900, 560);

/// Dash length and gap (px), for the lines and their legend samples alike.
const DASH: (u32, u32) = (6, 4);
/// Marker radius (px).
const MARKER_R: i32 = 4;
const LINE_W: u32 = 2;

// Nominal sizes: plotters writes font-size = nominal / 1.24 into the SVG.
const TITLE_FONT: u32 = 20;
const TICK_FONT: u32 = 16;
const DESC_FONT: u32 = 17;
const LEGEND_FONT: u32 = 17;
const AREA_FONT: u32 = 16;
/// Legend geometry (px): sample length, gap sample–text, row height, padding,
/// and the inset of an in-plot legend from the plotting area's edges.
const SAMPLE_W: i32 = 26;
const SAMPLE_GAP: i32 = 6;
const ROW_H: i32 = 20;
const PAD: i32 = 6;
const INSET: i32 = 8;

type Coord2 = Cartesian2d<Axis, Axis>;

/// A plotters failure as the library's error.
fn err(e: impl std::fmt::Display) -> crate::Error {
    crate::Error::Plot(e.to_string())
}

// ---------------------------------------------------------------- ticks ----

/// A tick value as text with as few decimals as it needs: `50.0` → "50",
/// `0.25` → "0.25", `0.1 + 0.2` → "0.3"; rounded to 12 significant digits,
/// never "-0".
pub fn tick_label(v: f64) -> String {
    format_tick(v, false)
}

/// `tick_label`, or with `sci` in exponent form ("2.5e-7").
fn format_tick(v: f64, sci: bool) -> String {
    if !v.is_finite() {
        return String::new();
    }
    let r: f64 = format!("{v:.11e}").parse().unwrap_or(v);
    if r == 0.0 {
        "0".into()
    } else if sci {
        format!("{r:e}")
    } else {
        format!("{r}")
    }
}

/// 10ⁿ with superscript digits.
fn power_label(n: i32) -> String {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::from("10");
    if n < 0 {
        s.push('⁻');
    }
    for d in n.unsigned_abs().to_string().bytes() {
        s.push(SUP[(d - b'0') as usize]);
    }
    s
}

/// An axis: its range (log10 of the values on a log axis), tick positions
/// and their labels.
#[derive(Debug, Clone)]
struct Axis {
    lo: f64,
    hi: f64,
    ticks: Vec<f64>,
    labels: Vec<String>,
    /// Minor grid positions (log axes).
    minor: Vec<f64>,
}

impl Axis {
    /// Ticks at 1, 2 or 5 × 10ⁿ, about `target` of them.
    fn linear(lo: f64, hi: f64, target: usize) -> Self {
        let ticks = nice_ticks(lo, hi, target);
        let big = ticks.iter().fold(0.0f64, |m, t| m.max(t.abs()));
        let sci = !(1e-3..1e6).contains(&big);
        let labels = ticks.iter().map(|&t| format_tick(t, sci)).collect();
        Self {
            lo,
            hi,
            ticks,
            labels,
            minor: Vec::new(),
        }
    }

    /// `lo`, `hi` in log10 of the values: ticks at whole decades (every
    /// k-th if there are many), with 2…9 × 10ⁿ as minor grid; within less
    /// than two decades, ticks at 1, 2, 5 × 10ⁿ.
    fn log(lo: f64, hi: f64, target: usize) -> Self {
        let (d0, d1) = (lo.ceil() as i32, hi.floor() as i32);
        let decades = (d1 - d0 + 1).max(0) as usize;
        let mut minor = Vec::new();
        let (ticks, labels): (Vec<f64>, Vec<String>) = if decades >= 2 {
            let every = decades.div_ceil(target.max(2)).max(1);
            let exps: Vec<i32> = (d0..=d1)
                .filter(|e| ((e - d0) as usize).is_multiple_of(every))
                .collect();
            let plain = exps.iter().all(|e| (-3..=4).contains(e));
            if every == 1 && decades <= 8 {
                for e in (lo.floor() as i32)..=d1 {
                    for m in 2..=9 {
                        let v = (m as f64).log10() + e as f64;
                        if v > lo && v < hi {
                            minor.push(v);
                        }
                    }
                }
            }
            exps.iter()
                .map(|&e| {
                    let label = if plain {
                        format_tick(10f64.powi(e), false)
                    } else {
                        power_label(e)
                    };
                    (e as f64, label)
                })
                .unzip()
        } else {
            let mut t = Vec::new();
            for e in (lo.floor() as i32)..=(hi.ceil() as i32) {
                for m in [1.0, 2.0, 5.0] {
                    let v = m * 10f64.powi(e);
                    if (lo..=hi).contains(&v.log10()) {
                        t.push(v);
                    }
                }
            }
            if t.len() < 2 {
                let lin = Axis::linear(10f64.powf(lo), 10f64.powf(hi), target.min(5));
                t = lin.ticks.into_iter().filter(|&v| v > 0.0).collect();
            }
            let sci = t.iter().any(|&v| !(1e-3..1e6).contains(&v));
            t.iter().map(|&v| (v.log10(), format_tick(v, sci))).unzip()
        };
        Self {
            lo,
            hi,
            ticks,
            labels,
            minor,
        }
    }

    fn label_of(&self, v: f64) -> String {
        let tol = 1e-9 * (self.hi - self.lo).abs();
        self.ticks
            .iter()
            .position(|t| (t - v).abs() <= tol)
            .map_or_else(|| tick_label(v), |i| self.labels[i].clone())
    }
}

/// Plotters draws the axis with these ticks; the mapping is linear (in
/// log10 of the values on a log axis).
impl Ranged for Axis {
    type ValueType = f64;
    type FormatOption = DefaultFormatting;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let span = self.hi - self.lo;
        if span == 0.0 {
            return (limit.0 + limit.1) / 2;
        }
        let t = (v - self.lo) / span;
        limit.0 + ((limit.1 - limit.0) as f64 * t + 1e-3).floor() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.minor.clone()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

/// Multiples of a step of 1, 2 or 5 × 10ⁿ within [lo, hi], about `target`
/// of them.
fn nice_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    let span = hi - lo;
    if !span.is_finite() || span <= 0.0 {
        return vec![lo];
    }
    let raw = span / target.max(1) as f64;
    // A span of a few subnormals (a field at 5e-324) has no decade to tick.
    if raw.is_nan() || raw <= 1e-300 {
        return vec![lo, hi];
    }
    let e = raw.log10().floor() as i32;
    let mag = 10f64.powi(e);
    // The finest step that gives at most 1.5 × target ticks.
    let most = 1.5 * target.max(1) as f64;
    let m = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .find(|&m| span / (m * mag) <= most)
        .unwrap_or(10.0);
    let step = m * mag;
    // k·m / 10^(−e) keeps decimal ticks as close to the decimals as f64 can.
    let value = |k: f64| {
        if e < 0 {
            k * m / 10f64.powi(-e)
        } else {
            k * m * mag
        }
    };
    let (k0, k1) = ((lo / step - 1e-9).ceil(), (hi / step + 1e-9).floor());
    (k0 as i64..=k1 as i64).map(|k| value(k as f64)).collect()
}

/// [a, b] widened by 5 % on each side; a (near) single value gets ±5 % of
/// its magnitude (±0.5 at zero), so that its ticks stay round.
fn pad(a: f64, b: f64) -> (f64, f64) {
    let big = a.abs().max(b.abs());
    if b - a <= 1e-6 * big || b - a <= 1e-12 {
        let (c, h) = ((a + b) / 2.0, if big > 0.0 { 0.05 * big } else { 0.5 });
        return (c - h, c + h);
    }
    let span = b - a;
    (a - 0.05 * span, b + 0.05 * span)
}

// --------------------------------------------------------------- legend ----

/// Text width estimate (px) at nominal font size `size`; generous for sans-serif.
fn text_width(s: &str, size: u32) -> i32 {
    (s.chars().count() as f64 * 0.6 * size as f64 / 1.24).ceil() as i32
}

/// Width and height (px) of a one-column legend box.
fn legend_box(names: &[&str]) -> (i32, i32) {
    let text = names
        .iter()
        .map(|n| text_width(n, LEGEND_FONT))
        .max()
        .unwrap_or(0);
    (
        2 * PAD + SAMPLE_W + SAMPLE_GAP + text,
        2 * PAD + ROW_H * names.len() as i32,
    )
}

/// The first candidate slot for a `w`×`h` legend in a `plot_w`×`plot_h`
/// plotting area that covers none of `obstacles` (pixels relative to the
/// plotting area); corners first (upper right, upper left, lower right,
/// lower left), then the middles of the edges.
fn pick_slot(
    (plot_w, plot_h): (i32, i32),
    (w, h): (i32, i32),
    obstacles: &[(i32, i32)],
) -> Option<(i32, i32)> {
    if w + 2 * INSET > plot_w || h + 2 * INSET > plot_h {
        return None;
    }
    let (l, r) = (INSET, plot_w - INSET - w);
    let (t, b) = (INSET, plot_h - INSET - h);
    let (cx, cy) = ((plot_w - w) / 2, (plot_h - h) / 2);
    let slots = [
        (r, t),
        (l, t),
        (r, b),
        (l, b),
        (cx, t),
        (cx, b),
        (r, cy),
        (l, cy),
    ];
    // A margin of a few pixels keeps lines from grazing the box edge.
    let m = 4;
    slots.into_iter().find(|&(x, y)| {
        !obstacles
            .iter()
            .any(|&(px, py)| px >= x - m && px <= x + w + m && py >= y - m && py <= y + h + m)
    })
}

/// Pixel samples along a polyline, at most `step` px apart.
fn densify(px: &[(i32, i32)], step: f64, out: &mut Vec<(i32, i32)>) {
    if let Some(&p) = px.first() {
        out.push(p);
    }
    for w in px.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (dx, dy) = ((b.0 - a.0) as f64, (b.1 - a.1) as f64);
        let n = ((dx.hypot(dy) / step).ceil() as i32).clamp(1, 10_000);
        for i in 1..=n {
            let t = i as f64 / n as f64;
            out.push((a.0 + (t * dx).round() as i32, a.1 + (t * dy).round() as i32));
        }
    }
}

/// Draws a legend sample for `s` with its left end at (x, y).
fn draw_sample<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &Series,
    color: RGBColor,
    (x, y): (i32, i32),
) -> Result<()> {
    let style = color.stroke_width(LINE_W);
    if s.markers {
        area.draw(&Circle::new(
            (x + SAMPLE_W / 2, y),
            MARKER_R,
            color.filled(),
        ))
        .map_err(err)?;
    } else if s.dashed {
        let (on, off) = (DASH.0 as i32, DASH.1 as i32);
        let mut a = 0;
        while a < SAMPLE_W {
            let b = (a + on).min(SAMPLE_W);
            area.draw(&PathElement::new(vec![(x + a, y), (x + b, y)], style))
                .map_err(err)?;
            a += on + off;
        }
    } else {
        area.draw(&PathElement::new(vec![(x, y), (x + SAMPLE_W, y)], style))
            .map_err(err)?;
    }
    Ok(())
}

/// Draws the legend entries in `cols` columns of width `col_w` from the
/// top-left (x, y) of the box, box included.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(&Series, RGBColor)],
    (x, y): (i32, i32),
    cols: usize,
    col_w: i32,
) -> Result<()> {
    let rows = entries.len().div_ceil(cols.max(1)) as i32;
    let (w, h) = (col_w * cols as i32, 2 * PAD + ROW_H * rows);
    area.draw(&Rectangle::new(
        [(x, y), (x + w, y + h)],
        WHITE.mix(0.9).filled(),
    ))
    .map_err(err)?;
    area.draw(&Rectangle::new(
        [(x, y), (x + w, y + h)],
        BLACK.mix(0.6).stroke_width(1),
    ))
    .map_err(err)?;
    let font = ("sans-serif", LEGEND_FONT)
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    for (i, (s, color)) in entries.iter().enumerate() {
        let (c, r) = ((i % cols.max(1)) as i32, (i / cols.max(1)) as i32);
        let ex = x + PAD + c * col_w;
        let ey = y + PAD + ROW_H * r + ROW_H / 2;
        draw_sample(area, s, *color, (ex, ey))?;
        area.draw(&Text::new(
            s.name.clone(),
            (ex + SAMPLE_W + SAMPLE_GAP, ey),
            font.clone(),
        ))
        .map_err(err)?;
    }
    Ok(())
}

// ---------------------------------------------------------------- chart ----

/// A series' points in plot coordinates (log10 y on a log axis), finite only.
fn plot_points(s: &[(f64, f64)], log_y: bool) -> Vec<(f64, f64)> {
    s.iter()
        .filter(|p| !log_y || p.1 > 0.0)
        .map(|&(x, y)| (x, if log_y { y.log10() } else { y }))
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect()
}

impl Chart {
    /// Renders the chart as SVG text.
    pub fn to_svg(&self) -> Result<String> {
        panels_to_svg(std::slice::from_ref(self))
    }

    fn color_of(&self, i: usize) -> RGBColor {
        COLORS[self.series[i].color.unwrap_or(i) % COLORS.len()]
    }

    /// Data bounds in plot coordinates, padded by 5 %.
    fn bounds(&self) -> Option<((f64, f64), (f64, f64))> {
        let pts = self
            .series
            .iter()
            .flat_map(|s| plot_points(&s.points, self.log_y))
            .chain(
                self.areas
                    .iter()
                    .flat_map(|a| plot_points(&a.outline, self.log_y)),
            );
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for p in pts {
            x0 = x0.min(p.0);
            x1 = x1.max(p.0);
            y0 = y0.min(p.1);
            y1 = y1.max(p.1);
        }
        if !x0.is_finite() {
            return None;
        }
        Some((pad(x0, x1), pad(y0, y1)))
    }

    /// Builds the axes and coordinate system on `area` (nothing is drawn).
    fn build<'a, DB: DrawingBackend>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
    ) -> Result<(ChartContext<'a, DB, Coord2>, Axis, Axis)> {
        let make = |(x0, x1): (f64, f64), (y0, y1): (f64, f64), (w, h): (u32, u32)| {
            let xa = Axis::linear(x0, x1, (w / 90).clamp(3, 10) as usize);
            let ya = if self.log_y {
                Axis::log(y0, y1, (h / 40).clamp(3, 12) as usize)
            } else {
                Axis::linear(y0, y1, (h / 50).clamp(3, 10) as usize)
            };
            (xa, ya)
        };
        let builder = |xa: &Axis, ya: &Axis| {
            // Room for the widest tick label and the rotated axis label.
            let widest = ya
                .labels
                .iter()
                .map(|l| text_width(l, TICK_FONT))
                .max()
                .unwrap_or(0);
            ChartBuilder::on(area)
                .x_label_area_size(45)
                .y_label_area_size((widest + 14 + 2 * DESC_FONT as i32).clamp(70, 150) as u32)
                .build_cartesian_2d(xa.clone(), ya.clone())
                .map_err(err)
        };
        let ((x0, x1), (y0, y1)) = self.bounds().unwrap_or(((0.0, 1.0), (0.0, 1.0)));
        let (xa, ya) = make((x0, x1), (y0, y1), area.dim_in_pixel());
        let chart = builder(&xa, &ya)?;
        let (w, h) = chart.plotting_area().dim_in_pixel();
        if !self.equal_aspect || self.log_y {
            let (xa, ya) = make((x0, x1), (y0, y1), (w, h));
            return Ok((builder(&xa, &ya)?, xa, ya));
        }
        // Same units per pixel on both axes: widen the tighter axis.
        let (w, h) = (w.max(1) as f64, h.max(1) as f64);
        let scale = ((x1 - x0) / w).max((y1 - y0) / h);
        let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        let xr = (cx - scale * w / 2.0, cx + scale * w / 2.0);
        let yr = (cy - scale * h / 2.0, cy + scale * h / 2.0);
        let (xa, ya) = make(xr, yr, (w as u32, h as u32));
        Ok((builder(&xa, &ya)?, xa, ya))
    }

    /// Pixels (relative to the plotting area) that the legend must not cover.
    fn obstacles<DB: DrawingBackend>(
        &self,
        chart: &ChartContext<'_, DB, Coord2>,
    ) -> Vec<(i32, i32)> {
        let base = chart.plotting_area().get_base_pixel();
        let to_px = |p: &(f64, f64)| {
            let q = chart.backend_coord(p);
            (q.0 - base.0, q.1 - base.1)
        };
        let mut out = Vec::new();
        for s in &self.series {
            let px: Vec<(i32, i32)> = plot_points(&s.points, self.log_y)
                .iter()
                .map(to_px)
                .collect();
            if s.markers {
                for &(x, y) in &px {
                    for (dx, dy) in [(0, 0), (-1, -1), (1, -1), (-1, 1), (1, 1)] {
                        out.push((x + dx * MARKER_R, y + dy * MARKER_R));
                    }
                }
            } else {
                densify(&px, 3.0, &mut out);
            }
        }
        for a in &self.areas {
            if let Some(c) = centroid(&a.outline) {
                let c = plot_points(&[c], self.log_y);
                if let Some(p) = c.first().map(to_px) {
                    let (w, h) = (text_width(&a.name, AREA_FONT), AREA_FONT as i32);
                    out.extend([
                        (p.0, p.1),
                        (p.0 + w, p.1),
                        (p.0, p.1 + h),
                        (p.0 + w, p.1 + h),
                    ]);
                }
            }
        }
        out
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let inner = root
            .margin(12, 12, 12, 12)
            .titled(&self.title, ("sans-serif", TITLE_FONT))
            .map_err(err)?;
        let entries: Vec<(&Series, RGBColor)> = self
            .series
            .iter()
            .enumerate()
            .filter(|(_, s)| !s.name.is_empty())
            .map(|(i, s)| (s, self.color_of(i)))
            .collect();
        let names: Vec<&str> = entries.iter().map(|(s, _)| s.name.as_str()).collect();
        let (box_w, box_h) = legend_box(&names);

        let (chart, xa, ya) = self.build(&inner)?;
        let plot_dim = chart.plotting_area().dim_in_pixel();
        let slot = if entries.is_empty() {
            None
        } else {
            pick_slot(
                (plot_dim.0 as i32, plot_dim.1 as i32),
                (box_w, box_h),
                &self.obstacles(&chart),
            )
        };
        if slot.is_some() || entries.is_empty() {
            let legend = chart.plotting_area().strip_coord_spec();
            self.render(chart, &xa, &ya)?;
            if let Some((x, y)) = slot {
                draw_legend(&legend, &entries, (x, y), 1, box_w)?;
            }
            return Ok(());
        }
        drop(chart);
        // A band below the chart, the entries in as many columns as fit.
        let (w, h) = inner.dim_in_pixel();
        let col_w = box_w - 2 * PAD + 12;
        let avail = w as i32 - 2 * PAD;
        let cols = ((avail / col_w.max(1)).max(1) as usize).min(entries.len());
        let rows = entries.len().div_ceil(cols) as i32;
        let band_h = 2 * PAD + ROW_H * rows + 8;
        let (top, band) = inner.split_vertically((h as i32 - band_h).max(h as i32 / 2));
        let (chart, xa, ya) = self.build(&top)?;
        // Centred under the plotting area.
        let plot_x = chart.plotting_area().get_base_pixel().0 - band.get_base_pixel().0;
        let plot_w = chart.plotting_area().dim_in_pixel().0 as i32;
        self.render(chart, &xa, &ya)?;
        let bw = col_w * cols as i32;
        let x = (plot_x + (plot_w - bw) / 2).clamp(0, (w as i32 - bw).max(0));
        draw_legend(&band, &entries, (x, 6), cols, col_w)?;
        Ok(())
    }

    /// Mesh, areas and series.
    fn render<DB: DrawingBackend>(
        &self,
        mut chart: ChartContext<'_, DB, Coord2>,
        xa: &Axis,
        ya: &Axis,
    ) -> Result<()> {
        let xf = |v: &f64| xa.label_of(*v);
        let yf = |v: &f64| ya.label_of(*v);
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .x_label_formatter(&xf)
            .y_label_formatter(&yf)
            .label_style(("sans-serif", TICK_FONT))
            .axis_desc_style(("sans-serif", DESC_FONT))
            .light_line_style(BLACK.mix(0.06))
            .draw()
            .map_err(err)?;
        for a in &self.areas {
            let g = (255.0 * a.shade.clamp(0.0, 1.0)) as u8;
            let fill = RGBColor(g, g, (g as u16 * 9 / 10) as u8).mix(0.6).filled();
            chart
                .draw_series(std::iter::once(Polygon::new(
                    plot_points(&a.outline, self.log_y),
                    fill,
                )))
                .map_err(err)?;
            if let Some(c) = centroid(&a.outline) {
                if let Some(&p) = plot_points(&[c], self.log_y).first() {
                    chart
                        .draw_series(std::iter::once(Text::new(
                            a.name.clone(),
                            p,
                            ("sans-serif", AREA_FONT),
                        )))
                        .map_err(err)?;
                }
            }
        }
        for (i, s) in self.series.iter().enumerate() {
            let color = self.color_of(i);
            let pts = plot_points(&s.points, self.log_y);
            let style = color.stroke_width(LINE_W);
            if s.markers {
                chart.draw_series(
                    pts.iter()
                        .map(|&p| Circle::new(p, MARKER_R, color.filled())),
                )
            } else if s.dashed {
                chart.draw_series(DashedLineSeries::new(pts, DASH.0, DASH.1, style))
            } else {
                chart.draw_series(LineSeries::new(pts, style))
            }
            .map_err(err)?;
        }
        Ok(())
    }
}

/// Mean of the outline's vertices.
fn centroid(outline: &[(f64, f64)]) -> Option<(f64, f64)> {
    if outline.is_empty() {
        return None;
    }
    let n = outline.len() as f64;
    Some(
        outline
            .iter()
            .fold((0.0, 0.0), |s, p| (s.0 + p.0 / n, s.1 + p.1 / n)),
    )
}

/// Renders charts side by side in one SVG.
pub fn panels_to_svg(charts: &[Chart]) -> Result<String> {
    let mut svg = String::new();
    {
        let n = charts.len().max(1) as u32;
        let root =
            SVGBackend::with_string(&mut svg, (if n == 1 { SIZE.0 } else { 600 * n }, SIZE.1))
                .into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let areas = root.split_evenly((1, n as usize));
        for (chart, area) in charts.iter().zip(areas.iter()) {
            chart.draw(area)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integer_ticks_have_no_decimals() {
        assert_eq!(tick_label(50.0), "50");
        assert_eq!(tick_label(0.0), "0");
        assert_eq!(tick_label(-0.0), "0");
        assert_eq!(tick_label(-350.0), "-350");
        assert_eq!(tick_label(2.0000000000000004), "2");
    }

    #[test]
    fn fractional_ticks_keep_only_the_decimals_they_need() {
        assert_eq!(tick_label(0.25), "0.25");
        assert_eq!(tick_label(0.5), "0.5");
        assert_eq!(tick_label(0.1 + 0.2), "0.3");
        assert_eq!(tick_label(-0.35), "-0.35");
        assert_eq!(format_tick(2.5e-7, true), "2.5e-7");
    }

    #[test]
    fn axis_ticks_are_round_numbers() {
        let a = Axis::linear(-17.5, 367.5, 8);
        assert_eq!(
            a.labels,
            ["0", "50", "100", "150", "200", "250", "300", "350"]
        );
        let a = Axis::linear(-0.39, 0.01, 8);
        assert_eq!(
            a.labels,
            ["-0.35", "-0.3", "-0.25", "-0.2", "-0.15", "-0.1", "-0.05", "0"]
        );
        let a = Axis::linear(0.0, 2e-6, 4);
        assert_eq!(a.labels, ["0", "5e-7", "1e-6", "1.5e-6", "2e-6"]);
    }

    #[test]
    fn a_single_value_gets_round_ticks() {
        let (lo, hi) = pad(8.000287413, 8.000287413);
        let a = Axis::linear(lo, hi, 5);
        assert_eq!(a.labels, ["7.8", "8", "8.2", "8.4"]);
        assert_eq!(pad(0.0, 0.0), (-0.5, 0.5));
    }

    #[test]
    fn log_axis_ticks_at_decades() {
        let a = Axis::log(-6.2, 2.1, 12);
        assert_eq!(a.ticks.len(), 9);
        assert_eq!(a.labels[0], "10⁻⁶");
        assert_eq!(a.labels[8], "10²");
        let a = Axis::log(-2.5, 1.5, 12);
        assert_eq!(a.labels, ["0.01", "0.1", "1", "10"]);
        // Less than two decades: 1, 2, 5 × 10ⁿ.
        let a = Axis::log(0.3f64.log10(), 4f64.log10(), 12);
        assert_eq!(a.labels, ["0.5", "1", "2"]);
    }

    #[test]
    fn legend_avoids_data() {
        // A line from the lower left to the upper right of a 400×300 area:
        // the upper-right corner is taken, the upper left is free.
        let mut px = Vec::new();
        densify(&[(0, 300), (400, 0)], 3.0, &mut px);
        assert_eq!(pick_slot((400, 300), (100, 60), &px), Some((INSET, INSET)));
        // A full grid of data: no slot.
        let grid: Vec<_> = (0..40)
            .flat_map(|i| (0..30).map(move |j| (i * 10, j * 10)))
            .collect();
        assert_eq!(pick_slot((400, 300), (100, 60), &grid), None);
        // Too large a legend: no slot.
        assert_eq!(pick_slot((400, 300), (390, 60), &[]), None);
    }

    #[test]
    fn legend_samples_are_drawn_like_their_series() {
        let chart = Chart {
            title: "t".into(),
            series: vec![
                Series::new("solid", vec![(0.0, 0.0), (1.0, 1.0)]),
                Series::new("dashed", vec![(0.0, 1.0), (1.0, 0.0)]).dashed(),
                Series::new("points", vec![(0.5, 0.5)]).markers(),
                Series::new("", vec![(0.0, 0.5), (1.0, 0.5)]),
            ],
            ..Default::default()
        };
        let svg = chart.to_svg().unwrap();
        for name in ["solid", "dashed", "points"] {
            assert!(svg.contains(name), "{name}");
        }
        // 1 data circle + 1 legend circle.
        assert_eq!(svg.matches("<circle").count(), 2);
    }
}
