//! SVG heatmaps of a quantity over two variables: one coloured rectangle per grid cell, a
//! colour bar with its unit, the optimum marked, and optionally a boundary line drawn over the
//! map (the 0.5 level of a 0/1 flag, traced by marching squares with the `contour` crate).
//!
//! A quantity that changes sign over the map (a difference, Fig. 27) is drawn on a diverging
//! scale symmetric about 0 (blue below, pale yellow at 0, red above), so the sign is what the
//! eye reads first; any other on viridis from its smallest to its largest value.
//!
//! Cells whose value is undefined (NaN) are left blank (white with a grey outline), so a
//! reader never sees a colour for a number the run does not define. Cell edges sit halfway
//! between neighbouring grid values (geometrically halfway on a logarithmic axis). Text is SVG
//! text in a generic sans-serif family, as in [`super::plot`].

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::plot::{tick_label, tick_label_at};

/// Width of the whole plot \[px\].
const WIDTH_PX: u32 = 940;
/// Height of the whole plot \[px\].
const HEIGHT_PX: u32 = 640;
/// Width of the colour bar column \[px\].
const BAR_WIDTH_PX: u32 = 240;

/// One axis of the grid.
#[derive(Debug, Clone)]
pub(crate) struct Axis {
    /// Grid values, strictly increasing.
    pub(crate) values: Vec<f64>,
    /// Title in words with its unit (`frequency [Hz]`).
    pub(crate) label: String,
    /// Logarithmic scale (values must be positive).
    pub(crate) log: bool,
}

/// What to draw.
#[derive(Debug, Clone)]
pub(crate) struct Heatmap {
    /// Title (what the map shows).
    pub(crate) title: String,
    /// Horizontal axis.
    pub(crate) x: Axis,
    /// Vertical axis.
    pub(crate) y: Axis,
    /// The quantity's name and unit, on the colour bar (`cycle efficiency [-]`).
    pub(crate) z_label: String,
    /// `z[iy][ix]`; NaN where undefined.
    pub(crate) z: Vec<Vec<f64>>,
    /// Where the optimum may be (true) — for example only tracked cells; `None`: everywhere.
    pub(crate) optimum_among: Option<Vec<Vec<bool>>>,
    /// The optimum's legend (`best tracked efficiency`).
    pub(crate) optimum_label: String,
    /// A 0/1 flag grid whose 0.5 level is drawn over the map, and the line's legend.
    pub(crate) boundary: Option<(Vec<Vec<f64>>, String)>,
    /// What a blank cell means, beside the blank swatch under the colour bar (`undefined`,
    /// `not reached at 450 kPa`); `None` for a map without blank cells (no swatch).
    pub(crate) blank_label: Option<String>,
}

