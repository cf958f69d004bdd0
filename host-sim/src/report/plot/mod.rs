//! SVG pictures of a run: the learning curve of a training, mean curves
//! with bands (a comparison's), and a picture of a grid world with the
//! paths taken in it.
//!
//! Each function takes plain data and writes one SVG file. The curves are
//! drawn with `plotters` (SVG backend only: text becomes SVG `<text>`
//! elements, so no font is loaded and none needs to be installed); the world
//! picture is written by hand as SVG text. Labels that could collide are
//! laid out with an estimate of their width.

use crate::env::world::Cells;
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
/// "level 3", "operation").
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseCurve {
    /// Name shown at the phase's start, above the chart.
    pub name: String,
    /// Points of the phase, by increasing step.
    pub points: Vec<CurvePoint>,
    /// The step the phase ended at: the steps of this phase and all before it.
    pub end_step: u64,
    /// The correct-move ratio of the controller frozen at the phase's end;
    /// `None`: not measured.
    pub exploit_ratio: Option<f64>,
}

/// What [`learning_curve_svg`] draws: the phases, and what the legend says
/// their lines count.
#[derive(Clone, Debug, PartialEq)]
pub struct LearningCurve {
    /// Title above the chart.
    pub title: String,
    /// The phases, in order.
    pub phases: Vec<PhaseCurve>,
    /// Moves in the window of the window ratio.
    pub window: usize,
    /// Cycles of each frozen evaluation.
    pub exploit_cycles: u64,
}

/// Distinct colours for phases and series, in order (repeated past the end).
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

/// Width of the curve pictures in pixels.
const CURVE_WIDTH: u32 = 960;
/// Height of the title band of a curve picture.
const CURVE_TITLE_HEIGHT: u32 = 40;
/// Height of one chart of the learning curve, its axis labels included.
const CURVE_CHART_HEIGHT: u32 = 380;
/// Space around a chart.
const CHART_MARGIN: u32 = 12;
/// Space at the right of a learning-curve chart: half its last x label.
const CHART_RIGHT_MARGIN: u32 = 32;
/// Width of the y-axis labels and description.
const Y_LABEL_AREA: u32 = 64;
/// Height of the x-axis labels and description.
const X_LABEL_AREA: u32 = 45;
/// Height of a chart's caption band, when it has a caption.
const CAPTION_HEIGHT: u32 = 22;
/// Height of one row of phase names above a chart.
const LABEL_ROW: i32 = 18;
/// Font size of phase names, marker values and legends.
const LABEL_FONT: u32 = 14;
/// Height of one legend row.
const LEGEND_ROW: u32 = 22;
/// Rows of the learning curve's legend: the phases' colours, the two
/// lines, the exploit marker and (with two phases or more) the phase boundary.
const CURVE_LEGEND_ROWS: u32 = 5;
/// Width of the legend panel at the right of the band curves.
const LEGEND_WIDTH: u32 = 210;
/// The first phases get a zoomed chart of their own when they end before
/// this share of the steps (modular shaping: about a tenth).
const ZOOM_BELOW: f64 = 0.3;
/// Colour of the phase boundaries.
const SEPARATOR: RGBColor = RGBColor(68, 68, 68);
/// Colour of the legend's line samples that stand for every phase's colour.
const NEUTRAL: RGBColor = RGBColor(90, 90, 90);

/// Writes the learning curve `curve` to the SVG file `path`.
///
/// x is the step, y the correct-move ratio, its range fitted to the data.
/// Each phase has its own colour and two lines: the cumulative ratio
/// (thick) and the window ratio (thin, lighter), and a diamond at its end
/// marking the frozen exploit ratio, its value beside it. Dark grey vertical
/// lines mark where a phase begins, its name above the chart. When the first
/// phases are a small part of the run (modular shaping), a second chart
/// shows them zoomed. A legend below says what every line counts. Points
/// with a non-finite ratio are left out; a series of one point is drawn as a
/// dot; empty phases draw no line but keep their colour.
pub fn learning_curve_svg(path: &Path, curve: &LearningCurve) -> Result<(), PlotError> {
    let mut svg = String::new();
    draw_curve(&mut svg, curve).map_err(|e| PlotError::Draw {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    write_file(path, &svg)
}

/// Colour `index` of the palette: of a phase, or of a series of band curves.
fn palette_colour(index: usize) -> RGBColor {
    PALETTE[index % PALETTE.len()]
}

/// The step range of the whole run: from 0 to the last phase's end or
/// point, widened to a non-empty range.
fn step_range(phases: &[PhaseCurve]) -> (f64, f64) {
    let last = phases
        .iter()
        .flat_map(|p| p.points.iter().map(|q| q.step).chain([p.end_step]))
        .max()
        .unwrap_or(0);
    (0.0, last.max(1) as f64)
}

/// The step range of the zoomed chart: the phases before the last, and a
/// little of the last, when they end early in `whole`; else `None`.
fn zoomed_range(phases: &[PhaseCurve], (x0, x1): (f64, f64)) -> Option<(f64, f64)> {
    let [.., before_last, _] = phases else {
        return None;
    };
    let end = before_last.end_step as f64;
    (end > x0 && end < x0 + ZOOM_BELOW * (x1 - x0)).then_some((x0, end + 0.08 * (end - x0)))
}

/// The step each phase starts at: where the one before it ended.
fn phase_starts(phases: &[PhaseCurve]) -> impl Iterator<Item = u64> + '_ {
    std::iter::once(0).chain(phases.iter().map(|p| p.end_step))
}

/// The y range shown for `values`: their span with a margin (8% of it, at
/// least 0.01) on each side, within `limits`; `limits` when none is finite.
fn fitted_range(values: impl IntoIterator<Item = f64>, limits: (f64, f64)) -> (f64, f64) {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return limits;
    }
    // Values beyond the limits are drawn at the edge, so the range stays
    // ordered however far outside they lie.
    let (lo, hi) = (lo.clamp(limits.0, limits.1), hi.clamp(limits.0, limits.1));
    let margin = (0.08 * (hi - lo)).max(0.01);
    ((lo - margin).max(limits.0), (hi + margin).min(limits.1))
}

/// Decimals that tell apart the tick labels of about 8 ticks over `span`.
fn tick_decimals(span: f64) -> usize {
    (-(span / 8.0).log10()).ceil().clamp(1.0, 4.0) as usize
}

