//! SVG line charts (plotters) for reports.

use crate::Result;

/// A plotters failure as the library's error.
macro_rules! anyhow {
    ($($t:tt)*) => {
        crate::Error::Plot(format!($($t)*))
    };
}
use plotters::prelude::*;

/// A named line.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// (x, y) points; non-finite points are skipped.
    pub points: Vec<(f64, f64)>,
    /// Dashed instead of solid.
    pub dashed: bool,
    /// Colour index into the palette; default the series' position.
    pub color: Option<usize>,
}

impl Series {
    /// A solid line.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            name: name.into(),
            points,
            dashed: false,
            color: None,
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

fn bounds(chart: &Chart) -> Option<((f64, f64), (f64, f64))> {
    let pts = chart
        .series
        .iter()
        .flat_map(|s| s.points.iter())
        .chain(chart.areas.iter().flat_map(|a| a.outline.iter()))
        .filter(|p| p.0.is_finite() && p.1.is_finite());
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
    let pad = |a: f64, b: f64| {
        let span = (b - a).abs().max(1e-9 * a.abs().max(1.0)).max(1e-12);
        (a - 0.05 * span, b + 0.05 * span)
    };
    Some((pad(x0, x1), pad(y0, y1)))
}

impl Chart {
    /// Renders the chart as SVG text.
    pub fn to_svg(&self) -> Result<String> {
        panels_to_svg(std::slice::from_ref(self))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let size = root.dim_in_pixel();
        {
            let ((mut x0, mut x1), (mut y0, mut y1)) =
                bounds(self).unwrap_or(((0.0, 1.0), (0.0, 1.0)));
            if self.equal_aspect {
                // Plot area is roughly (SIZE − label areas); widen the tighter axis.
                let (w, h) = (
                    (size.0.saturating_sub(100)).max(1) as f64,
                    (size.1.saturating_sub(100)).max(1) as f64,
                );
                let scale = ((x1 - x0) / w).max((y1 - y0) / h);
                let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
                (x0, x1) = (cx - scale * w / 2.0, cx + scale * w / 2.0);
                (y0, y1) = (cy - scale * h / 2.0, cy + scale * h / 2.0);
            }
            let mut chart = ChartBuilder::on(root)
                .caption(&self.title, ("sans-serif", 20))
                .margin(12)
                .x_label_area_size(45)
                .y_label_area_size(70)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| anyhow!("{e}"))?;
            chart
                .configure_mesh()
                .x_desc(&self.x_label)
                .y_desc(&self.y_label)
                .light_line_style(WHITE.mix(0.0))
                .draw()
                .map_err(|e| anyhow!("{e}"))?;
            for a in &self.areas {
                let g = (255.0 * a.shade.clamp(0.0, 1.0)) as u8;
                let fill = RGBColor(g, g, (g as u16 * 9 / 10) as u8).mix(0.6).filled();
                chart
                    .draw_series(std::iter::once(Polygon::new(a.outline.clone(), fill)))
                    .map_err(|e| anyhow!("{e}"))?;
                if let Some(&(cx, cy)) = a.outline.first() {
                    let n = a.outline.len() as f64;
                    let (mx, my) = a
                        .outline
                        .iter()
                        .fold((0.0, 0.0), |s, p| (s.0 + p.0 / n, s.1 + p.1 / n));
                    let _ = (cx, cy);
                    chart
                        .draw_series(std::iter::once(Text::new(
                            a.name.clone(),
                            (mx, my),
                            ("sans-serif", 13),
                        )))
                        .map_err(|e| anyhow!("{e}"))?;
                }
            }
            for (i, s) in self.series.iter().enumerate() {
                let color = COLORS[s.color.unwrap_or(i) % COLORS.len()];
                let pts: Vec<(f64, f64)> = s
                    .points
                    .iter()
                    .copied()
                    .filter(|p| p.0.is_finite() && p.1.is_finite())
                    .collect();
                let style = color.stroke_width(2);
                let drawn = if s.dashed {
                    chart.draw_series(DashedLineSeries::new(pts, 6, 4, style))
                } else {
                    chart.draw_series(LineSeries::new(pts, style))
                }
                .map_err(|e| anyhow!("{e}"))?;
                drawn.label(&s.name).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            }
            if !self.series.is_empty() {
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .position(SeriesLabelPosition::UpperRight)
                    .draw()
                    .map_err(|e| anyhow!("{e}"))?;
            }
        }
        Ok(())
    }
}

/// Renders charts side by side in one SVG.
pub fn panels_to_svg(charts: &[Chart]) -> Result<String> {
    let mut svg = String::new();
    {
        let n = charts.len().max(1) as u32;
        let root =
            SVGBackend::with_string(&mut svg, (if n == 1 { SIZE.0 } else { 600 * n }, SIZE.1))
                .into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
        let areas = root.split_evenly((1, n as usize));
        for (chart, area) in charts.iter().zip(areas.iter()) {
            chart.draw(area)?;
        }
        root.present().map_err(|e| anyhow!("{e}"))?;
    }
    Ok(svg)
}
