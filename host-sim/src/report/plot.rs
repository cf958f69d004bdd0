//! SVG pictures of a run: the learning curve of a training and a picture of
//! a grid world with the paths taken in it.
//!
//! Both functions take plain data and write one SVG file. The learning curve
//! is drawn with `plotters` (SVG backend only: text becomes SVG `<text>`
//! elements, so no font is loaded and none needs to be installed); the world
//! picture is written by hand as SVG text.

use crate::train::curve::CurvePoint;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Why a picture could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The SVG file could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file that was to be written.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The plotting library failed while drawing.
    #[error("cannot draw {path}: {message}")]
    Draw {
        /// The file that was to be written.
        path: PathBuf,
        /// The library's description of the failure.
        message: String,
    },
    /// A cell of the world picture lies outside its grid.
    #[error("cannot draw {path}: {what} cell ({x}, {y}) is outside the {width}x{height} grid")]
    OutsideGrid {
        /// The file that was to be written.
        path: PathBuf,
        /// Which item holds the cell ("obstacle", "goal", "lair", "robot path", "object path").
        what: &'static str,
        /// Column of the cell.
        x: usize,
        /// Row of the cell.
        y: usize,
        /// Width of the grid.
        width: usize,
        /// Height of the grid.
        height: usize,
    },
}

/// A training phase's part of the curve (e.g. "level 1", "level 2",
/// "level 3", "holistic").
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseCurve {
    /// Name shown in the legend.
    pub name: String,
    /// Points of the phase, by increasing step.
    pub points: Vec<CurvePoint>,
}

/// Distinct colours for the phases, in order (repeated past the end).
const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
];

/// Size of the learning-curve picture in pixels.
const CURVE_SIZE: (u32, u32) = (960, 540);
/// Width of the legend panel at the right of the learning curve.
const LEGEND_WIDTH: u32 = 210;
/// Colour of the phase separators.
const SEPARATOR: RGBColor = RGBColor(68, 68, 68);