/// `value` with `decimals` decimals, and no sign on a zero (a tick a hair
/// below zero would read "-0.0").
fn tick_label(value: f64, decimals: usize) -> String {
    let text = format!("{value:.decimals$}");
    match text.strip_prefix('-') {
        Some(digits) if digits.chars().all(|c| c == '0' || c == '.') => digits.to_string(),
        _ => text,
    }
}

/// The finite `(step, ratio)` pairs of one series of a phase, within `steps`.
fn series(
    points: &[CurvePoint],
    ratio: fn(&CurvePoint) -> f64,
    (x0, x1): (f64, f64),
) -> Vec<(f64, f64)> {
    points
        .iter()
        .map(|p| (p.step as f64, ratio(p)))
        .filter(|&(x, r)| r.is_finite() && (x0..=x1).contains(&x))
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

/// The grid and axes of a chart against step spanning steps `x0..x1`,
/// its y labels with `y_decimals` decimals.
fn draw_mesh(
    chart: &mut ChartContext<'_, SVGBackend<'_>, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    y_desc: &str,
    (x0, x1): (f64, f64),
    y_decimals: usize,
) -> Result<(), Box<dyn std::error::Error>> {
    chart
        .configure_mesh()
        .x_desc("step")
        .y_desc(y_desc)
        // At most one label per whole step, so that no two read the same.
        .x_labels(((x1 - x0).round() as usize + 1).clamp(2, 10))
        .y_labels(8)
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| tick_label(*v, y_decimals))
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .bold_line_style(RGBColor(215, 215, 215))
        .light_line_style(RGBColor(243, 243, 243))
        .draw()?;
    Ok(())
}

/// A label's box in pixels, to keep labels from overlapping.
#[derive(Clone, Copy, Debug, PartialEq)]
struct LabelBox {
    left: i32,
    top: i32,
    width: i32,
    height: i32,
}

impl LabelBox {
    /// The box of `text` at `font` pixels with its top-left corner at `(left, top)`.
    fn of(text: &str, font: u32, (left, top): (i32, i32)) -> Self {
        // About the mean advance of a sans-serif font, a little generous.
        let width = (text.chars().count() as f64 * font as f64 * 0.6).ceil() as i32;
        LabelBox {
            left,
            top,
            width,
            height: font as i32 + 2,
        }
    }

    fn moved(self, dy: i32) -> Self {
        LabelBox {
            top: self.top + dy,
            ..self
        }
    }

    fn overlaps(&self, other: &LabelBox) -> bool {
        const GAP: i32 = 3;
        self.left < other.left + other.width + GAP
            && other.left < self.left + self.width + GAP
            && self.top < other.top + other.height
            && other.top < self.top + self.height
    }
}

/// The first of `want` moved by each of `offsets` that overlaps none of
/// `placed` (`want` itself when all do); it is added to `placed`.
fn place(placed: &mut Vec<LabelBox>, want: LabelBox, offsets: &[i32]) -> LabelBox {
    let free = offsets
        .iter()
        .map(|&dy| want.moved(dy))
        .find(|b| placed.iter().all(|p| !p.overlaps(b)))
        .unwrap_or(want);
    placed.push(free);
    free
}

/// One chart of the learning curve: its step range and caption.
struct CurveChart {
    steps: (f64, f64),
    caption: Option<String>,
}

/// The charts of `curve`: the whole run, and its first phases zoomed when
/// they are a small part of it.
fn curve_charts(curve: &LearningCurve) -> Vec<CurveChart> {
    let whole = step_range(&curve.phases);
    match zoomed_range(&curve.phases, whole) {
        None => vec![CurveChart {
            steps: whole,
            caption: None,
        }],
        Some(zoom) => vec![
            CurveChart {
                steps: whole,
                caption: Some("the whole run".into()),
            },
            CurveChart {
                steps: zoom,
                caption: Some(format!(
                    "zoomed: steps {:.0} to {:.0}, the phases before {}",
                    zoom.0,
                    zoom.1,
                    curve.phases.last().map_or("", |p| &p.name)
                )),
            },
        ],
    }
}

/// A phase name above a chart: its phase, its box, and the x of the
/// boundary line it hangs on (`None` for the chart's left edge).
struct PhaseName {
    phase: usize,
    at: LabelBox,
    boundary: Option<i32>,
}

/// Where the names of the phases that `steps` shows go, in rows above a
/// chart whose plot spans `plot_x` pixels and whose top is `plot_top`.
fn phase_names(
    phases: &[PhaseCurve],
    (x0, x1): (f64, f64),
    plot_x: (i32, i32),
    plot_top: i32,
) -> Vec<PhaseName> {
    let to_px =
        |step: f64| plot_x.0 + ((step - x0) / (x1 - x0) * (plot_x.1 - plot_x.0) as f64) as i32;
    let rows: Vec<i32> = (0..phases.len() as i32).map(|r| -r * LABEL_ROW).collect();
    let mut placed = Vec::new();
    phases
        .iter()
        .zip(phase_starts(phases))
        .enumerate()
        .filter(|(_, (phase, start))| (*start as f64) < x1 && phase.end_step as f64 > x0)
        .map(|(i, (phase, start))| {
            let boundary = (start as f64 > x0).then(|| to_px(start as f64));
            let x = boundary.unwrap_or(plot_x.0) + 4;
            let want = LabelBox::of(&phase.name, LABEL_FONT, (x, plot_top - LABEL_ROW));
            // Inside the chart's width even for a phase that starts at its right edge.
            let want = LabelBox {
                left: want.left.min(plot_x.1 - want.width),
                ..want
            };
            PhaseName {
                phase: i,
                at: place(&mut placed, want, &rows),
                boundary,
            }
        })
        .collect()
}

