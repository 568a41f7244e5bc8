//! The dissertation's schematic figures, drawn from the model itself so they cannot drift
//! from it: the Hoeken leg at several crank angles (Fig. 3, from `linkage_kinematics` poses)
//! and the wiring of each assembled system (Figs 2, 20, 34, 36, 37 and 40: blocks and the
//! signals between them, from [`coupled_sim::Assembly::wires`]).
//!
//! A wiring figure writes a drawing (`wiring.svg`: one panel per system, blocks as boxes,
//! wires as labelled arrows) and two listings, `blocks.csv` (panel, block, origin) and
//! `wires.csv` (panel, from block, output, to block, input, unit, origin). The origin says
//! where a block or wire comes from:
//!
//! - `model`: an assembly block or wire, read from the built model;
//! - `external`: an input the scenario drives (a supply voltage, a demand), drawn as a grey
//!   source named after the input;
//! - `scenario`: discrete logic of the scenario over the assembly (the pressure switch of
//!   intermittent pumping reads the accumulator pressure and sets the motor voltage);
//! - `internal`: the parts inside one block, read from that block's parameters (the valves
//!   and motor units inside the Ch. IV tracked-load block, one valve per unit).

use std::collections::BTreeSet;
use std::f64::consts::PI;
use std::path::Path;

use coupled_sim::Assembly;
use coupled_sim::robot::{RobotModel, RobotParams, RobotSetup};
use coupled_sim::tracking::{Actuator, PumpOperation, TrackingCase, TrackingModel};
use dc_motor::DcMotorParams;
use hydraulics::SupplyParams;
use linkage_kinematics::{HoekenLeg, HoekenParams, LegPose};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use recruitment::BundleParams;
use sim_core::{Signal, units};

use super::FigureCtx;
use super::inputs::{linspace, load_params};
use crate::XtaskError;

/// Where a block or wire of a diagram comes from (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Origin {
    Model,
    External,
    Scenario,
    Internal,
}

impl Origin {
    fn name(self) -> &'static str {
        match self {
            Origin::Model => "model",
            Origin::External => "external",
            Origin::Scenario => "scenario",
            Origin::Internal => "internal",
        }
    }

    fn fill(self) -> RGBColor {
        match self {
            Origin::Model => RGBColor(214, 232, 250),
            Origin::External => RGBColor(225, 225, 225),
            Origin::Scenario => RGBColor(222, 245, 214),
            Origin::Internal => RGBColor(252, 226, 196),
        }
    }
}

/// One wire of a diagram: `from.output -> to.input` in `unit`.
#[derive(Debug, Clone, PartialEq)]
struct Edge {
    from: String,
    output: String,
    to: String,
    input: String,
    unit: String,
    origin: Origin,
}

/// One panel of a wiring figure: named blocks and the wires between them.
#[derive(Debug, Clone, PartialEq)]
struct Diagram {
    title: String,
    blocks: Vec<(String, Origin)>,
    edges: Vec<Edge>,
}

impl Diagram {
    /// The blocks and wires of `assembly`, plus one grey source per external input, named
    /// `<input>_source` and feeding that input.
    fn from_assembly(title: &str, assembly: &Assembly) -> Diagram {
        let mut diagram = Diagram {
            title: title.to_owned(),
            blocks: assembly
                .block_names()
                .into_iter()
                .map(|name| (name.to_owned(), Origin::Model))
                .collect(),
            edges: Vec::new(),
        };
        for (block, input) in assembly.external_inputs() {
            let source = format!("{}_source", input.name);
            diagram.add_block(&source, Origin::External);
            diagram.edges.push(Edge {
                from: source,
                output: input.name.to_owned(),
                to: block.to_owned(),
                input: input.name.to_owned(),
                unit: input.unit.to_owned(),
                origin: Origin::External,
            });
        }
        for (from, output, to, input) in assembly.wires() {
            diagram.edges.push(Edge {
                from: from.to_owned(),
                output: output.name.to_owned(),
                to: to.to_owned(),
                input: input.name.to_owned(),
                unit: output.unit.to_owned(),
                origin: Origin::Model,
            });
        }
        diagram
    }

    fn add_block(&mut self, name: &str, origin: Origin) {
        if !self.blocks.iter().any(|(n, _)| n == name) {
            self.blocks.push((name.to_owned(), origin));
        }
    }