/// Renders `map` to an SVG file at `path`.
///
/// # Errors
/// A message if the grid is malformed or plotters fails.
pub(crate) fn render(path: &Path, map: &Heatmap) -> Result<(), String> {
    let (nx, ny) = (map.x.values.len(), map.y.values.len());
    if nx == 0 || ny == 0 || map.z.len() != ny || map.z.iter().any(|r| r.len() != nx) {
        return Err(format!("heatmap grid is not {ny} x {nx}"));
    }
    let xe = edges(&map.x);
    let ye = edges(&map.y);
    let (lo, hi) = z_range(&map.z);
    let palette = if lo < 0.0 && hi > 0.0 {
        Palette::Diverging
    } else {
        Palette::Sequential
    };
    let (lo, hi) = match palette {
        Palette::Diverging => (-lo.abs().max(hi), lo.abs().max(hi)),
        Palette::Sequential => (lo, hi),
    };
    let root = SVGBackend::new(path, (WIDTH_PX, HEIGHT_PX)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root
        .titled(&map.title, ("sans-serif", 17))
        .map_err(|e| e.to_string())?;
    let (plot_area, bar_area) = root.split_horizontally(WIDTH_PX - BAR_WIDTH_PX);
    let optimum = optimum(map);
    let xr = (xe[0], xe[nx]);
    let yr = (ye[0], ye[ny]);
    let mut builder = ChartBuilder::on(&plot_area);
    builder
        .margin(10)
        .x_label_area_size(48)
        .y_label_area_size(78);
    // Both scales in one coordinate type: a logarithmic axis is drawn in log10 units with
    // ticks labelled in the original values.
    let tx = |v: f64| if map.x.log { v.log10() } else { v };
    let ty = |v: f64| if map.y.log { v.log10() } else { v };
    let mut chart = builder
        .build_cartesian_2d(tx(xr.0)..tx(xr.1), ty(yr.0)..ty(yr.1))
        .map_err(|e| e.to_string())?;
    let fx = |v: &f64| axis_tick(*v, map.x.log);
    let fy = |v: &f64| axis_tick(*v, map.y.log);
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(map.x.label.as_str())
        .y_desc(map.y.label.as_str())
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(|e| e.to_string())?;
    for (iy, row) in map.z.iter().enumerate() {
        for (ix, &v) in row.iter().enumerate() {
            let corners = [(tx(xe[ix]), ty(ye[iy])), (tx(xe[ix + 1]), ty(ye[iy + 1]))];
            if v.is_nan() {
                chart
                    .draw_series([Rectangle::new(corners, WHITE.filled())])
                    .map_err(|e| e.to_string())?;
                chart
                    .draw_series([Rectangle::new(
                        corners,
                        RGBColor(200, 200, 200).stroke_width(1),
                    )])
                    .map_err(|e| e.to_string())?;
            } else {
                let c = palette.colour((v - lo) / (hi - lo));
                chart
                    .draw_series([Rectangle::new(corners, c.filled())])
                    .map_err(|e| e.to_string())?;
            }
        }
    }
    // The legend goes beside the map, under the colour bar, so it never covers a cell.
    let mut legend: Vec<(bool, String)> = Vec::new();
    if let Some((flag, label)) = &map.boundary {
        let to_data = |c: f64, axis: &Axis| -> f64 {
            let v = index_to_value(c - 0.5, &axis.values, axis.log);
            if axis.log { v.log10() } else { v }
        };
        let lines = boundary_lines(flag, nx, ny)?;
        if !lines.is_empty() {
            legend.push((false, label.clone()));
        }
        for line in lines {
            let pts: Vec<(f64, f64)> = line
                .iter()
                .map(|&(cx, cy)| (to_data(cx, &map.x), to_data(cy, &map.y)))
                .collect();
            chart
                .draw_series(LineSeries::new(pts, BLACK.stroke_width(3)))
                .map_err(|e| e.to_string())?;
        }
    }
    if let Some((ix, iy, v)) = optimum {
        let p = (tx(map.x.values[ix]), ty(map.y.values[iy]));
        chart
            .draw_series([Cross::new(p, 7, RED.stroke_width(3))])
            .map_err(|e| e.to_string())?;
        legend.push((
            true,
            format!(
                "{} {} at {}, {}",
                map.optimum_label,
                tick_label(v),
                at(map.x.values[ix], &map.x),
                at(map.y.values[iy], &map.y)
            ),
        ));
    }
    draw_legend(&bar_area, &legend)?;
    colour_bar(
        &bar_area,
        &map.z_label,
        (lo, hi),
        palette,
        map.blank_label.as_deref(),
    )?;
    root.present().map_err(|e| e.to_string())
}

/// A grid value with its axis's unit (the label's `[unit]`, omitted if `-`): `0.23 Hz`.
fn at(v: f64, axis: &Axis) -> String {
    let unit = axis
        .label
        .rsplit_once('[')
        .and_then(|(_, u)| u.strip_suffix(']'))
        .filter(|u| *u != "-");
    match unit {
        Some(u) => format!("{} {u}", tick_label(v)),
        None => tick_label(v),
    }
}

/// A tick label; on a log axis (drawn in log10 units) the value to two significant digits.
fn axis_tick(v: f64, log: bool) -> String {
    if !log {
        return tick_label(v);
    }
    let x = 10f64.powf(v);
    let digits = 1 - x.log10().floor() as i32;
    let scale = 10f64.powi(digits);
    tick_label((x * scale).round() / scale)
}

/// The defined cell with the largest value where the optimum may be: `(ix, iy, value)`.
fn optimum(map: &Heatmap) -> Option<(usize, usize, f64)> {
    let mut best: Option<(usize, usize, f64)> = None;
    for (iy, row) in map.z.iter().enumerate() {
        for (ix, &v) in row.iter().enumerate() {
            let allowed = map.optimum_among.as_ref().is_none_or(|m| m[iy][ix]);
            if allowed && v.is_finite() && best.is_none_or(|b| v > b.2) {
                best = Some((ix, iy, v));
            }
        }
    }
    best
}

/// Cell edges: halfway between values (geometric on a log axis), half a step beyond the ends.
fn edges(axis: &Axis) -> Vec<f64> {
    let v: Vec<f64> = axis
        .values
        .iter()
        .map(|&x| if axis.log { x.ln() } else { x })
        .collect();
    let n = v.len();
    let mut e = Vec::with_capacity(n + 1);
    let half = |a: f64, b: f64| 0.5 * (a + b);
    if n == 1 {
        let w = if v[0] == 0.0 { 0.5 } else { 0.05 * v[0].abs() };
        e.extend([v[0] - w, v[0] + w]);
    } else {
        e.push(v[0] - 0.5 * (v[1] - v[0]));
        e.extend(v.windows(2).map(|w| half(w[0], w[1])));
        e.push(v[n - 1] + 0.5 * (v[n - 1] - v[n - 2]));
    }
    if axis.log {
        e.iter_mut().for_each(|x| *x = x.exp());
    }
    e
}

/// The value at fractional grid index `u` (clamped to the grid), interpolated linearly (in
/// the logarithm on a log axis).
fn index_to_value(u: f64, values: &[f64], log: bool) -> f64 {
    let n = values.len();
    let u = u.clamp(0.0, (n - 1) as f64);
    let i = (u.floor() as usize).min(n.saturating_sub(2));
    if n == 1 {
        return values[0];
    }
    let t = u - i as f64;
    if log {
        (values[i].ln() * (1.0 - t) + values[i + 1].ln() * t).exp()
    } else {
        values[i] * (1.0 - t) + values[i + 1] * t
    }
}

/// The 0.5 level of `flag` (`flag[iy][ix]`) as polylines in grid coordinates, where the
/// value of cell `(ix, iy)` sits at `(ix + 0.5, iy + 0.5)` (the `contour` crate's convention).
fn boundary_lines(flag: &[Vec<f64>], nx: usize, ny: usize) -> Result<Vec<Vec<(f64, f64)>>, String> {
    let values: Vec<f64> = flag.iter().flatten().copied().collect();
    let lines = contour::ContourBuilder::new(nx, ny, true)
        .lines(&values, &[0.5])
        .map_err(|e| format!("contour: {e:?}"))?;
    // The crate closes every line around the grid's edge, as if the flag were 0 outside;
    // segments along the outermost cell centres are that closure, not a boundary: cut them.
    let on_edge = |a: (f64, f64), b: (f64, f64)| {
        let edge = |u: f64, v: f64, n: usize| {
            (u <= 0.5 + 1e-9 && v <= 0.5 + 1e-9)
                || (u >= n as f64 - 0.5 - 1e-9 && v >= n as f64 - 0.5 - 1e-9)
        };
        edge(a.0, b.0, nx) || edge(a.1, b.1, ny)
    };
    let mut out = Vec::new();
    for ls in lines.iter().flat_map(|l| l.geometry().0.iter()) {
        let pts: Vec<(f64, f64)> = ls.0.iter().map(|c| (c.x, c.y)).collect();
        let mut run: Vec<(f64, f64)> = Vec::new();
        for w in pts.windows(2) {
            if on_edge(w[0], w[1]) {
                if run.len() >= 2 {
                    out.push(std::mem::take(&mut run));
                }
                run.clear();
            } else {
                if run.is_empty() {
                    run.push(w[0]);
                }
                run.push(w[1]);
            }
        }
        if run.len() >= 2 {
            out.push(run);
        }
    }
    Ok(out)
}

/// `[min, max]` of the defined values; a degenerate span becomes ±5 % (or [0, 1]).
fn z_range(z: &[Vec<f64>]) -> (f64, f64) {
    let (lo, hi) = z
        .iter()
        .flatten()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo <= f64::EPSILON * lo.abs().max(hi.abs()) {
        let w = if lo == 0.0 { 0.5 } else { 0.05 * lo.abs() };
        return (lo - w, hi + w);
    }
    (lo, hi)
}

/// Legend entries under the colour bar: a boundary line sample (`false`) or the optimum's
/// cross (`true`), each with its text wrapped onto lines of at most 26 characters.
fn draw_legend(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    entries: &[(bool, String)],
) -> Result<(), String> {
    let mut y = 500;
    for (cross, text) in entries {
        if *cross {
            area.draw(&Cross::new((27, y + 6), 6, RED.stroke_width(3)))
        } else {
            area.draw(&PathElement::new(
                vec![(14, y + 6), (40, y + 6)],
                BLACK.stroke_width(3),
            ))
        }
        .map_err(|e| e.to_string())?;
        for line in wrap(text, 26) {
            area.draw(&Text::new(line, (48, y), ("sans-serif", 12).into_font()))
                .map_err(|e| e.to_string())?;
            y += 15;
        }
        y += 6;
    }
    Ok(())
}

/// `text` broken at spaces into lines of at most `width` characters (a longer word stays
/// whole).
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split(' ') {
        match lines.last_mut() {
            Some(line) if line.chars().count() + 1 + word.chars().count() <= width => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_owned()),
        }
    }
    lines
}