/// Writes the learning curve of `phases` to the SVG file `path`.
///
/// x is the step, y the correct-move ratio in 0..1. Each phase has its own
/// colour and two lines: the cumulative ratio (thick, solid) and the
/// moving-window ratio (thin, lighter). Dark grey vertical lines separate
/// the phases, and a legend at the right names every line. Points with a
/// non-finite ratio are left out; a series of one point is drawn as a dot;
/// empty phases draw nothing but keep their place in the legend and colour
/// order.
pub fn learning_curve_svg(
    path: &Path,
    title: &str,
    phases: &[PhaseCurve],
) -> Result<(), PlotError> {
    let mut svg = String::new();
    draw_curve(&mut svg, title, phases).map_err(|e| PlotError::Draw {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    write_file(path, &svg)
}

/// The colour of phase `index`.
fn phase_colour(index: usize) -> RGBColor {
    PALETTE[index % PALETTE.len()]
}

/// The step range shown on the x axis: all the points' steps, widened to a
/// non-empty range.
fn step_range(phases: &[PhaseCurve]) -> (f64, f64) {
    let mut steps = phases.iter().flat_map(|p| p.points.iter().map(|q| q.step));
    let Some(first) = steps.next() else {
        return (0.0, 1.0);
    };
    let (lo, hi) = steps.fold((first, first), |(lo, hi), s| (lo.min(s), hi.max(s)));
    if lo == hi {
        (lo as f64 - 1.0, hi as f64 + 1.0)
    } else {
        (lo as f64, hi as f64)
    }
}

/// The x positions of the separators: halfway between the last step of a
/// non-empty phase and the first step of the next non-empty one.
fn phase_boundaries(phases: &[PhaseCurve]) -> Vec<f64> {
    let spans: Vec<(u64, u64)> = phases
        .iter()
        .filter_map(|p| {
            let first = p.points.first()?.step;
            let last = p.points.last()?.step;
            Some((first, last))
        })
        .collect();
    spans
        .windows(2)
        .map(|w| (w[0].1 as f64 + w[1].0 as f64) / 2.0)
        .collect()
}

/// The finite `(step, ratio)` pairs of one series of a phase.
fn series(points: &[CurvePoint], ratio: fn(&CurvePoint) -> f64) -> Vec<(f64, f64)> {
    points
        .iter()
        .map(|p| (p.step as f64, ratio(p)))
        .filter(|(_, r)| r.is_finite())
        .collect()
}

/// The size of the dot marking a series of one point (a line of one point
/// is invisible); no dots on longer series.
fn lone_point_size(series: &[(f64, f64)]) -> u32 {
    if series.len() == 1 {
        4
    } else {
        0
    }
}

/// The grid and axes of a ratio-against-step chart spanning steps `x0..x1`.
fn draw_mesh(
    chart: &mut ChartContext<'_, SVGBackend<'_>, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    y_desc: &str,
    (x0, x1): (f64, f64),
) -> Result<(), Box<dyn std::error::Error>> {
    chart
        .configure_mesh()
        .x_desc("step")
        .y_desc(y_desc)
        // At most one label per whole step, so that no two read the same.
        .x_labels(((x1 - x0).round() as usize + 1).clamp(2, 10))
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.1}"))
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .bold_line_style(RGBColor(215, 215, 215))
        .light_line_style(RGBColor(243, 243, 243))
        .draw()?;
    Ok(())
}

/// Draws the learning curve into `svg`.
fn draw_curve(
    svg: &mut String,
    title: &str,
    phases: &[PhaseCurve],
) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::with_string(svg, CURVE_SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let (chart_area, legend_area) = root.split_horizontally(CURVE_SIZE.0 - LEGEND_WIDTH);

    let (x0, x1) = step_range(phases);
    let mut chart = ChartBuilder::on(&chart_area)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, 0.0..1.0)?;
    draw_mesh(&mut chart, "correct-move ratio", (x0, x1))?;

    let separator = SEPARATOR.stroke_width(2);
    for x in phase_boundaries(phases) {
        chart.draw_series(LineSeries::new([(x, 0.0), (x, 1.0)], separator))?;
    }

    for (i, phase) in phases.iter().enumerate() {
        let colour = phase_colour(i);
        let window = series(&phase.points, |p| p.window);
        if !window.is_empty() {
            let dot = lone_point_size(&window);
            chart.draw_series(
                LineSeries::new(window, colour.mix(0.45).stroke_width(1)).point_size(dot),
            )?;
        }
        let cumulative = series(&phase.points, |p| p.cumulative);
        if !cumulative.is_empty() {
            let dot = lone_point_size(&cumulative);
            chart
                .draw_series(LineSeries::new(cumulative, colour.stroke_width(3)).point_size(dot))?;
        }
    }

    draw_legend(&legend_area, phases)?;
    root.present()?;
    Ok(())
}

/// Draws the legend panel: per phase a thick swatch for the cumulative line
/// and a thin light one for the window line, then a note on the separators.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    phases: &[PhaseCurve],
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let text = ("sans-serif", 14).into_font().color(&BLACK);
    let mut y = 50;
    area.draw(&Text::new("legend", (10, y - 22), text.clone()))?;
    for (i, phase) in phases.iter().enumerate() {
        let colour = phase_colour(i);
        area.draw(&Rectangle::new([(10, y - 2), (40, y + 2)], colour.filled()))?;
        area.draw(&Text::new(
            format!("{} cumulative", phase.name),
            (48, y - 7),
            text.clone(),
        ))?;
        y += 20;
        area.draw(&Rectangle::new(
            [(10, y - 1), (40, y)],
            colour.mix(0.45).filled(),
        ))?;
        area.draw(&Text::new(
            format!("{} window", phase.name),
            (48, y - 7),
            text.clone(),
        ))?;
        y += 26;
    }
    if phases.len() > 1 {
        area.draw(&Rectangle::new(
            [(10, y - 1), (40, y + 1)],
            SEPARATOR.filled(),
        ))?;
        area.draw(&Text::new("phase boundary", (48, y - 7), text))?;
    }
    Ok(())
}

/// One point of a mean curve with its spread.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BandPoint {
    /// Step.
    pub step: u64,
    /// The mean, drawn as the line.
    pub mean: f64,
    /// Bottom of the band (e.g. the mean minus one standard deviation).
    pub low: f64,
    /// Top of the band (e.g. the mean plus one standard deviation).
    pub high: f64,
}

/// A named mean curve with its band (e.g. one numeric type over its seeds).
#[derive(Clone, Debug, PartialEq)]
pub struct BandSeries {
    /// Name shown in the legend.
    pub name: String,
    /// Points by increasing step.
    pub points: Vec<BandPoint>,
}