    /// Adds a wire (and its end blocks, with `origin`, if they are new).
    fn connect(
        &mut self,
        from: &str,
        output: &str,
        to: &str,
        input: &str,
        unit: &str,
        origin: Origin,
    ) {
        self.add_block(from, origin);
        self.add_block(to, origin);
        self.edges.push(Edge {
            from: from.to_owned(),
            output: output.to_owned(),
            to: to.to_owned(),
            input: input.to_owned(),
            unit: unit.to_owned(),
            origin,
        });
    }

    /// Removes the external source feeding `block.input` (scenario logic drives it instead).
    fn drop_external(&mut self, block: &str, input: &str) {
        let sources: Vec<String> = self
            .edges
            .iter()
            .filter(|e| e.origin == Origin::External && e.to == block && e.input == input)
            .map(|e| e.from.clone())
            .collect();
        self.edges
            .retain(|e| !(e.origin == Origin::External && e.to == block && e.input == input));
        self.blocks.retain(|(name, _)| !sources.contains(name));
    }
}

/// Writes a wiring figure: the drawing, the block and wire listings, and counts as values.
fn write_wiring(ctx: &mut FigureCtx, panels: &[Diagram]) -> Result<(), XtaskError> {
    let letter = |k: usize| {
        if panels.len() > 1 {
            char::from(b'a' + (k % 26) as u8).to_string()
        } else {
            "-".to_owned()
        }
    };
    let mut blocks = Vec::new();
    let mut wires = Vec::new();
    for (k, panel) in panels.iter().enumerate() {
        for (name, origin) in &panel.blocks {
            blocks.push(vec![letter(k), name.clone(), origin.name().to_owned()]);
        }
        for e in &panel.edges {
            wires.push(vec![
                letter(k),
                e.from.clone(),
                e.output.clone(),
                e.to.clone(),
                e.input.clone(),
                e.unit.clone(),
                e.origin.name().to_owned(),
            ]);
        }
    }
    ctx.listing("blocks", &["panel", "block", "origin"], &blocks)?;
    ctx.listing(
        "wires",
        &[
            "panel",
            "from_block",
            "output",
            "to_block",
            "input",
            "unit",
            "origin",
        ],
        &wires,
    )?;
    ctx.value("n_blocks", "-", blocks.len() as f64)?;
    ctx.value("n_wires", "-", wires.len() as f64)?;
    ctx.drawing("wiring", |path| draw_wiring(path, panels))
}

/// Width of a wiring drawing \[px\].
const WIRING_WIDTH_PX: u32 = 1100;
/// Height of one wiring panel \[px\].
const WIRING_PANEL_PX: u32 = 640;
/// Approximate width of one character of 12 px sans-serif \[px\] (plotters' own estimate is
/// of the same kind; no font is loaded).
const CHAR_PX: f64 = 7.0;