/// How values map to colours.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Palette {
    /// Viridis, perceptually ordered, for a quantity of one sign.
    Sequential,
    /// Blue, pale yellow, red (ColorBrewer's RdYlBu, reversed), for a quantity that changes
    /// sign; the range is symmetric about 0, so 0 is the middle colour.
    Diverging,
}

impl Palette {
    /// The colour of `t` in [0, 1], piecewise linear through five anchor colours (a
    /// non-finite `t` gets the lowest colour).
    fn colour(self, t: f64) -> RGBColor {
        const VIRIDIS: [(f64, f64, f64); 5] = [
            (68.0, 1.0, 84.0),
            (59.0, 82.0, 139.0),
            (33.0, 145.0, 140.0),
            (94.0, 201.0, 98.0),
            (253.0, 231.0, 37.0),
        ];
        const BLUE_YELLOW_RED: [(f64, f64, f64); 5] = [
            (49.0, 54.0, 149.0),
            (116.0, 173.0, 209.0),
            (255.0, 255.0, 191.0),
            (244.0, 109.0, 67.0),
            (165.0, 0.0, 38.0),
        ];
        let anchors = match self {
            Palette::Sequential => &VIRIDIS,
            Palette::Diverging => &BLUE_YELLOW_RED,
        };
        let t = if t.is_finite() {
            t.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let s = t * (anchors.len() - 1) as f64;
        let i = (s.floor() as usize).min(anchors.len() - 2);
        let f = s - i as f64;
        let (a, b) = (anchors[i], anchors[i + 1]);
        let mix = |p: f64, q: f64| (p + (q - p) * f).round().clamp(0.0, 255.0) as u8;
        RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
    }
}

/// The colour bar: a vertical strip from `lo` (bottom) to `hi` (top), five tick labels and the
/// quantity's label, plus the blank swatch and what a blank cell means.
fn colour_bar(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    label: &str,
    (lo, hi): (f64, f64),
    palette: Palette,
    blank: Option<&str>,
) -> Result<(), String> {
    let (top, bottom, left, width) = (60, 420, 14, 26);
    let steps = 64;
    for k in 0..steps {
        let t0 = f64::from(k) / f64::from(steps);
        let y1 = bottom - ((bottom - top) as f64 * t0) as i32;
        let y0 = bottom - ((bottom - top) as f64 * (t0 + 1.0 / f64::from(steps))) as i32;
        area.draw(&Rectangle::new(
            [(left, y0), (left + width, y1)],
            palette.colour(t0 + 0.5 / f64::from(steps)).filled(),
        ))
        .map_err(|e| e.to_string())?;
    }
    area.draw(&Rectangle::new(
        [(left, top), (left + width, bottom)],
        BLACK.stroke_width(1),
    ))
    .map_err(|e| e.to_string())?;
    for k in 0..=4 {
        let t = f64::from(k) / 4.0;
        let y = bottom - ((bottom - top) as f64 * t) as i32;
        area.draw(&PathElement::new(
            vec![(left + width, y), (left + width + 5, y)],
            BLACK.stroke_width(1),
        ))
        .map_err(|e| e.to_string())?;
        area.draw(&Text::new(
            tick_label_at(lo + (hi - lo) * t, (hi - lo) / 4.0),
            (left + width + 8, y - 6),
            ("sans-serif", 12).into_font(),
        ))
        .map_err(|e| e.to_string())?;
    }
    // The label in two lines if long: name, then the unit.
    let (name, unit) = label.rsplit_once(' ').unwrap_or((label, ""));
    for (i, line) in [name, unit].iter().enumerate() {
        area.draw(&Text::new(
            (*line).to_owned(),
            (left - 6, 20 + 16 * i as i32),
            ("sans-serif", 13).into_font(),
        ))
        .map_err(|e| e.to_string())?;
    }
    let Some(blank) = blank else {
        return Ok(());
    };
    let sw = bottom + 30;
    area.draw(&Rectangle::new(
        [(left, sw), (left + width, sw + 16)],
        WHITE.filled(),
    ))
    .map_err(|e| e.to_string())?;
    area.draw(&Rectangle::new(
        [(left, sw), (left + width, sw + 16)],
        RGBColor(200, 200, 200).stroke_width(1),
    ))
    .map_err(|e| e.to_string())?;
    for (i, line) in wrap(blank, 26).into_iter().enumerate() {
        area.draw(&Text::new(
            line,
            (left + width + 8, sw + 2 + 15 * i as i32),
            ("sans-serif", 12).into_font(),
        ))
        .map_err(|e| e.to_string())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axis(values: Vec<f64>, log: bool) -> Axis {
        Axis {
            values,
            label: "x [-]".into(),
            log,
        }
    }

    #[test]
    fn edges_fall_halfway_and_the_optimum_respects_its_mask() {
        let e = edges(&axis(vec![1.0, 2.0, 4.0], false));
        assert_eq!(e, vec![0.5, 1.5, 3.0, 5.0]);
        let e = edges(&axis(vec![0.1, 1.0, 10.0], true));
        assert!((e[1] - 0.1f64.sqrt()).abs() < 1e-12 && (e[0] - 0.001f64.sqrt()).abs() < 1e-12);
        assert!((index_to_value(0.5, &[1.0, 100.0], true) - 10.0).abs() < 1e-9);
        assert_eq!(axis_tick(0.063f64.log10(), true), "0.063");
        assert_eq!(axis_tick(0.0, true), "1");
        let hz = Axis {
            label: "path frequency [Hz]".into(),
            ..axis(vec![0.25], true)
        };
        assert_eq!(at(0.25, &hz), "0.25 Hz");
        assert_eq!(at(0.1, &axis(vec![0.1], false)), "0.1");
        assert_eq!(
            wrap("best tracked efficiency 0.46 at (0.4, 0.1)", 26),
            ["best tracked efficiency", "0.46 at (0.4, 0.1)"]
        );
        let map = Heatmap {
            title: "t".into(),
            x: axis(vec![1.0, 2.0], false),
            y: axis(vec![1.0, 2.0], false),
            z_label: "efficiency [-]".into(),
            z: vec![vec![0.1, f64::NAN], vec![0.3, 0.9]],
            optimum_among: Some(vec![vec![true, true], vec![true, false]]),
            optimum_label: "best".into(),
            boundary: None,
            blank_label: Some("undefined".into()),
        };
        assert_eq!(optimum(&map), Some((0, 1, 0.3)));
    }

    #[test]
    fn a_map_has_its_colour_bar_optimum_boundary_and_blank_cells() {
        let dir = crate::figures::test_dir("heatmap");
        let path = dir.join("m.svg");
        let xs: Vec<f64> = (0..6).map(|i| 0.05 * 2f64.powi(i)).collect();
        let ys: Vec<f64> = (1..=4).map(|i| 0.05 * f64::from(i)).collect();
        let z: Vec<Vec<f64>> = ys
            .iter()
            .map(|&y| {
                xs.iter()
                    .map(|&x| if x > 1.0 { f64::NAN } else { x * y })
                    .collect()
            })
            .collect();
        let flag: Vec<Vec<f64>> = z
            .iter()
            .map(|r| {
                r.iter()
                    .map(|v| if *v < 0.05 { 1.0 } else { 0.0 })
                    .collect()
            })
            .collect();
        let map = Heatmap {
            title: "cycle efficiency".into(),
            x: Axis {
                values: xs,
                label: "frequency [Hz]".into(),
                log: true,
            },
            y: axis(ys, false),
            z_label: "cycle efficiency [-]".into(),
            z,
            optimum_among: None,
            optimum_label: "optimum".into(),
            boundary: Some((flag, "tracked below".into())),
            blank_label: Some("undefined".into()),
        };
        render(&path, &map).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        for text in [
            "cycle efficiency",
            "[-]",
            "frequency [Hz]",
            "undefined",
            "optimum",
            "tracked below",
        ] {
            assert!(svg.contains(text), "{text} missing");
        }
        // A grey outline per undefined value (the 4 cells at 1.6 Hz) and the bar's swatch.
        assert!(svg.matches("stroke=\"#C8C8C8\"").count() >= 5);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// A difference that changes sign is drawn on the diverging scale, symmetric about 0 (its
    /// middle colour appears, and the bar runs from -0.3 to 0.3 for values in [-0.1, 0.3]);
    /// an efficiency map keeps viridis.
    #[test]
    fn a_sign_changing_map_is_diverging_about_zero() {
        let middle = Palette::Diverging.colour(0.5);
        assert_eq!((middle.0, middle.1, middle.2), (255, 255, 191));
        assert_eq!(z_range(&[vec![-0.1, 0.3]]), (-0.1, 0.3));
        let dir = crate::figures::test_dir("heatmap_diverging");
        let path = dir.join("d.svg");
        let map = Heatmap {
            title: "PVR minus SEMU".into(),
            x: axis(vec![1.0, 2.0], false),
            y: axis(vec![1.0, 2.0], false),
            z_label: "difference [-]".into(),
            z: vec![vec![-0.1, 0.0], vec![0.1, 0.3]],
            optimum_among: None,
            optimum_label: "largest".into(),
            boundary: None,
            blank_label: None,
        };
        render(&path, &map).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(svg.contains("#FFFFBF"), "no middle colour");
        assert!(
            svg.contains("-0.3") && svg.contains("-0.15"),
            "bar not symmetric"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
