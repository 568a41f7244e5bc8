//! SVG line plots of one table: first column on x, the other columns as named curves, one
//! panel per unit.
//!
//! # Layout
//!
//! The y columns are grouped by unit in column order: each group is one panel, stacked
//! vertically and labelled `(a)`, `(b)`, ... the way the dissertation lays out a figure with
//! panels (for example `(a)` efficiency `[-]` and `(b)` velocity `[m/s]` against one time axis).
//! A table whose y columns share one unit is a single panel without a letter. Each panel's
//! y axis and title name the shared quantity of its curves in words (the longest common
//! `_`-separated prefix, for example `pressure` for `pressure_pvr` and `pressure_semu`; without
//! one, the curves' distinct first words, `efficiency, tracked`) and the unit; the x axis the
//! first column's name in words and unit. A legend to the right of each panel names every
//! curve for a reader (module `reader`: `efficiency_1kg` is "1 kg"), with its colour and line,
//! outside the plot area so it never hides data. An undefined value (NaN) is a gap in its
//! curve, and status columns (`*_status`) are not drawn. Tick labels use a compact form
//! (`4.5e5`, `0.012`).
//!
//! # Text and fonts
//!
//! plotters is built with `default-features = false` and only `svg_backend`, `line_series` and
//! `point_series`. Without its `ttf`/`ab_glyph` features it uses a naive text-size estimate
//! and writes text as SVG `<text font-family="sans-serif">` elements: no font file is loaded
//! at render time, the viewer picks its own sans-serif, so the plots render on a fresh
//! machine. The plots are a convenience for looking at the data; the CSV files are the
//! contract, and `--check` does not compare SVGs.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::manifest::ColumnEntry;
use super::reader;
use super::status::is_status;
use crate::XtaskError;

/// Tables with at most this many rows also get a marker per point.
const MARKER_MAX_ROWS: usize = 30;
/// Width of the whole plot \[px\].
const WIDTH_PX: u32 = 960;
/// Height of one panel \[px\].
const PANEL_HEIGHT_PX: u32 = 330;
/// Height of the title band \[px\].
const TITLE_HEIGHT_PX: u32 = 34;
/// Width of the legend column right of each panel \[px\].
const LEGEND_WIDTH_PX: u32 = 280;
/// Vertical spacing of legend entries \[px\].
const LEGEND_LINE_PX: i32 = 17;

/// One panel: the y columns (indices into the table's columns) that share a unit.
#[derive(Debug, Clone, PartialEq)]
struct Panel<'a> {
    unit: &'a str,
    columns: Vec<usize>,
}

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

/// The y columns (1..) grouped by unit, groups in order of first appearance.
fn panels(columns: &[ColumnEntry]) -> Vec<Panel<'_>> {
    let mut panels: Vec<Panel<'_>> = Vec::new();
    for (j, column) in columns.iter().enumerate().skip(1) {
        // A status code says why a value is undefined; it is data, not a curve.
        if is_status(&column.name) {
            continue;
        }
        match panels.iter_mut().find(|p| p.unit == column.unit) {
            Some(panel) => panel.columns.push(j),
            None => panels.push(Panel {
                unit: &column.unit,
                columns: vec![j],
            }),
        }
    }
    panels
}

/// The longest common `_`-separated prefix of `names` (`pressure` for `pressure_pvr` and
/// `pressure_semu`); the whole name for one name; empty if they share no first word.
fn common_stem(names: &[&str]) -> String {
    let Some((first, rest)) = names.split_first() else {
        return String::new();
    };
    let mut stem: Vec<&str> = first.split('_').collect();
    for name in rest {
        let words: Vec<&str> = name.split('_').collect();
        let shared = stem.iter().zip(&words).take_while(|(a, b)| a == b).count();
        stem.truncate(shared);
    }
    stem.join("_")
}

/// The common stem of a panel's column names ([`common_stem`]).
fn panel_stem(columns: &[ColumnEntry], panel: &Panel<'_>) -> String {
    let names: Vec<&str> = panel
        .columns
        .iter()
        .map(|&j| columns[j].name.as_str())
        .collect();
    common_stem(&names)
}