/// One chart of [`band_curves_svg`]: a y-axis description and its series.
#[derive(Clone, Debug, PartialEq)]
pub struct BandPanel {
    /// What the y axis shows (a ratio in 0..1).
    pub y_desc: String,
    /// The series, one colour each (the same colour in every panel).
    pub series: Vec<BandSeries>,
}

/// Writes `panels`, stacked, to the SVG file `path`: in each, every series is
/// a line (its mean) over a light band of the same colour (low to high), x
/// the step and y a ratio in 0..1. Series `i` has colour `i` in every panel,
/// and one legend at the right names them. Non-finite points are left out.
pub fn band_curves_svg(path: &Path, title: &str, panels: &[BandPanel]) -> Result<(), PlotError> {
    let mut svg = String::new();
    draw_bands(&mut svg, title, panels).map_err(|e| PlotError::Draw {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    write_file(path, &svg)
}

/// Height of one panel of [`band_curves_svg`] in pixels.
const BAND_PANEL_HEIGHT: u32 = 380;

/// Draws the stacked band charts into `svg`.
fn draw_bands(
    svg: &mut String,
    title: &str,
    panels: &[BandPanel],
) -> Result<(), Box<dyn std::error::Error>> {
    let size = (
        CURVE_SIZE.0,
        40 + BAND_PANEL_HEIGHT * panels.len().max(1) as u32,
    );
    let root = SVGBackend::with_string(svg, size).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 22))?;
    let (charts, legend) = root.split_horizontally(CURVE_SIZE.0 - LEGEND_WIDTH);
    let finite = |p: &&BandPoint| p.mean.is_finite() && p.low.is_finite() && p.high.is_finite();
    let steps = || {
        panels
            .iter()
            .flat_map(|panel| &panel.series)
            .flat_map(|s| s.points.iter().map(|p| p.step))
    };
    let (x0, x1) = match (steps().min(), steps().max()) {
        (Some(lo), Some(hi)) if lo < hi => (lo as f64, hi as f64),
        (Some(lo), _) => (lo as f64 - 1.0, lo as f64 + 1.0),
        _ => (0.0, 1.0),
    };
    for (panel, area) in panels.iter().zip(charts.split_evenly((panels.len(), 1))) {
        let mut chart = ChartBuilder::on(&area)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, 0.0..1.0)?;
        draw_mesh(&mut chart, &panel.y_desc, (x0, x1))?;
        for (i, series) in panel.series.iter().enumerate() {
            let colour = phase_colour(i);
            let points: Vec<&BandPoint> = series.points.iter().filter(finite).collect();
            let band: Vec<(f64, f64)> = points
                .iter()
                .map(|p| (p.step as f64, p.high))
                .chain(points.iter().rev().map(|p| (p.step as f64, p.low)))
                .collect();
            if band.len() > 2 {
                chart.draw_series(std::iter::once(Polygon::new(band, colour.mix(0.15))))?;
            }
            let line: Vec<(f64, f64)> = points.iter().map(|p| (p.step as f64, p.mean)).collect();
            let dot = lone_point_size(&line);
            chart.draw_series(LineSeries::new(line, colour.stroke_width(2)).point_size(dot))?;
        }
    }
    let text = ("sans-serif", 14).into_font().color(&BLACK);
    let names = panels.first().map_or(&[][..], |p| &p.series[..]);
    let mut y = 50;
    legend.draw(&Text::new("legend", (10, y - 22), text.clone()))?;
    for (i, series) in names.iter().enumerate() {
        let colour = phase_colour(i);
        legend.draw(&Rectangle::new(
            [(10, y - 6), (40, y + 6)],
            colour.mix(0.15).filled(),
        ))?;
        legend.draw(&Rectangle::new([(10, y - 1), (40, y + 1)], colour.filled()))?;
        legend.draw(&Text::new(series.name.clone(), (48, y - 7), text.clone()))?;
        y += 24;
    }
    root.present()?;
    Ok(())
}

/// A grid-world picture: the grid, its obstacles, the goal and the lair, and
/// the paths of the robot and of the object it moves.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WorldPicture {
    /// Columns of the grid.
    pub width: usize,
    /// Rows of the grid.
    pub height: usize,
    /// Obstacle cells as `(x, y)`; `y = 0` is the top row.
    pub obstacles: Vec<(usize, usize)>,
    /// The goal cell, drawn with the label "G".
    pub goal: (usize, usize),
    /// The lair cell, drawn with the label "L".
    pub lair: (usize, usize),
    /// Cells visited by the robot, in order.
    pub robot_path: Vec<(usize, usize)>,
    /// Cells visited by the object, in order.
    pub object_path: Vec<(usize, usize)>,
    /// Title above the grid.
    pub title: String,
}

