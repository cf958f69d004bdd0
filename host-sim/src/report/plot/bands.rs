//! Mean curves with bands: each series a line over the band of its spread,
//! in panels stacked one above the other, with one legend.

use super::common::{
    draw_mesh, fitted_range, lone_point_size, palette_colour, tick_decimals, write_file, PlotError,
    CHART_MARGIN, CURVE_TITLE_HEIGHT, CURVE_WIDTH, LABEL_FONT, Y_LABEL_AREA,
};
use plotters::prelude::*;
use std::path::Path;

/// Width of the legend panel at the right of the band curves.
const LEGEND_WIDTH: u32 = 210;

/// Characters of the legend's font across the legend panel (about 8
/// pixels each at its size).
const LEGEND_CHARS: usize = LEGEND_WIDTH as usize / 8;

/// `text` in lines of at most `width` characters, broken at spaces (a
/// longer word keeps a line of its own).
fn wrapped(text: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split(' ') {
        match lines.last_mut() {
            Some(line) if line.len() + 1 + word.len() <= width => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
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
    /// A count (steps to food), shown from 0 up.
    Count,
}

/// A horizontal line across a [`BandPanel`] (an optimum), named in the legend.
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    /// Where it lies on the y axis.
    pub value: f64,
    /// Its legend entry.
    pub name: String,
}

/// One chart of [`band_curves_svg`]: a y-axis description and its series.
#[derive(Clone, Debug, PartialEq)]
pub struct BandPanel {
    /// What the x axis counts: steps (cycles), trials.
    pub x_desc: String,
    /// What the y axis shows.
    pub y_desc: String,
    /// What kind of figure that is.
    pub kind: PanelKind,
    /// Steps shown; `None`: those of all the panels' points.
    pub steps: Option<(u64, u64)>,
    /// The series.
    pub series: Vec<BandSeries>,
    /// A line to compare the series with (none: no line).
    pub reference: Option<Reference>,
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
            PanelKind::Count => ((0.0, f64::MAX), Some(0.0)),
        };
        let values = panel
            .series
            .iter()
            .flat_map(|s| s.points.iter().filter(shown))
            .flat_map(|p| [p.low, p.high]);
        let reference = panel.reference.as_ref().map(|r| r.value);
        let (y0, y1) = fitted_range(values.chain(zero).chain(reference), limits);
        let mut chart = ChartBuilder::on(&area)
            .margin(CHART_MARGIN)
            .x_label_area_size(40)
            .y_label_area_size(Y_LABEL_AREA)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        draw_mesh(
            &mut chart,
            (&panel.x_desc, &panel.y_desc),
            (x0, x1),
            tick_decimals(y1 - y0),
        )?;
        if let Some(value) = reference {
            chart.draw_series(DashedLineSeries::new(
                [(x0, value), (x1, value)],
                8,
                5,
                BLACK.stroke_width(2),
            ))?;
        }
        if zero.is_some() && panel.kind == PanelKind::Difference {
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
    // Each entry wrapped to the legend's width, so no name is cut off.
    let name = |legend: &DrawingArea<_, _>, y: &mut i32, name: &str, x: i32| {
        let lines = wrapped(name, LEGEND_CHARS - (x as usize) / 8);
        for (i, line) in lines.iter().enumerate() {
            legend.draw(&Text::new(
                line.clone(),
                (x, *y - 7 + 18 * i as i32),
                text.clone(),
            ))?;
        }
        *y += 18 * lines.len() as i32 + 6;
        Ok::<(), Box<dyn std::error::Error>>(())
    };
    for series in legend_series(panels) {
        let colour = palette_colour(series.colour);
        legend.draw(&Rectangle::new(
            [(10, y - 6), (40, y + 6)],
            colour.mix(0.15).filled(),
        ))?;
        legend.draw(&Rectangle::new([(10, y - 1), (40, y + 1)], colour.filled()))?;
        name(&legend, &mut y, &series.name, 48)?;
    }
    for reference in panels.iter().filter_map(|p| p.reference.as_ref()) {
        legend.draw(&PathElement::new([(10, y), (18, y)], BLACK.stroke_width(2)))?;
        legend.draw(&PathElement::new([(24, y), (32, y)], BLACK.stroke_width(2)))?;
        name(&legend, &mut y, &reference.name, 48)?;
    }
    for note in notes {
        y += 6;
        name(&legend, &mut y, note, 10)?;
    }
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{done, hex, out_dir, read_svg, says, y_ticks};
    use super::*;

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
            x_desc: "step".into(),
            reference: None,
            y_desc: "window - f64".into(),
            kind: PanelKind::Difference,
            steps: Some((0, 2000)),
            series: vec![series("i16f16", 0, -0.05), series("f32", 2, 0.03)],
        };
        let ratio = BandPanel {
            x_desc: "step".into(),
            reference: None,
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
            x_desc: "trial".into(),
            reference: None,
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
