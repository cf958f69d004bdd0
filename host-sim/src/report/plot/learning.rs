//! A training's learning curve: its phases, each with its cumulative and
//! window ratio and its frozen exploit ratio, and the first phases zoomed.

use super::common::{
    draw_mesh, fitted_range, lone_point_size, palette_colour, tick_decimals, write_file, LabelBox,
    PlotError, CHART_MARGIN, CURVE_TITLE_HEIGHT, CURVE_WIDTH, LABEL_FONT, Y_LABEL_AREA,
};
use crate::train::curve::CurvePoint;
use plotters::prelude::*;
use std::path::Path;

/// Height of one chart of the learning curve, its axis labels included.
const CURVE_CHART_HEIGHT: u32 = 380;
/// Space at the right of a learning-curve chart: half its last x label.
const CHART_RIGHT_MARGIN: u32 = 32;
/// Height of the x-axis labels and description.
const X_LABEL_AREA: u32 = 45;
/// Height of a chart's caption band, when it has a caption.
const CAPTION_HEIGHT: u32 = 22;
/// Height of one row of phase names above a chart.
const LABEL_ROW: i32 = 18;
/// Height of one legend row.
const LEGEND_ROW: u32 = 22;
/// Rows of the learning curve's legend: the phases' colours, the two
/// lines, the exploit marker and (with two phases or more) the phase boundary.
const CURVE_LEGEND_ROWS: u32 = 5;
/// The first phases get a zoomed chart of their own when they end before
/// this share of the steps (modular shaping: about a tenth).
const ZOOM_BELOW: f64 = 0.3;
/// Colour of the phase boundaries.
const SEPARATOR: RGBColor = RGBColor(68, 68, 68);
/// Colour of the legend's line samples that stand for every phase's colour.
const NEUTRAL: RGBColor = RGBColor(90, 90, 90);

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
        ("step", "correct-move ratio"),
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

#[cfg(test)]
mod tests {
    use super::super::test_support::{curve, done, hex, out_dir, read_svg, says, y_ticks};
    use super::*;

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
}