/// Side of one grid cell in pixels.
const CELL: usize = 24;
/// Space around the grid in pixels.
const MARGIN: usize = 12;
/// Height of the title band above the grid.
const TITLE_BAND: usize = 34;
/// Height of the legend band below the grid.
const LEGEND_BAND: usize = 58;
/// Colour of the robot and its path (here and in the replay page).
pub const ROBOT_COLOUR: &str = "#1f77b4";
/// Colour of the object and its path.
pub const OBJECT_COLOUR: &str = "#ff7f0e";
/// Colour of the obstacles.
pub const OBSTACLE_COLOUR: &str = "#333";
/// Fill of the goal cell.
pub const GOAL_COLOUR: &str = "#8fd18f";
/// Fill of the lair cell.
pub const LAIR_COLOUR: &str = "#f29b9b";

/// Writes `picture` to the SVG file `path`.
///
/// Each cell is 24 px; obstacles are dark, the goal (green, "G") and the
/// lair (red, "L") are marked and labelled. The robot path is a blue
/// polyline through the cell centres with a dot on every cell, a hollow
/// circle at its start and a filled square at its end; the object path is an
/// orange polyline, shifted a few pixels so that both stay visible where they
/// overlap, with small square markers and the same start and end marks. A
/// path of one cell shows only its marks; an empty one shows nothing. Every
/// cell must lie inside the grid, else [`PlotError::OutsideGrid`].
pub fn world_svg(path: &Path, picture: &WorldPicture) -> Result<(), PlotError> {
    check_cells(path, picture)?;
    let svg = world_svg_text(picture);
    write_file(path, &svg)
}

/// Checks that every cell of `picture` lies inside its grid.
fn check_cells(path: &Path, picture: &WorldPicture) -> Result<(), PlotError> {
    let items: [(&'static str, &[(usize, usize)]); 5] = [
        ("obstacle", &picture.obstacles),
        ("goal", std::slice::from_ref(&picture.goal)),
        ("lair", std::slice::from_ref(&picture.lair)),
        ("robot path", &picture.robot_path),
        ("object path", &picture.object_path),
    ];
    for (what, cells) in items {
        if let Some(&(x, y)) = cells
            .iter()
            .find(|&&(x, y)| x >= picture.width || y >= picture.height)
        {
            return Err(PlotError::OutsideGrid {
                path: path.to_path_buf(),
                what,
                x,
                y,
                width: picture.width,
                height: picture.height,
            });
        }
    }
    Ok(())
}

/// Escapes `text` for use in SVG character data and attribute values.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// The SVG text of `picture`; its cells are known to be inside the grid.
/// Where a world picture's grid sits on its canvas.
struct Layout {
    left: usize,
    top: usize,
    grid_w: usize,
    grid_h: usize,
}

impl Layout {
    /// The top-left pixel of `cell`.
    fn corner(&self, (x, y): (usize, usize)) -> (usize, usize) {
        (self.left + x * CELL, self.top + y * CELL)
    }

    /// The centre pixel of `cell`.
    fn centre(&self, (x, y): (usize, usize)) -> (usize, usize) {
        let (cx, cy) = self.corner((x, y));
        (cx + CELL / 2, cy + CELL / 2)
    }
}

fn world_svg_text(picture: &WorldPicture) -> String {
    let grid_w = picture.width * CELL;
    let grid_h = picture.height * CELL;
    // Wide enough for the title and the legend even on a small grid.
    let width = (grid_w + 2 * MARGIN).max(420);
    let height = TITLE_BAND + grid_h + LEGEND_BAND + MARGIN;
    let at = Layout {
        left: (width - grid_w) / 2,
        top: TITLE_BAND,
        grid_w,
        grid_h,
    };
    let mut s = String::new();
    // `write!` into a `String` cannot fail; the results are ignored here and below.
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="sans-serif">"#
    );
    let _ = writeln!(
        s,
        r#"<rect width="{width}" height="{height}" fill="white"/>"#
    );
    let _ = writeln!(
        s,
        r#"<text x="{}" y="24" font-size="18" text-anchor="middle">{}</text>"#,
        width / 2,
        escape(&picture.title)
    );
    grid_svg(&mut s, &at, picture);
    features_svg(&mut s, &at, picture);
    paths_svg(&mut s, &at, picture);
    labels_svg(&mut s, &at, picture);
    legend_svg(&mut s, &at);
    let _ = writeln!(s, "</svg>");
    s
}

