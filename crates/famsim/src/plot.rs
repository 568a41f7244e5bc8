//! Minimal SVG plots of a run's main traces (lines) or of measured points and residuals (dots):
//! one stacked panel per signal against a shared x axis, each labelled with the signal's name
//! and unit. plotters' SVG backend without font
//! features writes text as SVG `<text>` in a generic sans-serif family, so no font file is
//! needed, and renders into a string, so nothing is written before the run has succeeded.

use plotters::prelude::*;

use crate::output::Column;

/// Height of one panel \[px\].
const PANEL_PX: u32 = 220;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mark {
    /// A line through the rows in order (a trace over time or strain).
    Line,
    /// A dot per row (residuals, measured points in no particular order).
    Dot,
}

/// An SVG of `ys` (indices into `columns`) against column `x` of `rows`, one panel each,
/// drawn as lines.
///
/// # Errors
/// The message of plotters if drawing fails.
pub(crate) fn traces(
    title: &str,
    columns: &[Column],
    x: usize,
    ys: &[usize],
    rows: &[Vec<f64>],
) -> Result<String, String> {
    panels(title, columns, x, ys, rows, Mark::Line)
}

/// As [`traces`], with a dot per row instead of a line (a residual plot).
///
/// # Errors
/// The message of plotters if drawing fails.
pub(crate) fn scatter(
    title: &str,
    columns: &[Column],
    x: usize,
    ys: &[usize],
    rows: &[Vec<f64>],
) -> Result<String, String> {
    panels(title, columns, x, ys, rows, Mark::Dot)
}

fn panels(
    title: &str,
    columns: &[Column],
    x: usize,
    ys: &[usize],
    rows: &[Vec<f64>],
    mark: Mark,
) -> Result<String, String> {
    let mut svg = String::new();
    {
        let height = 40 + PANEL_PX * ys.len().max(1) as u32;
        let root = SVGBackend::with_string(&mut svg, (800, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let root = root
            .titled(title, ("sans-serif", 16))
            .map_err(|e| e.to_string())?;
        let panels = root.split_evenly((ys.len().max(1), 1));
        let x_range = range(rows.iter().map(|r| r[x]));
        for (k, (&y, area)) in ys.iter().zip(&panels).enumerate() {
            let y_range = range(rows.iter().map(|r| r[y]));
            let mut chart = ChartBuilder::on(area)
                .margin(8)
                .x_label_area_size(36)
                .y_label_area_size(80)
                .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .x_desc(columns[x].header().replace('[', " ["))
                .y_desc(columns[y].header().replace('[', " ["))
                .label_style(("sans-serif", 11))
                .draw()
                .map_err(|e| e.to_string())?;
            let colour = Palette99::pick(k).to_rgba();
            // Non-finite points (an undefined value) are left out, not drawn.
            let points = rows
                .iter()
                .map(|r| (r[x], r[y]))
                .filter(|(a, b)| a.is_finite() && b.is_finite());
            match mark {
                Mark::Line => chart
                    .draw_series(LineSeries::new(points, colour.stroke_width(2)))
                    .map(|_| ()),
                Mark::Dot => chart
                    .draw_series(points.map(|p| Circle::new(p, 2, colour.filled())))
                    .map(|_| ()),
            }
            .map_err(|e| e.to_string())?;
        }
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

/// `[min, max]` of `values`, widened 5 %; a flat or empty series gets a unit span.
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    if span <= f64::EPSILON * lo.abs().max(hi.abs()) {
        let half = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        return (lo - half, hi + half);
    }
    (lo - 0.05 * span, hi + 0.05 * span)
}