/// The y-axis label of a panel: its quantity in words and `[unit]`; without a common stem,
/// the distinct first words of its columns (`efficiency, tracked [-]`).
fn axis_label(columns: &[ColumnEntry], panel: &Panel<'_>) -> String {
    let stem = panel_stem(columns, panel);
    let what = if stem.is_empty() {
        let mut firsts: Vec<&str> = Vec::new();
        for &j in &panel.columns {
            let first = columns[j].name.split('_').next().unwrap_or("");
            if !firsts.contains(&first) {
                firsts.push(first);
            }
        }
        firsts.join(", ")
    } else {
        reader::quantity_of(&stem)
    };
    format!("{what} [{}]", panel.unit)
}

/// A compact tick label: plain decimals between 1e-3 and 1e4, else `m.mmme±x` trimmed.
pub(crate) fn tick_label(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        return "0".to_owned();
    }
    if (1e-3..1e4).contains(&a) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        return s.to_owned();
    }
    let s = format!("{v:.3e}");
    match s.split_once('e') {
        Some((mantissa, exponent)) => {
            let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
            format!("{mantissa}e{exponent}")
        }
        None => s,
    }
}

fn draw<R: AsRef<[f64]>>(
    path: &Path,
    title: &str,
    columns: &[ColumnEntry],
    rows: &[R],
) -> Result<(), String> {
    let Some(x_col) = columns.first() else {
        return Err("no columns".to_owned());
    };
    let panels = panels(columns);
    let n_panels = panels.len().max(1) as u32;
    let height = TITLE_HEIGHT_PX + n_panels * PANEL_HEIGHT_PX;
    let root = SVGBackend::new(path, (WIDTH_PX, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root
        .titled(title, ("sans-serif", 18))
        .map_err(|e| e.to_string())?;
    let x_range = padded_range(rows.iter().map(|r| r.as_ref()[0]), 0.0);
    let x_desc = format!("{} [{}]", reader::words(&x_col.name), x_col.unit);

    if panels.is_empty() {
        // A one-column table: its values along x, as points on a zero line.
        let chart_area = root.margin(8, 8, 8, 8);
        let mut chart = ChartBuilder::on(&chart_area)
            .x_label_area_size(44)
            .y_label_area_size(72)
            .build_cartesian_2d(x_range.0..x_range.1, -1.0..1.0)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .x_label_formatter(&|v| tick_label(*v))
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(
                rows.iter()
                    .map(|r| Circle::new((r.as_ref()[0], 0.0), 3, BLACK.filled())),
            )
            .map_err(|e| e.to_string())?;
        return root.present().map_err(|e| e.to_string());
    }

    let areas = root.split_evenly((panels.len(), 1));
    let mut colour_index = 0;
    for (k, (panel, area)) in panels.iter().zip(&areas).enumerate() {
        let letter = if panels.len() > 1 {
            // 26 panels is far more than any table has; wrap rather than fail.
            let c = char::from(b'a' + (k % 26) as u8);
            format!("({c}) ")
        } else {
            String::new()
        };
        let (plot_area, legend_area) = area.split_horizontally(WIDTH_PX - LEGEND_WIDTH_PX);
        let y_label = axis_label(columns, panel);
        let stem = panel_stem(columns, panel);
        let ys = rows
            .iter()
            .flat_map(|r| panel.columns.iter().map(move |&j| r.as_ref()[j]));
        let y_range = padded_range(ys, 0.05);
        let mut chart = ChartBuilder::on(&plot_area)
            .caption(format!("{letter}{y_label}"), ("sans-serif", 14))
            .margin(8)
            .x_label_area_size(44)
            .y_label_area_size(80)
            .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(x_desc.as_str())
            .y_desc(y_label)
            .x_label_formatter(&|v| tick_label(*v))
            .y_label_formatter(&|v| tick_label(*v))
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(|e| e.to_string())?;
        let mut legend = Vec::new();
        for &j in &panel.columns {
            let color = Palette99::pick(colour_index).to_rgba();
            colour_index += 1;
            let points: Vec<(f64, f64)> = rows
                .iter()
                .map(|r| (r.as_ref()[0], r.as_ref()[j]))
                .collect();
            // An undefined value (NaN) is a gap: the line stops there, with no marker.
            for run in points.split(|p| !p.1.is_finite()) {
                chart
                    .draw_series(LineSeries::new(run.iter().copied(), color.stroke_width(2)))
                    .map_err(|e| e.to_string())?;
            }
            if rows.len() <= MARKER_MAX_ROWS {
                chart
                    .draw_series(
                        points
                            .iter()
                            .filter(|p| p.1.is_finite())
                            .map(|&p| Circle::new(p, 3, color.filled())),
                    )
                    .map_err(|e| e.to_string())?;
            }
            legend.push((reader::series(&columns[j].name, &stem), color));
        }
        draw_legend(&legend_area, &legend)?;
    }
    root.present().map_err(|e| e.to_string())
}

/// The legend column: one line sample and name per curve, top-aligned beside the panel.
fn draw_legend(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    entries: &[(String, RGBAColor)],
) -> Result<(), String> {
    let top = 30;
    for (i, (name, color)) in entries.iter().enumerate() {
        let y = top + i as i32 * LEGEND_LINE_PX;
        area.draw(&PathElement::new(
            vec![(6, y), (30, y)],
            color.stroke_width(2),
        ))
        .map_err(|e| e.to_string())?;
        area.draw(&Text::new(
            name.clone(),
            (36, y - 6),
            ("sans-serif", 12).into_font(),
        ))
        .map_err(|e| e.to_string())?;
    }
    Ok(())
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

#[cfg(test)]
mod tests {
    use super::*;

    fn col(name: &str, unit: &str) -> ColumnEntry {
        ColumnEntry {
            name: name.to_owned(),
            unit: unit.to_owned(),
        }
    }

    #[test]
    fn columns_are_grouped_into_one_panel_per_unit_in_order() {
        let columns = [
            col("displacement", "m"),
            col("pressure_pvr", "Pa"),
            col("volume_pvr", "m^3"),
            col("pressure_semu", "Pa"),
            col("volume_semu", "m^3"),
        ];
        let panels = panels(&columns);
        assert_eq!(
            panels,
            vec![
                Panel {
                    unit: "Pa",
                    columns: vec![1, 3]
                },
                Panel {
                    unit: "m^3",
                    columns: vec![2, 4]
                }
            ]
        );
        assert_eq!(axis_label(&columns, &panels[0]), "pressure [Pa]");
        assert_eq!(axis_label(&columns, &panels[1]), "volume [m^3]");
    }

    #[test]
    fn stems_and_tick_labels() {
        assert_eq!(
            common_stem(&["efficiency_ideal", "efficiency_non_ideal"]),
            "efficiency"
        );
        assert_eq!(common_stem(&["current"]), "current");
        assert_eq!(common_stem(&["a_b", "c_b"]), "");
        assert_eq!(tick_label(450_000.0), "4.5e5");
        assert_eq!(tick_label(0.012), "0.012");
        assert_eq!(tick_label(-2.5), "-2.5");
        assert_eq!(tick_label(1.25e-6), "1.25e-6");
        assert_eq!(tick_label(0.0), "0");
    }

    #[test]
    fn a_two_panel_svg_has_letters_axis_labels_with_units_and_a_legend() {
        let dir = crate::figures::test_dir("plot-panels");
        let path = dir.join("t.svg");
        let columns = [
            col("time", "s"),
            col("efficiency", "-"),
            col("velocity_body", "m/s"),
            col("velocity_foot", "m/s"),
            col("velocity_foot_status", "m/s"),
        ];
        let rows: Vec<[f64; 5]> = (0..50)
            .map(|i| {
                let t = f64::from(i) * 0.1;
                let foot = if i == 20 { f64::NAN } else { t.cos() };
                [t, 0.5, t.sin(), foot, 0.0]
            })
            .collect();
        render(&path, "fig99 t", &columns, &rows).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        for text in [
            "(a) efficiency [-]",
            "(b) velocity [m/s]",
            "time [s]",
            "\nbody\n",
            "\nfoot\n",
        ] {
            assert!(svg.contains(text), "{text} missing");
        }
        // The status column is not a curve, and the NaN splits the foot curve in two: one
        // polyline more than the same table without the gap.
        assert!(!svg.contains("status"));
        assert!(!svg.contains("NaN"));
        let whole: Vec<[f64; 5]> = rows
            .iter()
            .map(|r| [r[0], r[1], r[2], r[0].cos(), r[4]])
            .collect();
        let path_whole = dir.join("whole.svg");
        render(&path_whole, "fig99 t", &columns, &whole).unwrap();
        let svg_whole = std::fs::read_to_string(&path_whole).unwrap();
        assert_eq!(
            svg.matches("<polyline").count(),
            svg_whole.matches("<polyline").count() + 1
        );
        // Text is SVG text in a generic family: nothing names a font file.
        assert!(svg.contains("font-family=\"sans-serif\""));
        assert!(!svg.contains(".ttf"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