fn draw_wiring(path: &Path, panels: &[Diagram]) -> Result<(), String> {
    let height = WIRING_PANEL_PX * panels.len().max(1) as u32;
    let root = SVGBackend::new(path, (WIRING_WIDTH_PX, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    for (k, (panel, area)) in panels.iter().zip(&areas).enumerate() {
        let title = if panels.len() > 1 {
            format!("({}) {}", char::from(b'a' + (k % 26) as u8), panel.title)
        } else {
            panel.title.clone()
        };
        draw_panel(area, &title, panel)?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Centre and half-size of every block, on an ellipse in insertion order.
fn layout(panel: &Diagram, w: f64, h: f64) -> Vec<((f64, f64), (f64, f64))> {
    let n = panel.blocks.len().max(1) as f64;
    let (cx, cy) = (0.5 * w, 0.53 * h);
    let (rx, ry) = (0.38 * w, 0.36 * h);
    panel
        .blocks
        .iter()
        .enumerate()
        .map(|(i, (name, _))| {
            let angle = -0.5 * PI + 2.0 * PI * i as f64 / n;
            let half = (0.5 * CHAR_PX * name.len() as f64 + 10.0, 13.0);
            ((cx + rx * angle.cos(), cy + ry * angle.sin()), half)
        })
        .collect()
}

/// Where the ray from `centre` in direction `d` leaves the box of half-size `half`.
fn box_exit(centre: (f64, f64), half: (f64, f64), d: (f64, f64)) -> (f64, f64) {
    let tx = if d.0.abs() > 1e-12 {
        half.0 / d.0.abs()
    } else {
        f64::INFINITY
    };
    let ty = if d.1.abs() > 1e-12 {
        half.1 / d.1.abs()
    } else {
        f64::INFINITY
    };
    let t = tx.min(ty);
    (centre.0 + d.0 * t, centre.1 + d.1 * t)
}

fn px(p: (f64, f64)) -> (i32, i32) {
    (p.0.round() as i32, p.1.round() as i32)
}

fn draw_panel(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    title: &str,
    panel: &Diagram,
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<_>| e.to_string();
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (f64::from(w), f64::from(h));
    area.draw(&Text::new(
        title.to_owned(),
        (12, 10),
        ("sans-serif", 16).into_font(),
    ))
    .map_err(err)?;
    let legend = "blue: assembled model block; grey: external input; green: scenario logic; \
                  orange: inside a block, from its parameters";
    area.draw(&Text::new(legend, (12, 32), ("sans-serif", 11).into_font()))
        .map_err(err)?;
    let boxes = layout(panel, w, h);
    let index = |name: &str| panel.blocks.iter().position(|(n, _)| n == name);

    // One arrow per ordered block pair; its label lists the signals it carries.
    let mut pairs: Vec<((usize, usize), Vec<String>, Origin)> = Vec::new();
    for e in &panel.edges {
        let (Some(a), Some(b)) = (index(&e.from), index(&e.to)) else {
            continue;
        };
        let label = if e.output == e.input {
            e.output.clone()
        } else {
            format!("{} → {}", e.output, e.input)
        };
        match pairs.iter_mut().find(|(p, _, _)| *p == (a, b)) {
            Some((_, labels, _)) => labels.push(label),
            None => pairs.push(((a, b), vec![label], e.origin)),
        }
    }
    let directed: BTreeSet<(usize, usize)> = pairs.iter().map(|(p, _, _)| *p).collect();
    for ((a, b), labels, origin) in &pairs {
        let (ca, ha) = boxes[*a];
        let (cb, hb) = boxes[*b];
        let (dx, dy) = (cb.0 - ca.0, cb.1 - ca.1);
        let len = (dx * dx + dy * dy).sqrt().max(1e-9);
        let d = (dx / len, dy / len);
        let normal = (-d.1, d.0);
        // Two arrows between one pair (both directions) are pulled apart.
        let shift = if directed.contains(&(*b, *a)) {
            6.0
        } else {
            0.0
        };
        let offset = |p: (f64, f64)| (p.0 + normal.0 * shift, p.1 + normal.1 * shift);
        let start = offset(box_exit(ca, ha, d));
        let end = offset(box_exit(cb, hb, (-d.0, -d.1)));
        let colour = match origin {
            Origin::Internal => RGBColor(200, 110, 20),
            Origin::Scenario => RGBColor(40, 140, 40),
            _ => RGBColor(40, 40, 40),
        };
        area.draw(&PathElement::new(
            vec![px(start), px(end)],
            colour.stroke_width(1),
        ))
        .map_err(err)?;
        let back = (end.0 - d.0 * 9.0, end.1 - d.1 * 9.0);
        let head = vec![
            px(end),
            px((back.0 + normal.0 * 4.0, back.1 + normal.1 * 4.0)),
            px((back.0 - normal.0 * 4.0, back.1 - normal.1 * 4.0)),
        ];
        area.draw(&Polygon::new(head, colour.filled()))
            .map_err(err)?;
        // The label sits beside the arrow, on its side, 40 % of the way from the source.
        let at = (
            start.0 + 0.4 * (end.0 - start.0) + normal.0 * 10.0,
            start.1 + 0.4 * (end.1 - start.1) + normal.1 * 10.0,
        );
        let style = TextStyle::from(("sans-serif", 11).into_font())
            .color(&colour)
            .pos(Pos::new(HPos::Center, VPos::Center));
        for (i, label) in labels.iter().enumerate() {
            let y = at.1 + 12.0 * (i as f64 - 0.5 * (labels.len() as f64 - 1.0));
            area.draw(&Text::new(label.clone(), px((at.0, y)), style.clone()))
                .map_err(err)?;
        }
    }
    let centred =
        TextStyle::from(("sans-serif", 12).into_font()).pos(Pos::new(HPos::Center, VPos::Center));
    for ((name, origin), (c, half)) in panel.blocks.iter().zip(&boxes) {
        let corners = [
            px((c.0 - half.0, c.1 - half.1)),
            px((c.0 + half.0, c.1 + half.1)),
        ];
        area.draw(&Rectangle::new(corners, origin.fill().filled()))
            .map_err(err)?;
        area.draw(&Rectangle::new(corners, BLACK.stroke_width(1)))
            .map_err(err)?;
        area.draw(&Text::new(name.clone(), px(*c), centred.clone()))
            .map_err(err)?;
    }
    Ok(())
}

/// Fig. 2: the climbing robot's electrohydraulic system, from the assembled robot model
/// (`coupled_sim::robot`: supply, the active pair on Hoeken legs and the body, meters).
pub(crate) fn fig02(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let params = RobotParams {
        fam: load_params(ctx, "muscle", "table3_fam.json")?,
        leg: load_params(ctx, "leg", "hoeken_leg.json")?,
        motor: load_params(ctx, "motor", "table3_motor.json")?,
        supply: load_params(ctx, "supply", "table3_supply.json")?,
        setup: load_params::<RobotSetup>(ctx, "setup", "climbing_robot.json")?,
    };
    let model = RobotModel::new(&params).map_err(XtaskError::model)?;
    ctx.note(
        "drawn from the assembled coupled_sim::robot model (Assembly::wires); the gait rule \
         switching the pairs is scenario logic and not a wire",
    );
    write_wiring(
        ctx,
        &[Diagram::from_assembly(
            "climbing robot: supply, active pair and body",
            model.assembly(),
        )],
    )
}

/// Fig. 3: the Hoeken leg linkage at six crank angles from rest to the upper stop, with the
/// claw path, from `linkage_kinematics::HoekenLeg` poses (`data/params/hoeken_leg.json`).
pub(crate) fn fig03(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let params: HoekenParams = load_params(ctx, "leg", "hoeken_leg.json")?;
    let leg = HoekenLeg::new(params)?;
    let stop = params.max_crank_angle_rad;
    let shown: Vec<f64> = linspace(0.0, stop, 6).collect();
    let path: Vec<f64> = linspace(0.0, stop, ctx.resolution(16, 151)).collect();
    let poses: Vec<LegPose> = ctx.sweep(&shown, |&a| Ok(leg.pose(a)?))?;
    let path_poses: Vec<LegPose> = ctx.sweep(&path, |&a| Ok(leg.pose(a)?))?;
    let m = |n: &'static str| Signal::new(n, "m");
    let pose_rows: Vec<[f64; 7]> = poses
        .iter()
        .map(|p| {
            [
                p.crank_angle_rad,
                p.crank_tip_m[0],
                p.crank_tip_m[1],
                p.rocker_joint_m[0],
                p.rocker_joint_m[1],
                p.claw_m[0],
                p.claw_m[1],
            ]
        })
        .collect();
    ctx.table(
        "poses",
        &[
            Signal::new("crank_angle", "rad"),
            m("crank_tip_x"),
            m("crank_tip_y"),
            m("rocker_joint_x"),
            m("rocker_joint_y"),
            m("claw_x"),
            m("claw_y"),
        ],
        &pose_rows,
    )?;
    let mut path_rows = Vec::with_capacity(path.len());
    for p in &path_poses {
        let [rise_m, _, _] = leg.body_rise(p.crank_angle_rad)?;
        path_rows.push([p.crank_angle_rad, p.claw_m[0], p.claw_m[1], rise_m]);
    }
    ctx.table(
        "claw_path",
        &[
            Signal::new("crank_angle", "rad"),
            m("claw_x"),
            m("claw_y"),
            m("body_rise"),
        ],
        &path_rows,
    )?;
    let [rise_at_stop_m, _, _] = leg.body_rise(stop)?;
    ctx.value("body_rise_at_stop", "m", rise_at_stop_m)?;
    ctx.value("max_crank_angle", "deg", stop / units::DEG)?;
    ctx.note(
        "body-fixed frame: body pin A at the origin, rocker pin B at (0, r4); crank angles \
         evenly spaced from rest to the upper stop; the claw W is pinned to the wall during \
         a step, so the body rises by W_y(0) - W_y(theta3)",
    );
    let ground = [[0.0, 0.0], [0.0, params.ground_m]];
    ctx.drawing("linkage", |path| {
        draw_linkage(path, ground, &poses, &path_poses)
    })
}

/// The leg at each pose (crank A-C, coupler C-D-W, rocker B-D, ground A-B) and the claw path,
/// to scale (equal axes), in millimetres.
fn draw_linkage(
    path: &Path,
    ground: [[f64; 2]; 2],
    poses: &[LegPose],
    claw_path: &[LegPose],
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<_>| e.to_string();
    let mm = |p: [f64; 2]| (p[0] / units::MM, p[1] / units::MM);
    let mut points: Vec<(f64, f64)> = ground.iter().map(|&p| mm(p)).collect();
    for p in poses.iter().chain(claw_path) {
        points.extend([mm(p.crank_tip_m), mm(p.rocker_joint_m), mm(p.claw_m)]);
    }
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in &points {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    let pad = 0.08 * (x1 - x0).max(y1 - y0);
    let (x0, x1, y0, y1) = (x0 - pad, x1 + pad, y0 - pad, y1 + pad);
    // Equal scales: the plot area's aspect ratio follows the data's.
    let plot_w = 560.0;
    let plot_h = plot_w * (y1 - y0) / (x1 - x0);
    let (w, h) = ((plot_w + 300.0) as u32, (plot_h + 110.0) as u32);
    let root = SVGBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (plot_area, legend_area) = root.split_horizontally(plot_w as u32 + 90);
    let mut chart = ChartBuilder::on(&plot_area)
        .caption(
            "Hoeken leg at six crank angles (body frame)",
            ("sans-serif", 15),
        )
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x [mm]")
        .y_desc("y [mm]")
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(err)?;
    let claw_curve: Vec<(f64, f64)> = claw_path.iter().map(|p| mm(p.claw_m)).collect();
    chart
        .draw_series(LineSeries::new(claw_curve, BLACK.mix(0.5).stroke_width(1)))
        .map_err(err)?;
    let (a, b) = (mm(ground[0]), mm(ground[1]));
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![a, b],
            BLACK.stroke_width(4),
        )))
        .map_err(err)?;
    let mut legend = Vec::new();
    for (k, pose) in poses.iter().enumerate() {
        let colour = Palette99::pick(k).to_rgba();
        let (c, d, claw) = (
            mm(pose.crank_tip_m),
            mm(pose.rocker_joint_m),
            mm(pose.claw_m),
        );
        for link in [vec![a, c], vec![c, d, claw], vec![b, d]] {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    link,
                    colour.stroke_width(2),
                )))
                .map_err(err)?;
        }
        chart
            .draw_series(
                [a, b, c, d]
                    .into_iter()
                    .map(|p| Circle::new(p, 3, colour.filled())),
            )
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(TriangleMarker::new(
                claw,
                6,
                colour.filled(),
            )))
            .map_err(err)?;
        legend.push((
            format!("theta3 = {:.0} deg", pose.crank_angle_rad / units::DEG),
            colour,
        ));
    }
    for (label, at) in [("A", a), ("B", b)] {
        chart
            .draw_series(std::iter::once(Text::new(
                label,
                (at.0 - 0.04 * (x1 - x0), at.1),
                ("sans-serif", 14).into_font(),
            )))
            .map_err(err)?;
    }
    let font = ("sans-serif", 12).into_font();
    for (i, (label, colour)) in legend.iter().enumerate() {
        let y = 40 + 18 * i as i32;
        legend_area
            .draw(&PathElement::new(
                vec![(6, y), (30, y)],
                colour.stroke_width(2),
            ))
            .map_err(err)?;
        legend_area
            .draw(&Text::new(label.clone(), (36, y - 6), font.clone()))
            .map_err(err)?;
    }
    let notes = [
        "A, B: body pins (ground link r4)",
        "A-C crank r3, B-D rocker r1",
        "C-D-W coupler r2, on to the claw W",
        "triangle: claw W; grey: claw path",
    ];
    for (i, note) in notes.iter().enumerate() {
        let y = 50 + 18 * (legend.len() + i) as i32;
        legend_area
            .draw(&Text::new(*note, (6, y), font.clone()))
            .map_err(err)?;
    }
    root.present().map_err(err)
}

