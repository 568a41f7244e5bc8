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

/// The y columns (1..) grouped by unit, groups in order of first appearance; a dimensionless
/// group whose names share neither a first nor a last word (`efficiency_*` beside `tracked_*`)
/// is split by first word, so that an efficiency does not share its axis with a 0/1 flag or a
/// count. A group with a physical unit stays together: its quantities compare on one axis
/// (Fig. 9's contraction and refill times).
fn panels(columns: &[ColumnEntry]) -> Vec<Panel<'_>> {
    let mut by_unit: Vec<Panel<'_>> = Vec::new();
    for (j, column) in columns.iter().enumerate().skip(1) {
        // A status code says why a value is undefined; it is data, not a curve.
        if is_status(&column.name) {
            continue;
        }
        match by_unit.iter_mut().find(|p| p.unit == column.unit) {
            Some(panel) => panel.columns.push(j),
            None => by_unit.push(Panel {
                unit: &column.unit,
                columns: vec![j],
            }),
        }
    }
    let first_word = |j: usize| columns[j].name.split('_').next().unwrap_or("");
    let mut panels: Vec<Panel<'_>> = Vec::new();
    for group in by_unit {
        if group.unit != "-" || !panel_quantity(columns, &group).is_empty() {
            panels.push(group);
            continue;
        }
        let mut split: Vec<Panel<'_>> = Vec::new();
        for j in group.columns {
            match split
                .iter_mut()
                .find(|p| first_word(p.columns[0]) == first_word(j))
            {
                Some(panel) => panel.columns.push(j),
                None => split.push(Panel {
                    unit: group.unit,
                    columns: vec![j],
                }),
            }
        }
        panels.extend(split);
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

/// The longest common `_`-separated suffix of `names` (`bandwidth` for `semu_bandwidth` and
/// `avr_bandwidth`); empty if they share no last word.
fn common_suffix(names: &[&str]) -> String {
    let reversed: Vec<String> = names
        .iter()
        .map(|n| n.rsplit('_').collect::<Vec<_>>().join("_"))
        .collect();
    let refs: Vec<&str> = reversed.iter().map(String::as_str).collect();
    let stem = common_stem(&refs);
    stem.rsplit('_').collect::<Vec<_>>().join("_")
}

/// What a panel's columns share: `(prefix, suffix)`, the suffix only looked for when there is
/// no common prefix.
fn panel_affixes(columns: &[ColumnEntry], panel: &Panel<'_>) -> (String, String) {
    let names: Vec<&str> = panel
        .columns
        .iter()
        .map(|&j| columns[j].name.as_str())
        .collect();
    let prefix = common_stem(&names);
    let suffix = if prefix.is_empty() {
        common_suffix(&names)
    } else {
        String::new()
    };
    (prefix, suffix)
}

/// The quantity a panel shows, as a snake-case name: its common prefix, else its common suffix;
/// empty if neither.
fn panel_quantity(columns: &[ColumnEntry], panel: &Panel<'_>) -> String {
    let (prefix, suffix) = panel_affixes(columns, panel);
    if prefix.is_empty() { suffix } else { prefix }
}

/// The legend name of column `j` in `panel`: what its name adds to the panel's common prefix
/// ([`reader::series`]) or common suffix.
fn series_name(columns: &[ColumnEntry], panel: &Panel<'_>, j: usize) -> String {
    let name = &columns[j].name;
    let (prefix, suffix) = panel_affixes(columns, panel);
    match name.strip_suffix(&suffix).and_then(|r| r.strip_suffix('_')) {
        Some(rest) if prefix.is_empty() && !rest.is_empty() => reader::words(rest),
        _ => reader::series(name, &prefix),
    }
}

/// The y-axis label of a panel: its quantity in words and `[unit]`; for quantities that share
/// only their unit, their names in words (`contraction time, refill time [s]`), or their first
/// words if that is too long for the axis.
fn axis_label(columns: &[ColumnEntry], panel: &Panel<'_>) -> String {
    const MAX_CHARS: usize = 60;
    let quantity = panel_quantity(columns, panel);
    let what = if quantity.is_empty() {
        let names: Vec<String> = panel
            .columns
            .iter()
            .map(|&j| reader::words(&columns[j].name))
            .collect();
        let all = names.join(", ");
        if all.chars().count() <= MAX_CHARS {
            all
        } else {
            let mut firsts: Vec<&str> = Vec::new();
            for name in &names {
                let first = name.split(' ').next().unwrap_or("");
                if !firsts.contains(&first) {
                    firsts.push(first);
                }
            }
            firsts.join(", ")
        }
    } else {
        reader::quantity_of(&quantity)
    };
    format!("{what} [{}]", panel.unit)
}

/// A compact tick label: plain decimals between 1e-3 and 1e4, else `m.mmme±x` trimmed.
pub(crate) fn tick_label(v: f64) -> String {
    tick_label_at(v, f64::INFINITY)
}

/// As [`tick_label`], with as many more digits as ticks `step` apart need to differ (Fig. 7's
/// rise per step spans 0.0204 m to a part in 1e5: four decimals would print every tick alike).
pub(crate) fn tick_label_at(v: f64, step: f64) -> String {
    let a = v.abs();
    if a == 0.0 || (step.is_finite() && a < 1e-9 * step) {
        return "0".to_owned();
    }
    // Digits below the leading one that keep `step` apart: at least the compact label's.
    let needed = |least: f64, digits: f64| digits.ceil().max(least).min(15.0) as usize;
    if (1e-3..1e4).contains(&a) {
        let decimals = needed(4.0, -step.log10());
        let s = format!("{v:.decimals$}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        return s.to_owned();
    }
    let mantissa_digits = needed(3.0, (a / step).log10());
    let s = format!("{v:.mantissa_digits$e}");
    match s.split_once('e') {
        Some((mantissa, exponent)) => {
            let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
            format!("{mantissa}e{exponent}")
        }
        None => s,
    }
}

/// The tick step plotters draws about ten ticks with over `(lo, hi)` (at most a tenth of the
/// span: a label only needs to tell neighbours apart).
fn tick_step((lo, hi): (f64, f64)) -> f64 {
    (hi - lo) / 10.0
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
            .x_label_formatter(&|v| tick_label_at(*v, tick_step(x_range)))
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
            .x_label_formatter(&|v| tick_label_at(*v, tick_step(x_range)))
            .y_label_formatter(&|v| tick_label_at(*v, tick_step(y_range)))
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
            legend.push((series_name(columns, panel, j), color));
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

    /// Fig. 44's efficiencies and tracked flags share a unit but not a quantity: two panels;
    /// Fig. 45's bandwidths share their last word: one panel, named by it; Fig. 9's times share
    /// a physical unit: one panel, named by both.
    #[test]
    fn a_panel_holds_one_quantity_named_by_a_shared_first_or_last_word() {
        let columns = [
            col("frequency", "Hz"),
            col("contraction_time", "s"),
            col("refill_time", "s"),
            col("step_duration", "s"),
            col("efficiency_analytic", "-"),
            col("tracked_continuous", "-"),
            col("efficiency_dynamic", "-"),
            col("tracked_intermittent", "-"),
            col("semu_bandwidth", "Hz"),
            col("avr_bandwidth", "Hz"),
        ];
        let panels = panels(&columns);
        let shown: Vec<(String, Vec<String>)> = panels
            .iter()
            .map(|p| {
                let names = p.columns.iter().map(|&j| series_name(&columns, p, j));
                (axis_label(&columns, p), names.collect())
            })
            .collect();
        let expect = |label: &str, names: &[&str]| {
            (
                label.to_owned(),
                names.iter().map(|n| (*n).to_owned()).collect(),
            )
        };
        assert_eq!(
            shown,
            vec![
                expect(
                    "contraction time, refill time, step duration [s]",
                    &["contraction time", "refill time", "step duration"],
                ),
                expect("efficiency [-]", &["analytic", "dynamic"]),
                expect("tracked [-]", &["continuous", "intermittent"]),
                expect("bandwidth [Hz]", &["SEMU", "AVR"]),
            ]
        );
    }

    #[test]
    fn stems_and_tick_labels() {
        assert_eq!(
            common_stem(&["efficiency_ideal", "efficiency_non_ideal"]),
            "efficiency"
        );
        assert_eq!(common_stem(&["current"]), "current");
        assert_eq!(common_stem(&["a_b", "c_b"]), "");
        assert_eq!(
            common_suffix(&["semu_gauge_pressure", "avr_gauge_pressure"]),
            "gauge_pressure"
        );
        assert_eq!(common_suffix(&["a_b", "a_c"]), "");
        assert_eq!(tick_label(450_000.0), "4.5e5");
        assert_eq!(tick_label(0.012), "0.012");
        assert_eq!(tick_label(-2.5), "-2.5");
        assert_eq!(tick_label(1.25e-6), "1.25e-6");
        assert_eq!(tick_label(0.0), "0");
        // Ticks 1e-7 apart on a 0.0204 axis differ; on a wide axis nothing changes.
        assert_eq!(tick_label_at(0.0204001, 1e-7), "0.0204001");
        assert_ne!(
            tick_label_at(0.0204001, 1e-7),
            tick_label_at(0.0204002, 1e-7)
        );
        assert_eq!(tick_label_at(0.0204001, 0.01), "0.0204");
        assert_eq!(tick_label_at(689_050.0, 10.0), "6.8905e5");
        assert_eq!(tick_label_at(1e-12, 1.0), "0");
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