/// The grid's background and cell lines.
fn grid_svg(s: &mut String, at: &Layout, picture: &WorldPicture) {
    let Layout {
        left,
        top,
        grid_w,
        grid_h,
    } = *at;
    let _ = writeln!(
        s,
        r##"<rect x="{left}" y="{top}" width="{grid_w}" height="{grid_h}" fill="#fafafa" stroke="#999" stroke-width="1"/>"##
    );
    let _ = writeln!(s, r##"<g stroke="#ddd" stroke-width="1">"##);
    for i in 1..picture.width {
        let x = left + i * CELL;
        let _ = writeln!(
            s,
            r#"<line x1="{x}" y1="{top}" x2="{x}" y2="{}"/>"#,
            top + grid_h
        );
    }
    for j in 1..picture.height {
        let y = top + j * CELL;
        let _ = writeln!(
            s,
            r#"<line x1="{left}" y1="{y}" x2="{}" y2="{y}"/>"#,
            left + grid_w
        );
    }
    let _ = writeln!(s, "</g>");
}

/// The obstacles, the goal and the lair.
fn features_svg(s: &mut String, at: &Layout, picture: &WorldPicture) {
    let _ = writeln!(s, r#"<g fill="{OBSTACLE_COLOUR}">"#);
    for &cell in &picture.obstacles {
        let (x, y) = at.corner(cell);
        let _ = writeln!(
            s,
            r#"<rect x="{x}" y="{y}" width="{CELL}" height="{CELL}"/>"#
        );
    }
    let _ = writeln!(s, "</g>");

    // Goal and lair.
    for (cell, fill) in [(picture.goal, GOAL_COLOUR), (picture.lair, LAIR_COLOUR)] {
        let (x, y) = at.corner(cell);
        let _ = writeln!(
            s,
            r##"<rect x="{}" y="{}" width="{}" height="{}" fill="{fill}" stroke="#333" stroke-width="1.5"/>"##,
            x + 1,
            y + 1,
            CELL - 2,
            CELL - 2
        );
    }
}

/// The object's path shifted down-right, the robot's up-left.
fn paths_svg(s: &mut String, at: &Layout, picture: &WorldPicture) {
    let shift = |(x, y): (usize, usize), d: isize| {
        let (cx, cy) = at.centre((x, y));
        (cx as isize + d, cy as isize + d)
    };
    for (cells, colour, d, square_markers) in [
        (&picture.object_path, OBJECT_COLOUR, 3, true),
        (&picture.robot_path, ROBOT_COLOUR, -3, false),
    ] {
        path_svg(s, cells, colour, square_markers, |c| shift(c, d));
    }
}

/// The goal and lair labels, last and with a white halo, so that no path
/// hides them.
fn labels_svg(s: &mut String, at: &Layout, picture: &WorldPicture) {
    for (cell, label) in [(picture.goal, "G"), (picture.lair, "L")] {
        let (cx, cy) = at.centre(cell);
        let _ = writeln!(
            s,
            r#"<text x="{cx}" y="{}" font-size="15" font-weight="bold" text-anchor="middle" stroke="white" stroke-width="3" paint-order="stroke">{label}</text>"#,
            cy + 5
        );
    }
}

/// The legend below the grid.
fn legend_svg(s: &mut String, at: &Layout) {
    let ly = at.top + at.grid_h + 22;
    let lx = MARGIN as isize + 4;
    legend_entry(s, lx, ly, ROBOT_COLOUR, false, "robot path");
    legend_entry(s, lx + 130, ly, OBJECT_COLOUR, true, "object path");
    let ly2 = ly as isize + 22;
    let _ = writeln!(
        s,
        r##"<circle cx="{}" cy="{ly2}" r="6" fill="white" stroke="#333" stroke-width="2"/>"##,
        lx + 10
    );
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" font-size="13">start</text>"#,
        lx + 24,
        ly2 + 4
    );
    let _ = writeln!(
        s,
        r##"<rect x="{}" y="{}" width="11" height="11" fill="#333"/>"##,
        lx + 130 + 5,
        ly2 - 5
    );
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" font-size="13">end</text>"#,
        lx + 130 + 24,
        ly2 + 4
    );
}