/// One throttle valve between a pressure source and every motor unit in `units` (all at the
/// one applied pressure, as `recruitment::Bundle::evaluate_pvr` models them).
fn valve_diagram(title: &str, units: &[String]) -> Diagram {
    let mut d = Diagram {
        title: title.to_owned(),
        blocks: Vec::new(),
        edges: Vec::new(),
    };
    d.connect(
        "pressure_source",
        "source_pressure",
        "throttle_valve",
        "inlet_pressure",
        "Pa",
        Origin::External,
    );
    for unit in units {
        d.connect(
            "throttle_valve",
            "applied_pressure",
            unit,
            "pressure",
            "Pa",
            Origin::Model,
        );
        d.connect(
            unit,
            "flow",
            "throttle_valve",
            "outlet_flow",
            "m^3/s",
            Origin::Model,
        );
    }
    d
}

/// Fig. 20: hydraulics of (a) the SEMU and (b) the PVR bundle, each behind one throttle valve;
/// the PVR's motor units are read from `data/params/ch3_pvr_bundle.json`.
pub(crate) fn fig20(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let bundle: BundleParams = load_params(ctx, "bundle", "ch3_pvr_bundle.json")?;
    let units: Vec<String> = bundle.units.iter().map(|u| u.name.clone()).collect();
    ctx.note(
        "the Chapter III models are quasi-static (recruitment crate), not assemblies: the \
         diagram shows the topology they implement, one applied pressure from one throttle \
         valve to every motor unit of the bundle (units and names from ch3_pvr_bundle.json); \
         the constant-force test set-ups (c), (d) are not drawn",
    );
    write_wiring(
        ctx,
        &[
            valve_diagram("SEMU, one throttle valve", &["semu".to_owned()]),
            valve_diagram("PVR bundle, one throttle valve", &units),
        ],
    )
}