/// Draws the learning curve into `svg`.
fn draw_curve(svg: &mut String, curve: &LearningCurve) -> Result<(), Box<dyn std::error::Error>> {
    let charts = curve_charts(curve);
    let height = CURVE_TITLE_HEIGHT
        + charts.len() as u32 * CURVE_CHART_HEIGHT
        + CURVE_LEGEND_ROWS * LEGEND_ROW
        + 2 * CHART_MARGIN;
    let root = SVGBackend::with_string(svg, (CURVE_WIDTH, height)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(&curve.title, ("sans-serif", 22))?;
    let (charts_area, legend_area) =
        root.split_vertically(charts.len() as u32 * CURVE_CHART_HEIGHT);
    for (chart, area) in charts
        .iter()
        .zip(charts_area.split_evenly((charts.len(), 1)))
    {
        draw_curve_chart(&area, curve, chart)?;
    }
    draw_curve_legend(&legend_area, curve)?;
    root.present()?;
    Ok(())
}

/// Draws one chart of the learning curve on `area`.
fn draw_curve_chart(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    curve: &LearningCurve,
    chart: &CurveChart,
) -> Result<(), Box<dyn std::error::Error>> {
    let phases = &curve.phases;
    let steps = chart.steps;
    let (left, top) = area.get_base_pixel();
    let width = area.dim_in_pixel().0 as i32;
    let plot_x = (
        left + (CHART_MARGIN + Y_LABEL_AREA) as i32,
        left + width - CHART_RIGHT_MARGIN as i32,
    );
    let caption_height = chart.caption.as_ref().map_or(0, |_| CAPTION_HEIGHT) as i32;
    // Lay the names out against a provisional top, then make room for their rows.
    let mut names = phase_names(phases, steps, plot_x, 0);
    let rows = names
        .iter()
        .map(|n| -n.at.top / LABEL_ROW)
        .max()
        .unwrap_or(0);
    let plot_top = top + CHART_MARGIN as i32 + caption_height + rows * LABEL_ROW + 4;
    for name in &mut names {
        name.at.top += plot_top;
    }

    let in_steps = |step: u64| (steps.0..=steps.1).contains(&(step as f64));
    let exploits: Vec<(usize, f64, f64)> = phases
        .iter()
        .enumerate()
        .filter(|(_, p)| in_steps(p.end_step))
        .filter_map(|(i, p)| {
            Some((
                i,
                p.end_step as f64,
                p.exploit_ratio.filter(|r| r.is_finite())?,
            ))
        })
        .collect();
    let shown = phases.iter().flat_map(|p| {
        let cumulative = series(&p.points, |q| q.cumulative, steps);
        let window = series(&p.points, |q| q.window, steps);
        cumulative.into_iter().chain(window).map(|(_, r)| r)
    });
    let ys = fitted_range(shown.chain(exploits.iter().map(|e| e.2)), (0.0, 1.0));

    let mut chart_ctx = ChartBuilder::on(area)
        .margin(CHART_MARGIN)
        .margin_right(CHART_RIGHT_MARGIN)
        .margin_top((plot_top - top) as u32)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(steps.0..steps.1, ys.0..ys.1)?;
    draw_mesh(
        &mut chart_ctx,
        "correct-move ratio",
        steps,
        tick_decimals(ys.1 - ys.0),
    )?;

    let label = ("sans-serif", LABEL_FONT).into_font().color(&BLACK);
    if let Some(caption) = &chart.caption {
        area.draw(&Text::new(
            caption.clone(),
            ((CHART_MARGIN + Y_LABEL_AREA) as i32, CHART_MARGIN as i32),
            ("sans-serif", 16).into_font().color(&BLACK),
        ))?;
    }
    let separator = SEPARATOR.stroke_width(2);
    for name in &names {
        if let Some(x) = name.boundary {
            root_line(
                area,
                (x, name.at.top + name.at.height / 2),
                (x, plot_top),
                separator,
            )?;
            let start = phase_starts(phases).nth(name.phase).unwrap_or(0) as f64;
            chart_ctx.draw_series(LineSeries::new([(start, ys.0), (start, ys.1)], separator))?;
        }
        let colour = palette_colour(name.phase);
        area.draw(&Text::new(
            phases[name.phase].name.clone(),
            (name.at.left - left, name.at.top - top),
            ("sans-serif", LABEL_FONT).into_font().color(&colour),
        ))?;
    }

    for (i, phase) in phases.iter().enumerate() {
        let colour = palette_colour(i);
        let window = series(&phase.points, |p| p.window, steps);
        if !window.is_empty() {
            let dot = lone_point_size(&window);
            chart_ctx.draw_series(
                LineSeries::new(window, colour.mix(0.45).stroke_width(1)).point_size(dot),
            )?;
        }
        let cumulative = series(&phase.points, |p| p.cumulative, steps);
        if !cumulative.is_empty() {
            let dot = lone_point_size(&cumulative);
            chart_ctx
                .draw_series(LineSeries::new(cumulative, colour.stroke_width(3)).point_size(dot))?;
        }
    }

    // Marker values keep clear of each other and of the phase names.
    let mut placed: Vec<LabelBox> = names.iter().map(|n| n.at).collect();
    let offsets = [0, 16, -16, 32, -32, 48, -48];
    for &(i, step, ratio) in &exploits {
        let (x, y) = chart_ctx.backend_coord(&(step, ratio));
        chart_ctx.draw_series(std::iter::once(
            EmptyElement::at((step, ratio))
                + Polygon::new(DIAMOND.to_vec(), palette_colour(i).filled())
                + PathElement::new(DIAMOND.to_vec(), BLACK.stroke_width(1)),
        ))?;
        let text = format!("{ratio:.4}");
        let mut want = LabelBox::of(&text, LABEL_FONT, (x + 9, y - LABEL_FONT as i32 / 2 - 1));
        if want.left + want.width > plot_x.1 {
            want.left = x - 9 - want.width;
        }
        let at = place(&mut placed, want, &offsets);
        area.draw(&Text::new(
            text,
            (at.left - left, at.top - top),
            label.clone(),
        ))?;
    }
    Ok(())
}

/// A straight line in the picture's pixels, on `area` (whose origin is
/// not the picture's).
fn root_line(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    from: (i32, i32),
    to: (i32, i32),
    style: ShapeStyle,
) -> Result<(), Box<dyn std::error::Error>> {
    let (left, top) = area.get_base_pixel();
    area.draw(&PathElement::new(
        vec![(from.0 - left, from.1 - top), (to.0 - left, to.1 - top)],
        style,
    ))?;
    Ok(())
}

/// The corners of the exploit marker, a diamond, around its centre, closed.
const DIAMOND: [(i32, i32); 5] = [(0, -7), (7, 0), (0, 7), (-7, 0), (0, -7)];

/// Draws the legend below the charts: the colour of each phase, then what
/// each kind of line and mark counts.
fn draw_curve_legend(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    curve: &LearningCurve,
) -> Result<(), Box<dyn std::error::Error>> {
    let text = ("sans-serif", LABEL_FONT).into_font().color(&BLACK);
    let (x, mut y) = ((CHART_MARGIN + 8) as i32, CHART_MARGIN as i32);
    let row = LEGEND_ROW as i32;
    area.draw(&Text::new("phase (its colour):", (x, y), text.clone()))?;
    let mut swatch_x = x + 150;
    for (i, phase) in curve.phases.iter().enumerate() {
        area.draw(&Rectangle::new(
            [(swatch_x, y + 2), (swatch_x + 14, y + 14)],
            palette_colour(i).filled(),
        ))?;
        area.draw(&Text::new(
            phase.name.clone(),
            (swatch_x + 19, y),
            text.clone(),
        ))?;
        swatch_x += 19 + LabelBox::of(&phase.name, LABEL_FONT, (0, 0)).width + 18;
    }
    let sample = |y: i32| [(x, y + 8), (x + 36, y + 8)];
    y += row;
    area.draw(&PathElement::new(sample(y), NEUTRAL.stroke_width(3)))?;
    area.draw(&Text::new(
        "cumulative ratio (the paper's): the controller's correct moves over all its moves since step 0",
        (x + 46, y),
        text.clone(),
    ))?;
    y += row;
    area.draw(&PathElement::new(
        sample(y),
        NEUTRAL.mix(0.6).stroke_width(1),
    ))?;
    area.draw(&Text::new(
        format!(
            "window ratio: the same over its last {} moves",
            curve.window
        ),
        (x + 46, y),
        text.clone(),
    ))?;
    y += row;
    area.draw(
        &(EmptyElement::at((x + 18, y + 8)) + Polygon::new(DIAMOND.to_vec(), NEUTRAL.filled())),
    )?;
    area.draw(&Text::new(
        format!(
            "frozen exploit ratio (value beside): the controller frozen at the phase's end, {} cycles of the evaluation world",
            curve.exploit_cycles
        ),
        (x + 46, y),
        text.clone(),
    ))?;
    if curve.phases.len() > 1 {
        y += row;
        area.draw(&PathElement::new(
            [(x + 18, y), (x + 18, y + 16)],
            SEPARATOR.stroke_width(2),
        ))?;
        area.draw(&Text::new(
            "phase boundary: the phase named above it starts here",
            (x + 46, y),
            text,
        ))?;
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
    /// Index of its colour: a series keeps its colour across panels.
    pub colour: usize,
    /// Points by increasing step.
    pub points: Vec<BandPoint>,
}

/// What the y axis of a [`BandPanel`] holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PanelKind {
    /// A ratio, shown within 0..1.
    Ratio,
    /// A difference of two ratios, shown within -1..1 with its zero line.
    Difference,
}

/// One chart of [`band_curves_svg`]: a y-axis description and its series.
#[derive(Clone, Debug, PartialEq)]
pub struct BandPanel {
    /// What the y axis shows.
    pub y_desc: String,
    /// What kind of figure that is.
    pub kind: PanelKind,
    /// Steps shown; `None`: those of all the panels' points.
    pub steps: Option<(u64, u64)>,
    /// The series.
    pub series: Vec<BandSeries>,
}

/// Writes `panels`, stacked, to the SVG file `path`: in each, every series is
/// a line (its mean) over a light band of the same colour (low to high), x
/// the step and y fitted to the data shown (a difference panel always
/// shows its zero line). One legend at the right names every series once,
/// in its colour, and below them `notes`, a line each. Non-finite points
/// are left out.
pub fn band_curves_svg(
    path: &Path,
    title: &str,
    panels: &[BandPanel],
    notes: &[String],
) -> Result<(), PlotError> {
    let mut svg = String::new();
    draw_bands(&mut svg, title, panels, notes).map_err(|e| PlotError::Draw {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    write_file(path, &svg)
}

/// Height of one panel of [`band_curves_svg`] in pixels.
const BAND_PANEL_HEIGHT: u32 = 330;

/// The series of `panels` once each, by name, in the order first seen.
fn legend_series(panels: &[BandPanel]) -> Vec<&BandSeries> {
    let mut named: Vec<&BandSeries> = Vec::new();
    for series in panels.iter().flat_map(|p| &p.series) {
        if !named.iter().any(|s| s.name == series.name) {
            named.push(series);
        }
    }
    named
}

/// Draws the stacked band charts into `svg`.
fn draw_bands(
    svg: &mut String,
    title: &str,
    panels: &[BandPanel],
    notes: &[String],
) -> Result<(), Box<dyn std::error::Error>> {
    let size = (
        CURVE_WIDTH,
        CURVE_TITLE_HEIGHT + BAND_PANEL_HEIGHT * panels.len().max(1) as u32,
    );
    let root = SVGBackend::with_string(svg, size).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 20))?;
    let (charts, legend) = root.split_horizontally(CURVE_WIDTH - LEGEND_WIDTH);
    let finite = |p: &&BandPoint| p.mean.is_finite() && p.low.is_finite() && p.high.is_finite();
    let steps = || {
        panels
            .iter()
            .flat_map(|panel| &panel.series)
            .flat_map(|s| s.points.iter().map(|p| p.step))
    };
    let all_steps = match (steps().min(), steps().max()) {
        (Some(lo), Some(hi)) if lo < hi => (lo as f64, hi as f64),
        (Some(lo), _) => (lo as f64 - 1.0, lo as f64 + 1.0),
        _ => (0.0, 1.0),
    };
    for (panel, area) in panels.iter().zip(charts.split_evenly((panels.len(), 1))) {
        let (x0, x1) = panel
            .steps
            .filter(|(lo, hi)| lo < hi)
            .map_or(all_steps, |(lo, hi)| (lo as f64, hi as f64));
        let shown = |p: &&BandPoint| finite(p) && (x0..=x1).contains(&(p.step as f64));
        let (limits, zero) = match panel.kind {
            PanelKind::Ratio => ((0.0, 1.0), None),
            PanelKind::Difference => ((-1.0, 1.0), Some(0.0)),
        };
        let values = panel
            .series
            .iter()
            .flat_map(|s| s.points.iter().filter(shown))
            .flat_map(|p| [p.low, p.high]);
        let (y0, y1) = fitted_range(values.chain(zero), limits);
        let mut chart = ChartBuilder::on(&area)
            .margin(CHART_MARGIN)
            .x_label_area_size(40)
            .y_label_area_size(Y_LABEL_AREA)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        draw_mesh(&mut chart, &panel.y_desc, (x0, x1), tick_decimals(y1 - y0))?;
        if zero.is_some() {
            chart.draw_series(LineSeries::new(
                [(x0, 0.0), (x1, 0.0)],
                BLACK.stroke_width(1),
            ))?;
        }
        for series in &panel.series {
            let colour = palette_colour(series.colour);
            let points: Vec<&BandPoint> = series.points.iter().filter(shown).collect();
            // Clamped to the chart, which need not hold all of a wide band.
            let band: Vec<(f64, f64)> = points
                .iter()
                .map(|p| (p.step as f64, p.high.clamp(y0, y1)))
                .chain(
                    points
                        .iter()
                        .rev()
                        .map(|p| (p.step as f64, p.low.clamp(y0, y1))),
                )
                .collect();
            if band.len() > 2 {
                // Thin edges of its colour keep a band apart where bands overlap.
                let edge = colour.mix(0.5).stroke_width(1);
                let (high, low) = band.split_at(points.len());
                chart.draw_series(LineSeries::new(high.to_vec(), edge))?;
                chart.draw_series(LineSeries::new(low.to_vec(), edge))?;
                chart.draw_series(std::iter::once(Polygon::new(band, colour.mix(0.12))))?;
            }
            let line: Vec<(f64, f64)> = points.iter().map(|p| (p.step as f64, p.mean)).collect();
            let dot = lone_point_size(&line);
            chart.draw_series(LineSeries::new(line, colour.stroke_width(2)).point_size(dot))?;
        }
    }
    let text = ("sans-serif", LABEL_FONT).into_font().color(&BLACK);
    let mut y = 50;
    legend.draw(&Text::new("legend", (10, y - 22), text.clone()))?;
    for series in legend_series(panels) {
        let colour = palette_colour(series.colour);
        legend.draw(&Rectangle::new(
            [(10, y - 6), (40, y + 6)],
            colour.mix(0.15).filled(),
        ))?;
        legend.draw(&Rectangle::new([(10, y - 1), (40, y + 1)], colour.filled()))?;
        legend.draw(&Text::new(series.name.clone(), (48, y - 7), text.clone()))?;
        y += 24;
    }
    for note in notes {
        y += 6;
        legend.draw(&Text::new(note.clone(), (10, y - 7), text.clone()))?;
        y += 18;
    }
    root.present()?;
    Ok(())
}

/// A grid-world picture: the grid, its obstacles, the goal and the lair, and
/// the paths of the robot and of the object it moves.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WorldPicture {
    /// The grid, its obstacles, the goal (drawn "G") and the lair ("L").
    pub cells: Cells,
    /// Cells visited by the robot, in order.
    pub robot_path: Vec<(usize, usize)>,
    /// Cells visited by the object, in order.
    pub object_path: Vec<(usize, usize)>,
    /// Title above the grid.
    pub title: String,
    /// A line under the title: how the episode went.
    pub outcome: String,
}

