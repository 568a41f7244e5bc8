//! A test that every committed SVG of the gallery keeps its text on the canvas.
//!
//! Rendering needs fonts the machine may not have, so the text's extent is estimated from the
//! SVG itself: plotters writes each text as `<text x y font-size text-anchor [transform =
//! rotate]>` with the string inside; its width is taken as [`EM_PER_CHAR`] font sizes per
//! character, the average advance of a sans-serif face with some margin (DejaVu Sans: 0.55 em
//! for lower case, 0.64 em for digits). A text whose estimated box leaves the canvas fails.
//! Whether a legend covers data is not checked here: heatmaps put the legend beside the map
//! by construction, and the line plots draw it in a column of its own (module `plot`).

/// Estimated advance of one character, in font sizes.
const EM_PER_CHAR: f64 = 0.6;

/// The value of attribute `name` in the attribute text `attrs`.
fn attr<'a>(attrs: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = format!(" {attrs}").find(&key)? + key.len() - 1;
    let rest = &attrs[start..];
    Some(&rest[..rest.find('"')?])
}

/// Every text of `svg` whose estimated box leaves the `width` x `height` canvas.
fn overflowing(svg: &str) -> Vec<String> {
    let size = |name: &str| -> f64 {
        svg.find("<svg ")
            .and_then(|i| attr(&svg[i + 5..], name))
            .and_then(|v| v.parse().ok())
            .unwrap_or(0.0)
    };
    let (width, height) = (size("width"), size("height"));
    let mut out = Vec::new();
    for piece in svg.split("<text ").skip(1) {
        let Some((attrs, rest)) = piece.split_once('>') else {
            continue;
        };
        let text = rest.split("</text>").next().unwrap_or("").trim();
        let num = |n: &str| attr(attrs, n).and_then(|v| v.parse::<f64>().ok());
        let (Some(x), Some(y)) = (num("x"), num("y")) else {
            out.push(format!("text without a position: {text}"));
            continue;
        };
        let w = EM_PER_CHAR * num("font-size").unwrap_or(12.0) * text.chars().count() as f64;
        let lo = match attr(attrs, "text-anchor").unwrap_or("start") {
            "middle" => -0.5 * w,
            "end" => -w,
            _ => 0.0,
        };
        let vertical = attr(attrs, "transform").is_some_and(|t| t.starts_with("rotate(270"));
        let (along, across, span) = if vertical {
            (y, x, height)
        } else {
            (x, y, width)
        };
        let limit = if vertical { width } else { height };
        if along + lo < 0.0 || along + lo + w > span || !(0.0..=limit).contains(&across) {
            out.push(format!(
                "`{text}` at ({x}, {y}) spans {:.0} to {:.0} of {span:.0} px",
                along + lo,
                along + lo + w
            ));
        }
    }
    out
}

#[test]
fn every_gallery_svg_keeps_its_text_on_the_canvas() {
    let root = crate::workspace_root().join("data").join("figures");
    let mut failures = Vec::new();
    let mut n = 0;
    for dir in std::fs::read_dir(&root).unwrap() {
        let dir = dir.unwrap().path();
        if !dir.is_dir() {
            continue;
        }
        for file in std::fs::read_dir(&dir).unwrap() {
            let path = file.unwrap().path();
            if path.extension().is_some_and(|e| e == "svg") {
                n += 1;
                let svg = std::fs::read_to_string(&path).unwrap();
                failures.extend(
                    overflowing(&svg)
                        .into_iter()
                        .map(|f| format!("{}: {f}", path.display())),
                );
            }
        }
    }
    assert!(n > 100, "only {n} SVGs found");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_text_past_the_edge_is_found() {
    let svg = "<svg width=\"100\" height=\"50\" viewBox=\"0 0 100 50\">\
               <text x=\"10\" y=\"20\" font-size=\"10\">short</text>\
               <text x=\"60\" y=\"30\" font-size=\"10\">much too long</text>\
               <text x=\"99\" y=\"30\" text-anchor=\"end\" font-size=\"10\">fits</text>\
               <text x=\"8\" y=\"25\" font-size=\"10\" transform=\"rotate(270, 8, 25)\">\
               a tall label</text></svg>";
    let bad = overflowing(svg);
    assert_eq!(bad.len(), 2, "{bad:?}");
    assert!(bad[0].starts_with("`much too long`"), "{bad:?}");
    assert!(bad[1].starts_with("`a tall label`"), "{bad:?}");
}