/// The Chapter IV nominal case (`ch4_tracking.json`) for `actuator` and `configuration`,
/// assembled (`coupled_sim::tracking`); the four files are recorded as inputs once per figure.
fn tracking_model(
    ctx: &mut FigureCtx,
    files: &mut Option<Ch4Files>,
    actuator: Actuator,
    configuration: PumpOperation,
) -> Result<TrackingModel, XtaskError> {
    if files.is_none() {
        *files = Some(Ch4Files {
            motor: load_params(ctx, "motor", "table3_motor.json")?,
            supply: load_params(ctx, "supply", "ch4_supply.json")?,
            bundle: load_params(ctx, "bundle", "ch4_avr_bundle.json")?,
            case: load_params(ctx, "case", "ch4_tracking.json")?,
        });
    }
    let Some(f) = files.as_ref() else {
        return Err(XtaskError::Invalid(
            "Ch. IV parameter files not loaded".to_owned(),
        ));
    };
    let params = f
        .case
        .params(
            &f.motor,
            &f.supply,
            &f.bundle,
            actuator,
            configuration,
            f.case.nominal_load_ratio,
        )
        .map_err(XtaskError::model)?;
    TrackingModel::new(&params).map_err(XtaskError::model)
}

/// The parameter files of the Chapter IV figures.
struct Ch4Files {
    motor: DcMotorParams,
    supply: SupplyParams,
    bundle: BundleParams,
    case: TrackingCase,
}

