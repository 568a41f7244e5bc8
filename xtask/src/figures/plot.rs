//! A plain SVG line plot of one table: first column on x, every other column a y series.
//!
//! plotters is built with `default-features = false` and only `svg_backend`, `line_series` and
//! `point_series`. Without its `ttf`/`ab_glyph` features it uses a naive text-size estimate
//! and writes text as SVG `<text>` elements, so no font is loaded and the plots render on a
//! fresh machine. The plots are a convenience for looking at the data; the CSV files are the
//! contract, and `--check` does not compare SVGs.

use std::path::Path;

use plotters::prelude::*;

use super::manifest::ColumnEntry;
use crate::XtaskError;

/// Tables with at most this many rows also get a marker per point.
const MARKER_MAX_ROWS: usize = 30;

/// Renders `rows` (columns as in `columns`, at least one) to an SVG file at `path`.
///
/// # Errors
/// [`XtaskError::Plot`] if plotters fails (for example, the file cannot be written).
pub(crate) fn render<R: AsRef<[f64]>>(
    path: &Path,
    title: &str,
    columns: &[ColumnEntry],
    rows: &[R],
) -> Result<(), XtaskError> {
    draw(path, title, columns, rows).map_err(|message| XtaskError::Plot {
        path: path.to_path_buf(),
        message,
    })
}

fn draw<R: AsRef<[f64]>>(
    path: &Path,
    title: &str,
    columns: &[ColumnEntry],
    rows: &[R],
) -> Result<(), String> {
    let Some((x_col, y_cols)) = columns.split_first() else {
        return Err("no columns".to_owned());
    };
    let xs = rows.iter().map(|r| r.as_ref()[0]);
    let ys = rows.iter().flat_map(|r| r.as_ref()[1..].iter().copied());
    let x_range = padded_range(xs, 0.0);
    let y_range = padded_range(ys, 0.05);

    // One unit for all y series: put it on the axis; otherwise give each series its unit.
    let shared_unit = y_cols
        .first()
        .map(|c| c.unit.as_str())
        .filter(|u| y_cols.iter().all(|c| c.unit == *u));
    let y_desc = match (shared_unit, y_cols) {
        (Some(unit), [only]) => format!("{} [{unit}]", only.name),
        (Some(unit), _) => format!("[{unit}]"),
        (None, _) => "value".to_owned(),
    };

    let root = SVGBackend::new(path, (720, 450)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(72)
        .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(format!("{} [{}]", x_col.name, x_col.unit))
        .y_desc(y_desc)
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(|e| e.to_string())?;

    for (k, column) in y_cols.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        let points: Vec<(f64, f64)> = rows
            .iter()
            .map(|r| (r.as_ref()[0], r.as_ref()[k + 1]))
            .collect();
        let label = match shared_unit {
            Some(_) => column.name.clone(),
            None => format!("{} [{}]", column.name, column.unit),
        };
        chart
            .draw_series(LineSeries::new(
                points.iter().copied(),
                color.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label(label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        if rows.len() <= MARKER_MAX_ROWS {
            chart
                .draw_series(points.iter().map(|&p| Circle::new(p, 3, color.filled())))
                .map_err(|e| e.to_string())?;
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

/// `[min, max]` of `values`, widened by `pad` of its span; a degenerate span becomes ±1 or ±5 %.
fn padded_range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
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
    (lo - pad * span, hi + pad * span)
}