/// Side of one grid cell in pixels.
const CELL: usize = 24;
/// Space around the grid in pixels.
const MARGIN: usize = 12;
/// Height of the title band above the grid: the title and the outcome.
const TITLE_BAND: usize = 54;
/// Height of one legend row below the grid.
const WORLD_LEGEND_ROW: usize = 22;
/// Rows of the legend below the grid.
const WORLD_LEGEND_ROWS: usize = 4;
/// Step numbers along the robot path: at most about this many.
const STEP_LABELS: usize = 15;
/// Font size of the step numbers.
const STEP_FONT: u32 = 11;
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
        ("obstacle", &picture.cells.obstacles),
        ("goal", std::slice::from_ref(&picture.cells.goal)),
        ("lair", std::slice::from_ref(&picture.cells.lair)),
        ("robot path", &picture.robot_path),
        ("object path", &picture.object_path),
    ];
    for (what, cells) in items {
        if let Some(&(x, y)) = cells
            .iter()
            .find(|&&(x, y)| x >= picture.cells.width || y >= picture.cells.height)
        {
            return Err(PlotError::OutsideGrid {
                path: path.to_path_buf(),
                what,
                x,
                y,
                width: picture.cells.width,
                height: picture.cells.height,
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
    let grid_w = picture.cells.width * CELL;
    let grid_h = picture.cells.height * CELL;
    // Wide enough for the title and the legend even on a small grid.
    let width = (grid_w + 2 * MARGIN).max(420);
    let height = TITLE_BAND + grid_h + WORLD_LEGEND_ROWS * WORLD_LEGEND_ROW + 2 * MARGIN;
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
    let _ = writeln!(
        s,
        r#"<text x="{}" y="44" font-size="14" text-anchor="middle">{}</text>"#,
        width / 2,
        escape(&picture.outcome)
    );
    grid_svg(&mut s, &at, picture);
    features_svg(&mut s, &at, picture);
    paths_svg(&mut s, &at, picture);
    step_numbers_svg(&mut s, &at, &picture.robot_path);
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
    for i in 1..picture.cells.width {
        let x = left + i * CELL;
        let _ = writeln!(
            s,
            r#"<line x1="{x}" y1="{top}" x2="{x}" y2="{}"/>"#,
            top + grid_h
        );
    }
    for j in 1..picture.cells.height {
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
    for &cell in &picture.cells.obstacles {
        let (x, y) = at.corner(cell);
        let _ = writeln!(
            s,
            r#"<rect x="{x}" y="{y}" width="{CELL}" height="{CELL}"/>"#
        );
    }
    let _ = writeln!(s, "</g>");

    // Goal and lair.
    for (cell, fill) in [
        (picture.cells.goal, GOAL_COLOUR),
        (picture.cells.lair, LAIR_COLOUR),
    ] {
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
    for (cell, label) in [(picture.cells.goal, "G"), (picture.cells.lair, "L")] {
        let (cx, cy) = at.centre(cell);
        let _ = writeln!(
            s,
            r#"<text x="{cx}" y="{}" font-size="15" font-weight="bold" text-anchor="middle" stroke="white" stroke-width="3" paint-order="stroke">{label}</text>"#,
            cy + 5
        );
    }
}

/// How many cycles apart the numbered cells of a path of `cells` cells
/// are: 1, 2 or 5 times a power of ten, the least that gives at most
/// [`STEP_LABELS`] numbers.
fn step_label_every(cells: usize) -> usize {
    std::iter::successors(Some(1usize), |scale| scale.checked_mul(10))
        .flat_map(|scale| [1, 2, 5].map(|m| scale.saturating_mul(m)))
        .find(|&every| cells.div_ceil(every) <= STEP_LABELS)
        .unwrap_or(usize::MAX)
}

/// The step numbers along the robot path: the cycle after which the robot
/// stood there, every few cycles and at the end, in the path's colour with
/// a white halo; a number that would cover an earlier one is left out.
fn step_numbers_svg(s: &mut String, at: &Layout, path: &[(usize, usize)]) {
    let Some(last) = path.len().checked_sub(1) else {
        return;
    };
    let every = step_label_every(path.len());
    let mut placed = Vec::new();
    let _ = writeln!(
        s,
        r#"<g font-size="{STEP_FONT}" fill="{ROBOT_COLOUR}" stroke="white" stroke-width="3" paint-order="stroke" font-weight="bold">"#
    );
    // The last step first: where the episode ended matters most.
    for step in std::iter::once(last)
        .chain((every..last).step_by(every))
        .filter(|&k| k > 0)
    {
        let (cx, cy) = at.centre(path[step]);
        let text = step.to_string();
        // Above and right of the cell's centre, clear of the robot's dot.
        let want = LabelBox::of(&text, STEP_FONT, (cx as i32 + 2, cy as i32 - 16));
        if placed.iter().any(|p: &LabelBox| p.overlaps(&want)) {
            continue;
        }
        placed.push(want);
        let _ = writeln!(
            s,
            r#"<text class="step" x="{}" y="{}">{text}</text>"#,
            want.left,
            want.top + STEP_FONT as i32
        );
    }
    let _ = writeln!(s, "</g>");
}

/// The legend below the grid: the paths and their marks, the step
/// numbers, the obstacles, the goal and the lair.
fn legend_svg(s: &mut String, at: &Layout) {
    let lx = MARGIN as isize + 4;
    let row = |i: usize| at.top + at.grid_h + 22 + i * WORLD_LEGEND_ROW;
    let text = |s: &mut String, x: isize, y: usize, label: &str| {
        let _ = writeln!(
            s,
            r#"<text x="{x}" y="{}" font-size="13">{}</text>"#,
            y + 4,
            escape(label)
        );
    };
    legend_entry(s, lx, row(0), ROBOT_COLOUR, false, "robot path");
    legend_entry(s, lx + 130, row(0), OBJECT_COLOUR, true, "object path");
    let _ = writeln!(
        s,
        r#"<rect x="{}" y="{}" width="14" height="14" fill="{OBSTACLE_COLOUR}"/>"#,
        lx + 263,
        row(0) - 7
    );
    text(s, lx + 284, row(0), "obstacle");

    let y = row(1);
    let _ = writeln!(
        s,
        r##"<circle cx="{}" cy="{y}" r="6" fill="white" stroke="#333" stroke-width="2"/>"##,
        lx + 10
    );
    text(s, lx + 24, y, "start");
    let _ = writeln!(
        s,
        r##"<rect x="{}" y="{}" width="11" height="11" fill="#333"/>"##,
        lx + 130 + 5,
        y - 5
    );
    text(s, lx + 154, y, "end");
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" font-size="{STEP_FONT}" font-weight="bold" fill="{ROBOT_COLOUR}">12</text>"#,
        lx + 263,
        y + 4
    );
    text(s, lx + 284, y, "the robot's cell after step 12");

    for (i, (fill, letter, meaning)) in [
        (
            GOAL_COLOUR,
            "G",
            "goal: the object walks to it, and is lost once near it",
        ),
        (
            LAIR_COLOUR,
            "L",
            "lair: the robot's refuge, where it escapes once the object is lost",
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let y = row(2 + i);
        let _ = writeln!(
            s,
            r##"<rect x="{}" y="{}" width="18" height="18" fill="{fill}" stroke="#333" stroke-width="1.5"/>"##,
            lx + 1,
            y - 9
        );
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" font-size="13" font-weight="bold" text-anchor="middle">{letter}</text>"#,
            lx + 10,
            y + 5
        );
        text(s, lx + 28, y, meaning);
    }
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

    /// A `<text>` element of a picture: what it says and its attributes.
    #[derive(Debug)]
    struct SvgText {
        text: String,
        anchor: Option<String>,
        class: Option<String>,
    }

    /// The SVG in `file`, parsed as XML (a picture that is not well-formed
    /// fails here): its `<text>` elements, and the `fill` of its polygons.
    fn read_svg(file: &Path) -> (Vec<SvgText>, Vec<String>) {
        let svg = std::fs::read_to_string(file).unwrap();
        let doc = roxmltree::Document::parse(&svg).unwrap();
        assert!(doc.root_element().has_tag_name("svg"));
        let texts = doc
            .descendants()
            .filter(|n| n.has_tag_name("text"))
            .map(|n| SvgText {
                text: n.text().unwrap_or("").trim().to_string(),
                anchor: n.attribute("text-anchor").map(String::from),
                class: n.attribute("class").map(String::from),
            })
            .collect();
        let fills = doc
            .descendants()
            .filter(|n| n.has_tag_name("polygon"))
            .filter_map(|n| n.attribute("fill").map(String::from))
            .collect();
        (texts, fills)
    }

    fn says(texts: &[SvgText], wanted: &str) -> usize {
        texts.iter().filter(|t| t.text == wanted).count()
    }

    /// The values of a plotters chart's y tick labels (right-aligned numbers).
    fn y_ticks(texts: &[SvgText]) -> Vec<f64> {
        texts
            .iter()
            .filter(|t| t.anchor.as_deref() == Some("end"))
            .filter_map(|t| t.text.parse().ok())
            .collect()
    }

    fn hex(c: RGBColor) -> String {
        format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
    }

    /// Phases shaped as a modular run's: three short ones, then a long one
    /// whose ratios sit in `high`; each with its exploit ratio.
    fn curve(high: (f64, f64)) -> LearningCurve {
        let lengths = [1800, 600, 500, 27000];
        let names = ["level 1", "level 2", "level 3", "operation"];
        let (mut start, mut phases) = (0, Vec::new());
        for (k, (name, length)) in names.iter().zip(lengths).enumerate() {
            let (lo, hi) = if k == 3 { high } else { (0.3, 0.6) };
            let points = (1..=length / 100)
                .map(|i| {
                    let t = i as f64 * 100.0 / length as f64;
                    CurvePoint {
                        step: start + i * 100,
                        cumulative: lo + (hi - lo) * t,
                        window: hi - (hi - lo) * 0.5 * (1.0 - t),
                    }
                })
                .collect();
            start += length;
            phases.push(PhaseCurve {
                name: (*name).to_string(),
                points,
                end_step: start,
                exploit_ratio: Some([0.4258, 0.3365, 0.9999, 0.9876][k]),
            });
        }
        LearningCurve {
            title: "Robot training & <test>".into(),
            phases,
            window: 1000,
            exploit_cycles: 20_000,
        }
    }

    #[test]
    fn the_curve_names_its_phases_marks_each_exploit_ratio_and_explains_its_lines() {
        let (dir, keep) = out_dir("curve");
        let file = dir.join("curve.svg");
        let curve = curve((0.92, 1.0));
        learning_curve_svg(&file, &curve).unwrap();
        let (texts, fills) = read_svg(&file);
        assert_eq!(says(&texts, "Robot training & <test>"), 1);
        // Two charts (the first phases are a tenth of the run), each with its axes.
        assert_eq!(says(&texts, "step"), 2, "{texts:?}");
        assert_eq!(says(&texts, "correct-move ratio"), 2);
        for (i, phase) in curve.phases.iter().enumerate() {
            // Above both charts (the zoomed one shows the start of the
            // last phase too), and in the legend.
            assert_eq!(says(&texts, &phase.name), 3, "{}", phase.name);
            let exploit = format!("{:.4}", phase.exploit_ratio.unwrap());
            assert!(says(&texts, &exploit) >= 1, "{exploit} {texts:?}");
            let colour = hex(palette_colour(i));
            assert!(fills.contains(&colour), "no marker of {colour}");
        }
        for legend in [
            "cumulative ratio (the paper's): the controller's correct moves over all its moves since step 0",
            "window ratio: the same over its last 1000 moves",
            "frozen exploit ratio (value beside): the controller frozen at the phase's end, 20000 cycles of the evaluation world",
            "phase boundary: the phase named above it starts here",
        ] {
            assert_eq!(says(&texts, legend), 1, "{legend}");
        }
        done(dir, keep);
    }

    #[test]
    fn the_curve_y_axis_fits_the_data() {
        let (dir, keep) = out_dir("curve_fit");
        let file = dir.join("curve.svg");
        let mut curve = curve((0.92, 1.0));
        // One chart, all of it in 0.92..1.0, exploit ratios included.
        curve.phases.drain(..3);
        curve.phases[0].exploit_ratio = Some(0.95);
        for p in &mut curve.phases[0].points {
            p.window = p.window.max(0.92);
        }
        learning_curve_svg(&file, &curve).unwrap();
        let (texts, _) = read_svg(&file);
        let ticks = y_ticks(&texts);
        assert!(ticks.len() >= 4, "{ticks:?}");
        assert!(
            ticks.iter().all(|&t| (0.91..=1.0).contains(&t)),
            "{ticks:?} spread beyond the data"
        );
        assert_eq!(says(&texts, "0.9500"), 1);
        done(dir, keep);
    }

    #[test]
    fn fitted_ranges_keep_a_margin_inside_the_limits() {
        let close =
            |(a, b): (f64, f64), (c, d): (f64, f64)| (a - c).abs() < 1e-9 && (b - d).abs() < 1e-9;
        assert!(close(fitted_range([0.92, 1.0], (0.0, 1.0)), (0.91, 1.0)));
        assert!(close(fitted_range([0.2, 0.7], (0.0, 1.0)), (0.16, 0.74)));
        assert!(close(fitted_range([0.0, 1.0], (0.0, 1.0)), (0.0, 1.0)));
        assert!(close(fitted_range([0.5, 0.5], (0.0, 1.0)), (0.49, 0.51)));
        assert_eq!(fitted_range([f64::NAN], (-1.0, 1.0)), (-1.0, 1.0));
        // All above the top (a maze's optimum over fewer steps than optimal).
        assert!(close(fitted_range([1.1, 1.7], (0.0, 1.0)), (0.99, 1.0)));
        assert!(close(fitted_range([-3.0], (-1.0, 1.0)), (-1.0, -0.99)));
        assert_eq!(fitted_range([], (0.0, 1.0)), (0.0, 1.0));
        assert_eq!(tick_label(-1e-17, 1), "0.0");
        assert_eq!(tick_label(-0.25, 2), "-0.25");
        assert_eq!(tick_decimals(1.0), 1);
        assert_eq!(tick_decimals(0.09), 2);
    }

    #[test]
    fn only_short_first_phases_get_a_zoomed_chart() {
        let whole = curve((0.9, 1.0));
        let range = step_range(&whole.phases);
        assert_eq!(range, (0.0, 29_900.0));
        assert_eq!(
            zoomed_range(&whole.phases, range),
            Some((0.0, 2900.0 * 1.08))
        );
        let mut even = whole.clone();
        even.phases[3].end_step = 5000;
        even.phases[3].points.clear();
        assert_eq!(zoomed_range(&even.phases, step_range(&even.phases)), None);
        assert_eq!(zoomed_range(&whole.phases[3..], range), None);
    }

    #[test]
    fn crowded_phase_names_go_to_rows_of_their_own() {
        let phases = curve((0.9, 1.0)).phases;
        // 300 pixels for 29,900 steps: the three first phases start within 30 pixels.
        let names = phase_names(&phases, (0.0, 29_900.0), (0, 300), 100);
        assert_eq!(names.len(), 4);
        for (i, a) in names.iter().enumerate() {
            for b in &names[i + 1..] {
                assert!(!a.at.overlaps(&b.at), "{} and {}", a.phase, b.phase);
            }
            assert!(a.at.left + a.at.width <= 300);
        }
        assert_eq!(names[0].boundary, None, "the first starts at the axis");
        assert!(names[1..].iter().all(|n| n.boundary.is_some()));
    }

    #[test]
    fn plot_curve_without_phases_or_points_does_not_panic() {
        let (dir, keep) = out_dir("curve_empty");
        let phase = |points: Vec<CurvePoint>| PhaseCurve {
            name: "level 1".into(),
            points,
            end_step: 7,
            exploit_ratio: Some(f64::NAN),
        };
        let lone = CurvePoint {
            step: 7,
            cumulative: f64::NAN,
            window: 0.5,
        };
        for (name, phases) in [
            ("none.svg", Vec::new()),
            ("empty.svg", vec![phase(Vec::new())]),
            ("single.svg", vec![phase(vec![lone])]),
        ] {
            let file = dir.join(name);
            let curve = LearningCurve {
                title: "empty".into(),
                phases,
                window: 10,
                exploit_cycles: 10,
            };
            learning_curve_svg(&file, &curve).unwrap();
            let (texts, _) = read_svg(&file);
            assert_eq!(says(&texts, "empty"), 1);
        }
        done(dir, keep);
    }

    fn picture() -> WorldPicture {
        WorldPicture {
            cells: Cells {
                width: 10,
                height: 6,
                obstacles: vec![(3, 0), (3, 1), (3, 2), (6, 3), (6, 4), (6, 5), (0, 5)],
                goal: (9, 0),
                lair: (0, 0),
            },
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
            outcome: "caught the object at step 10; 9 of 10 moves correct (0.9000)".into(),
        }
    }

    #[test]
    fn the_world_picture_tells_the_outcome_numbers_the_steps_and_explains_every_mark() {
        let (dir, keep) = out_dir("world");
        let file = dir.join("world.svg");
        let p = picture();
        world_svg(&file, &p).unwrap();
        let (texts, _) = read_svg(&file);
        assert_eq!(says(&texts, "World <7> & robot"), 1);
        assert_eq!(says(&texts, &p.outcome), 1);
        let steps: Vec<usize> = texts
            .iter()
            .filter(|t| t.class.as_deref() == Some("step"))
            .map(|t| t.text.parse().unwrap())
            .collect();
        // Eleven cells, ten steps: every one numbered, none twice, the last first.
        assert_eq!(steps, [10, 1, 2, 3, 4, 5, 6, 7, 8, 9]);
        for legend in [
            "robot path",
            "object path",
            "obstacle",
            "start",
            "end",
            "the robot's cell after step 12",
            "goal: the object walks to it, and is lost once near it",
            "lair: the robot's refuge, where it escapes once the object is lost",
        ] {
            assert_eq!(says(&texts, legend), 1, "{legend}");
        }
        // On the grid and in the legend.
        assert_eq!(says(&texts, "G"), 2);
        assert_eq!(says(&texts, "L"), 2);
        done(dir, keep);
    }

    #[test]
    fn step_numbers_stay_few() {
        assert_eq!(step_label_every(0), 1);
        assert_eq!(step_label_every(15), 1);
        assert_eq!(step_label_every(16), 2);
        assert_eq!(step_label_every(151), 20);
        assert_eq!(step_label_every(10_001), 1000);
    }

    #[test]
    fn plot_world_with_empty_or_single_paths_does_not_panic() {
        let (dir, keep) = out_dir("world_empty");
        let mut p = picture();
        p.robot_path.clear();
        p.object_path.truncate(1);
        p.cells.obstacles.clear();
        let file = dir.join("world_empty.svg");
        world_svg(&file, &p).unwrap();
        let svg = std::fs::read_to_string(&file).unwrap();
        assert!(!svg.contains("<polyline"));
        p.robot_path = vec![(1, 1)];
        world_svg(&file, &p).unwrap();
        let (texts, _) = read_svg(&file);
        assert!(texts.iter().all(|t| t.class.is_none()), "no step to number");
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
        let err = learning_curve_svg(&file, &curve((0.9, 1.0))).unwrap_err();
        assert!(matches!(&err, PlotError::Write { path, .. } if *path == file));
        assert!(err.to_string().contains("x.svg"));
        let err = world_svg(&file, &picture()).unwrap_err();
        assert!(matches!(&err, PlotError::Write { path, .. } if *path == file));
    }

    #[test]
    fn band_curves_draw_each_series_in_its_colour_and_a_zero_line_for_differences() {
        let (dir, keep) = out_dir("bands");
        let file = dir.join("bands.svg");
        let series = |name: &str, colour: usize, level: f64| BandSeries {
            name: name.into(),
            colour,
            points: (1..=40)
                .map(|i| BandPoint {
                    step: i * 100,
                    mean: level * i as f64 / 40.0,
                    low: level * i as f64 / 50.0,
                    high: level * i as f64 / 35.0,
                })
                .collect(),
        };
        let difference = BandPanel {
            y_desc: "window - f64".into(),
            kind: PanelKind::Difference,
            steps: Some((0, 2000)),
            series: vec![series("i16f16", 0, -0.05), series("f32", 2, 0.03)],
        };
        let ratio = BandPanel {
            y_desc: "window".into(),
            kind: PanelKind::Ratio,
            steps: None,
            series: vec![
                series("i16f16", 0, 0.9),
                series("f32", 2, 0.95),
                series("f64", 3, 0.97),
            ],
        };
        let notes = ["line: mean".to_string()];
        band_curves_svg(&file, "bands", &[difference, ratio], &notes).unwrap();
        let (texts, fills) = read_svg(&file);
        for name in ["i16f16", "f32", "f64"] {
            assert_eq!(says(&texts, name), 1, "{name} once in the legend");
        }
        for text in ["bands", "window - f64", "window", "line: mean"] {
            assert_eq!(says(&texts, text), 1, "{text}");
        }
        // The difference panel holds both signs and little more.
        let ticks = y_ticks(&texts);
        assert!(ticks.iter().any(|&t| t < 0.0), "{ticks:?}");
        assert!(ticks.iter().all(|&t| t >= -0.1), "{ticks:?}");
        assert_eq!(fills.len(), 5, "a band per series and panel");
        let svg = std::fs::read_to_string(&file).unwrap();
        for c in [0, 2, 3] {
            let colour = hex(palette_colour(c));
            assert!(svg.contains(&format!("stroke=\"{colour}\"")), "{colour}");
        }
        done(dir, keep);
    }

    #[test]
    fn a_ratio_panel_whose_values_all_lie_above_1_is_drawn() {
        // A maze whose trials time out early: optimum over steps above 1.
        let (dir, keep) = out_dir("above-1");
        let file = dir.join("above.svg");
        let points = (1..=10)
            .map(|i| BandPoint {
                step: i * 100,
                mean: 1.2 + 0.05 * i as f64,
                low: 1.1,
                high: 1.9,
            })
            .collect();
        let panel = BandPanel {
            y_desc: "optimal / steps".into(),
            kind: PanelKind::Ratio,
            steps: None,
            series: vec![BandSeries {
                name: "maze".into(),
                colour: 0,
                points,
            }],
        };
        band_curves_svg(&file, "above 1", &[panel], &[]).unwrap();
        assert!(file.exists());
        done(dir, keep);
    }
}