/// The note of every Chapter IV wiring figure.
const CH4_NOTE: &str = "drawn from the assembled coupled_sim::tracking model (Assembly::wires) \
    of the nominal case of ch4_tracking.json; the valves and motor units inside the tracked \
    load block (one ideal pressure-control valve per unit) are read from the model's actuator \
    parameters (origin internal)";

/// The motor units of `model`'s actuator and their muscle counts.
fn units(model: &TrackingModel) -> Vec<(String, u32)> {
    model
        .params()
        .actuator
        .units
        .iter()
        .map(|u| (u.name.clone(), u.muscle_count))
        .collect()
}

/// A unit's block name: `mu2 (2 FAM)`.
fn unit_block(name: &str, muscles: u32) -> String {
    format!("{name} ({muscles} FAM)")
}

/// Adds the inside of the tracked load block: one valve per motor unit between the
/// accumulator and the unit, every unit pulling the load.
fn expand_load(d: &mut Diagram, units: &[(String, u32)]) {
    let inner = Origin::Internal;
    for (name, muscles) in units {
        let valve = format!("valve_{name}");
        let unit = unit_block(name, *muscles);
        d.connect(
            "accumulator",
            "gauge_pressure",
            &valve,
            "supply_pressure",
            "Pa",
            inner,
        );
        d.connect(&valve, "muscle_pressure", &unit, "pressure", "Pa", inner);
        d.connect(&unit, "force", "load", "force", "N", inner);
    }
}

