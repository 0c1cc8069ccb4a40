//! SVG line plots with `plotters` (SVG backend only, no system fonts needed).

use plotters::prelude::*;
use std::path::Path;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A solid line (a joint's curve).
    Line,
    /// A dashed line (a limit or a tolerance).
    Dashed,
    /// A filled circle at each point (samples where a limit is exceeded).
    Marks,
}

/// A series of a panel: `(t, y)` points; non-finite values break a line.
pub struct Series {
    /// Legend text (empty: no legend entry).
    pub name: String,
    /// Palette index (the joint).
    pub color: usize,
    /// Drawn lighter and thinner (the second branch).
    pub light: bool,
    /// Line, dashed line or marks.
    pub kind: Kind,
    /// The points.
    pub points: Vec<(f64, f64)>,
}

impl Series {
    /// A solid line.
    pub fn line(name: String, color: usize, light: bool, points: Vec<(f64, f64)>) -> Series {
        Series {
            name,
            color,
            light,
            kind: Kind::Line,
            points,
        }
    }
}

/// One panel: a y axis and its series.
pub struct Panel {
    /// The y axis description.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
    /// The legend in the lower left corner instead of the upper right.
    pub legend_lower_left: bool,
}

/// Values drawn: finite and below 1e15 in magnitude (beyond, the axis arithmetic of the
/// plot would overflow; such samples leave a gap like non-finite ones).
fn plottable(v: f64) -> bool {
    v.is_finite() && v.abs() <= 1e15
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| plottable(*v)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    let pad = if span > 1e-12 * hi.abs().max(lo.abs()).max(1e-300) {
        0.05 * span
    } else {
        0.5 * hi.abs().max(1e-3)
    };
    (lo - pad, hi + pad)
}

/// Joint colours (the first three are those of the 3C plots); [`LIMIT_COLOR`] beyond.
const PALETTE: [RGBColor; 6] = [
    RGBColor(200, 30, 30),
    RGBColor(30, 90, 200),
    RGBColor(20, 150, 60),
    RGBColor(150, 60, 190),
    RGBColor(230, 140, 0),
    RGBColor(0, 160, 170),
];

/// The palette index of black: tolerances and lines shared by every joint.
pub const BLACK_INDEX: usize = usize::MAX;

fn colour(index: usize) -> RGBColor {
    if index == BLACK_INDEX {
        RGBColor(0, 0, 0)
    } else {
        PALETTE[index % PALETTE.len()]
    }
}

/// Draws `panels` stacked vertically into SVG text (written atomically by the caller).
pub fn plot(path: &Path, title: &str, panels: &[Panel]) -> Result<String, String> {
    let mut svg = String::new();
    draw(&mut svg, path, title, panels)?;
    Ok(svg)
}

fn draw(svg: &mut String, path: &Path, title: &str, panels: &[Panel]) -> Result<(), String> {
    let e = |e: &dyn std::fmt::Display| format!("cannot draw {}: {e}", path.display());
    let root =
        SVGBackend::with_string(svg, (1000, 420 * panels.len().max(1) as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    // A long title gets a smaller font so that it fits the 1000 pixels.
    let size = (1780.0 / title.chars().count().max(1) as f64).clamp(11.0, 22.0);
    let root = root
        .titled(title, ("sans-serif", size))
        .map_err(|x| e(&x))?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    for (area, panel) in areas.iter().zip(panels) {
        let (x0, x1) = range(
            panel
                .series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p.0)),
        );
        let (y0, y1) = range(
            panel
                .series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p.1)),
        );
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .y_desc(panel.y_label.as_str())
            .draw()
            .map_err(|x| e(&x))?;
        for s in &panel.series {
            let base = colour(s.color);
            let style = if s.light {
                ShapeStyle::from(base.mix(0.45)).stroke_width(1)
            } else {
                ShapeStyle::from(base).stroke_width(2)
            };
            if s.kind == Kind::Marks {
                let marks: Vec<(f64, f64)> = s
                    .points
                    .iter()
                    .copied()
                    .filter(|(x, y)| plottable(*x) && plottable(*y))
                    .collect();
                if marks.is_empty() {
                    continue;
                }
                let filled = ShapeStyle::from(base).filled();
                chart
                    .draw_series(marks.into_iter().map(|p| Circle::new(p, 4, filled)))
                    .map_err(|x| e(&x))?
                    .label(s.name.as_str())
                    .legend(move |(x, y)| Circle::new((x + 10, y), 4, filled));
                continue;
            }
            // Split at values not drawn so an invalid sample leaves a gap.
            let mut segments: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
            for &(x, y) in &s.points {
                if plottable(x) && plottable(y) {
                    if let Some(last) = segments.last_mut() {
                        last.push((x, y));
                    }
                } else if segments.last().is_some_and(|l| !l.is_empty()) {
                    segments.push(Vec::new());
                }
            }
            // A series without a name (the second line of a pair) gets no legend entry.
            let mut labelled = s.name.is_empty();
            for seg in segments.into_iter().filter(|s| !s.is_empty()) {
                let drawn = if s.kind == Kind::Dashed {
                    chart.draw_series(DashedLineSeries::new(seg, 8, 5, style))
                } else {
                    chart.draw_series(LineSeries::new(seg, style))
                }
                .map_err(|x| e(&x))?;
                if !labelled {
                    drawn
                        .label(s.name.as_str())
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
                    labelled = true;
                }
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .position(if panel.legend_lower_left {
                SeriesLabelPosition::LowerLeft
            } else {
                SeriesLabelPosition::UpperRight
            })
            .draw()
            .map_err(|x| e(&x))?;
    }
    root.present().map_err(|x| e(&x))?;
    Ok(())
}