/// Appends one path: its polyline (two cells or more), a marker on every
/// cell, a hollow circle at the start and a filled square at the end.
fn path_svg(
    s: &mut String,
    cells: &[(usize, usize)],
    colour: &str,
    square_markers: bool,
    at: impl Fn((usize, usize)) -> (isize, isize),
) {
    let (Some(&first), Some(&last)) = (cells.first(), cells.last()) else {
        return;
    };
    if cells.len() > 1 {
        let points: Vec<String> = cells
            .iter()
            .map(|&c| {
                let (x, y) = at(c);
                format!("{x},{y}")
            })
            .collect();
        let _ = writeln!(
            s,
            r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="2.5" stroke-linejoin="round" stroke-opacity="0.85"/>"#,
            points.join(" ")
        );
    }
    let _ = writeln!(s, r#"<g fill="{colour}">"#);
    for &c in cells {
        let (x, y) = at(c);
        if square_markers {
            let _ = writeln!(
                s,
                r#"<rect x="{}" y="{}" width="5" height="5"/>"#,
                x - 2,
                y - 2
            );
        } else {
            let _ = writeln!(s, r#"<circle cx="{x}" cy="{y}" r="2.5"/>"#);
        }
    }
    let _ = writeln!(s, "</g>");
    let (x, y) = at(first);
    let _ = writeln!(
        s,
        r#"<circle cx="{x}" cy="{y}" r="6" fill="white" fill-opacity="0.6" stroke="{colour}" stroke-width="2"/>"#
    );
    let (x, y) = at(last);
    let _ = writeln!(
        s,
        r##"<rect x="{}" y="{}" width="11" height="11" fill="{colour}" stroke="#333" stroke-width="1"/>"##,
        x - 5,
        y - 5
    );
}

/// Appends one legend entry: a short line with a marker, then its label.
fn legend_entry(s: &mut String, x: isize, y: usize, colour: &str, square: bool, label: &str) {
    let _ = writeln!(
        s,
        r#"<line x1="{x}" y1="{y}" x2="{}" y2="{y}" stroke="{colour}" stroke-width="2.5"/>"#,
        x + 20
    );
    if square {
        let _ = writeln!(
            s,
            r#"<rect x="{}" y="{}" width="5" height="5" fill="{colour}"/>"#,
            x + 8,
            y - 2
        );
    } else {
        let _ = writeln!(
            s,
            r#"<circle cx="{}" cy="{y}" r="2.5" fill="{colour}"/>"#,
            x + 10
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" font-size="13">{}</text>"#,
        x + 26,
        y + 4,
        escape(label)
    );
}

/// Writes `svg` to `path`, atomically.
fn write_file(path: &Path, svg: &str) -> Result<(), PlotError> {
    crate::output::write_atomic(path, svg.as_bytes()).map_err(|source| PlotError::Write {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A directory for the test's files: `PLOT_KEEP_DIR` if set (the files
    /// are kept there), else a fresh one under the system temp directory.
    fn out_dir(test: &str) -> (PathBuf, bool) {
        if let Some(dir) = std::env::var_os("PLOT_KEEP_DIR") {
            let dir = PathBuf::from(dir);
            std::fs::create_dir_all(&dir).unwrap();
            return (dir, true);
        }
        let dir = std::env::temp_dir().join(format!("host-sim-plot-{}-{test}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        (dir, false)
    }

    /// Removes the test's directory unless it is kept.
    fn done(dir: PathBuf, keep: bool) {
        if !keep {
            std::fs::remove_dir_all(dir).unwrap();
        }
    }

    fn count(svg: &str, tag: &str) -> usize {
        svg.matches(&format!("<{tag} ")).count()
    }

    fn assert_svg(svg: &str) {
        let head = svg.trim_start();
        assert!(
            head.starts_with("<svg") || head.starts_with("<?xml"),
            "{head:.60}"
        );
        assert!(svg.trim_end().ends_with("</svg>"));
    }

    /// Four phases of a curve that rises, as a training would.
    fn phases() -> Vec<PhaseCurve> {
        let names = ["level 1", "level 2", "level 3", "holistic"];
        let mut step = 0;
        names
            .iter()
            .enumerate()
            .map(|(k, name)| {
                let mut right = 0.0;
                let points = (1..=50)
                    .map(|i| {
                        step += 20;
                        let level = 0.35 + 0.15 * k as f64 + 0.3 * (i as f64 / 50.0);
                        let wobble = 0.08 * ((step as f64) / 37.0).sin();
                        let window = (level + wobble).clamp(0.0, 1.0);
                        right += window;
                        CurvePoint {
                            step,
                            cumulative: right / i as f64,
                            window,
                        }
                    })
                    .collect();
                PhaseCurve {
                    name: (*name).to_string(),
                    points,
                }
            })
            .collect()
    }

    /// The trimmed contents of the `<text>` elements of `svg`.
    fn texts(svg: &str) -> Vec<String> {
        svg.split("<text")
            .skip(1)
            .filter_map(|e| {
                let body = &e[e.find('>')? + 1..];
                Some(body[..body.find("</text>")?].trim().to_string())
            })
            .collect()
    }

    /// The polylines of `svg` drawn with `stroke` (upper-case hex colour)
    /// and `width`.
    fn polylines(svg: &str, stroke: &str, width: &str) -> usize {
        svg.split("<polyline ")
            .skip(1)
            .map(|e| &e[..e.find('>').unwrap_or(e.len())])
            .filter(|e| {
                e.contains(&format!("stroke=\"{stroke}\""))
                    && e.contains(&format!("stroke-width=\"{width}\""))
            })
            .count()
    }

    fn hex(c: RGBColor) -> String {
        format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
    }

    #[test]
    fn plot_curve_is_svg_with_two_lines_per_phase_and_separators() {
        let (dir, keep) = out_dir("curve");
        let file = dir.join("learning_curve.svg");
        let phases = phases();
        learning_curve_svg(&file, "Robot training & <test>", &phases).unwrap();
        let svg = std::fs::read_to_string(&file).unwrap();
        assert_svg(&svg);
        let texts = texts(&svg);
        let has = |t: &str| texts.iter().any(|x| x == t);
        assert!(has("Robot training &amp; &lt;test&gt;"), "{texts:?}");
        assert!(has("step") && has("correct-move ratio"), "{texts:?}");
        for (i, phase) in phases.iter().enumerate() {
            assert!(has(&format!("{} cumulative", phase.name)), "{texts:?}");
            assert!(has(&format!("{} window", phase.name)), "{texts:?}");
            let colour = hex(phase_colour(i));
            assert_eq!(polylines(&svg, &colour, "3"), 1, "cumulative {i}");
            assert_eq!(polylines(&svg, &colour, "1"), 1, "window {i}");
        }
        assert_eq!(polylines(&svg, &hex(SEPARATOR), "2"), phases.len() - 1);
        // All the rest are the axes and their ticks.
        let axes = polylines(&svg, "#000000", "1");
        assert_eq!(
            count(&svg, "polyline"),
            2 * phases.len() + phases.len() - 1 + axes
        );
        done(dir, keep);
    }

    #[test]
    fn plot_curve_without_phases_or_points_does_not_panic() {
        let (dir, keep) = out_dir("curve_empty");
        for (name, phases) in [
            ("none.svg", Vec::new()),
            (
                "empty.svg",
                vec![PhaseCurve {
                    name: "level 1".into(),
                    points: Vec::new(),
                }],
            ),
            (
                "single.svg",
                vec![PhaseCurve {
                    name: "level 1".into(),
                    points: vec![CurvePoint {
                        step: 7,
                        cumulative: f64::NAN,
                        window: 0.5,
                    }],
                }],
            ),
        ] {
            let file = dir.join(name);
            learning_curve_svg(&file, "empty", &phases).unwrap();
            let svg = std::fs::read_to_string(&file).unwrap();
            assert_svg(&svg);
            assert!(texts(&svg).iter().any(|t| t == "empty"));
            assert_eq!(polylines(&svg, &hex(SEPARATOR), "2"), 0);
        }
        done(dir, keep);
    }

    #[test]
    fn plot_curve_separators_only_between_non_empty_phases() {
        let mut phases = phases();
        phases.insert(
            1,
            PhaseCurve {
                name: "skipped".into(),
                points: Vec::new(),
            },
        );
        let b = phase_boundaries(&phases);
        assert_eq!(b, vec![1010.0, 2010.0, 3010.0]);
    }

    fn picture() -> WorldPicture {
        WorldPicture {
            width: 10,
            height: 6,
            obstacles: vec![(3, 0), (3, 1), (3, 2), (6, 3), (6, 4), (6, 5), (0, 5)],
            goal: (9, 0),
            lair: (0, 0),
            robot_path: vec![
                (1, 4),
                (2, 4),
                (3, 4),
                (4, 4),
                (4, 3),
                (5, 3),
                (5, 2),
                (6, 2),
                (7, 2),
                (8, 2),
                (8, 1),
            ],
            object_path: vec![
                (2, 3),
                (3, 3),
                (4, 3),
                (4, 2),
                (5, 2),
                (6, 2),
                (7, 2),
                (8, 2),
                (9, 2),
                (9, 1),
                (9, 0),
            ],
            title: "World <7> & robot".into(),
        }
    }

    #[test]
    fn plot_world_is_svg_with_two_polylines() {
        let (dir, keep) = out_dir("world");
        let file = dir.join("world.svg");
        let p = picture();
        world_svg(&file, &p).unwrap();
        let svg = std::fs::read_to_string(&file).unwrap();
        assert_svg(&svg);
        assert!(svg.contains(">World &lt;7&gt; &amp; robot<"));
        assert_eq!(count(&svg, "polyline"), 2);
        assert!(svg.contains(">G<") && svg.contains(">L<"));
        // Background, grid frame, obstacles, goal, lair, object markers and
        // end, robot end, legend square and end mark.
        let rects = 2 + p.obstacles.len() + 2 + p.object_path.len() + 1 + 1 + 2;
        assert_eq!(count(&svg, "rect"), rects);
        done(dir, keep);
    }

    #[test]
    fn plot_world_with_empty_or_single_paths_does_not_panic() {
        let (dir, keep) = out_dir("world_empty");
        let mut p = picture();
        p.robot_path.clear();
        p.object_path.truncate(1);
        p.obstacles.clear();
        let file = dir.join("world_empty.svg");
        world_svg(&file, &p).unwrap();
        let svg = std::fs::read_to_string(&file).unwrap();
        assert_svg(&svg);
        assert_eq!(count(&svg, "polyline"), 0);
        done(dir, keep);
    }

    #[test]
    fn plot_world_cell_outside_grid_is_an_error() {
        let mut p = picture();
        p.robot_path.push((10, 2));
        let file = std::env::temp_dir().join("host-sim-plot-never-written.svg");
        let err = world_svg(&file, &p).unwrap_err();
        assert!(matches!(
            err,
            PlotError::OutsideGrid {
                what: "robot path",
                x: 10,
                y: 2,
                ..
            }
        ));
        assert!(!file.exists());
    }

    #[test]
    fn plot_unwritable_path_is_an_error() {
        let dir =
            std::env::temp_dir().join(format!("host-sim-plot-{}-missing/none", std::process::id()));
        let file = dir.join("x.svg");
        let err = learning_curve_svg(&file, "t", &phases()).unwrap_err();
        assert!(matches!(&err, PlotError::Write { path, .. } if *path == file));
        assert!(err.to_string().contains("x.svg"));
        let err = world_svg(&file, &picture()).unwrap_err();
        assert!(matches!(&err, PlotError::Write { path, .. } if *path == file));
    }

    #[test]
    fn plot_band_curves_draw_a_line_and_a_band_per_series() {
        let (dir, keep) = out_dir("bands");
        let file = dir.join("bands.svg");
        let series = |name: &str, level: f64| BandSeries {
            name: name.into(),
            points: (1..=40)
                .map(|i| BandPoint {
                    step: i * 100,
                    mean: level * i as f64 / 40.0,
                    low: level * i as f64 / 50.0,
                    high: (level * i as f64 / 35.0).min(1.0),
                })
                .collect(),
        };
        let panel = |y: &str| BandPanel {
            y_desc: y.into(),
            series: vec![series("i16f16", 0.9), series("f64", 0.95)],
        };
        band_curves_svg(&file, "bands", &[panel("window"), panel("cumulative")]).unwrap();
        let svg = std::fs::read_to_string(&file).unwrap();
        assert_svg(&svg);
        assert_eq!(count(&svg, "polygon"), 4, "one band per series and panel");
        for text in ["i16f16", "f64", "window", "cumulative", "bands"] {
            assert!(svg.contains(text), "{text}");
        }
        done(dir, keep);
    }
}