/// Fig. 34: (a) the SEMU and (b) the AVR bundle arrangement: the motor units of each model's
/// actuator side by side on the one hanging load.
pub(crate) fn fig34(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    ctx.note(CH4_NOTE);
    let mut files = None;
    let mut panels = Vec::new();
    for (title, actuator) in [
        ("SEMU: one muscle on the load", Actuator::Semu),
        (
            "AVR bundle: motor units in parallel on the load",
            Actuator::Avr,
        ),
    ] {
        let model = tracking_model(ctx, &mut files, actuator, PumpOperation::Continuous)?;
        let mut d = Diagram {
            title: title.to_owned(),
            blocks: vec![("load".to_owned(), Origin::Model)],
            edges: Vec::new(),
        };
        for (name, muscles) in units(&model) {
            let unit = unit_block(&name, muscles);
            d.connect(&unit, "force", "load", "force", "N", Origin::Internal);
            d.connect(
                "load",
                "position",
                &unit,
                "contraction",
                "m",
                Origin::Internal,
            );
        }
        panels.push(d);
    }
    write_wiring(ctx, &panels)
}

/// Fig. 36: hydraulic flow diagrams, (a) the SEMU with one valve, (b) the AVR bundle with one
/// valve per motor unit (continuous pump operation).
pub(crate) fn fig36(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    ctx.note(CH4_NOTE);
    let mut files = None;
    let mut panels = Vec::new();
    for (title, actuator) in [
        ("SEMU, one valve", Actuator::Semu),
        ("AVR bundle, one valve per motor unit", Actuator::Avr),
    ] {
        let model = tracking_model(ctx, &mut files, actuator, PumpOperation::Continuous)?;
        let mut d = Diagram::from_assembly(title, model.assembly());
        expand_load(&mut d, &units(&model));
        panels.push(d);
    }
    write_wiring(ctx, &panels)
}

/// Fig. 37: the electrohydraulic system with continuous pump operation (motor, pump, relief,
/// accumulator, valve, FAM, mass), the SEMU case.
pub(crate) fn fig37(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    ctx.note(CH4_NOTE);
    let model = tracking_model(ctx, &mut None, Actuator::Semu, PumpOperation::Continuous)?;
    let mut d = Diagram::from_assembly(
        "continuous pump operation (relief valve bypasses the surplus)",
        model.assembly(),
    );
    expand_load(&mut d, &units(&model));
    write_wiring(ctx, &[d])
}

/// Fig. 40: the electrohydraulic system with intermittent pump operation: the scenario's
/// pressure switch reads the accumulator and sets the motor voltage (the SEMU case).
pub(crate) fn fig40(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    ctx.note(CH4_NOTE);
    ctx.note(
        "the pressure switch is the tracking scenario's discrete logic (component `pressure_switch`, \
         hydraulics::PressureSwitch), drawn as scenario blocks in place of the external voltage",
    );
    let model = tracking_model(ctx, &mut None, Actuator::Semu, PumpOperation::Intermittent)?;
    let mut d = Diagram::from_assembly(
        "intermittent pump operation (pressure switch)",
        model.assembly(),
    );
    expand_load(&mut d, &units(&model));
    d.drop_external("motor", "voltage");
    d.connect(
        "accumulator",
        "gauge_pressure",
        "pressure_switch",
        "gauge_pressure",
        "Pa",
        Origin::Scenario,
    );
    d.connect(
        "pressure_switch",
        "voltage",
        "motor",
        "voltage",
        "V",
        Origin::Scenario,
    );
    write_wiring(ctx, &[d])
}
