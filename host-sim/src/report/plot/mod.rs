//! SVG pictures of a run: the learning curve of a training, mean curves
//! with bands (a comparison's), and a picture of a grid world with the
//! paths taken in it.
//!
//! Each function takes plain data and writes one SVG file. The curves are
//! drawn with `plotters` (SVG backend only: text becomes SVG `<text>`
//! elements, so no font is loaded and none needs to be installed); the world
//! picture is written by hand as SVG text. Labels that could collide are
//! laid out with an estimate of their width.
//!
//! One file per picture: `learning` (a training's learning curve), `bands`
//! (mean curves with bands) and `world` (the world picture); this module holds
//! what they share (the error, the palette, the layout of a chart, label boxes,
//! writing the file) and names their public items, so that every path
//! `report::plot::X` stays what it was.

mod bands;
mod learning;
mod world;

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

pub use bands::{band_curves_svg, BandPanel, BandPoint, BandSeries, PanelKind};
pub use learning::{learning_curve_svg, LearningCurve, PhaseCurve};
pub use world::{
    world_svg, WorldPicture, GOAL_COLOUR, LAIR_COLOUR, OBJECT_COLOUR, OBSTACLE_COLOUR, ROBOT_COLOUR,
};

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
/// Space around a chart.
const CHART_MARGIN: u32 = 12;
/// Width of the y-axis labels and description.
const Y_LABEL_AREA: u32 = 64;
/// Font size of phase names, marker values and legends.
const LABEL_FONT: u32 = 14;

/// Colour `index` of the palette: of a phase, or of a series of band curves.
fn palette_colour(index: usize) -> RGBColor {
    PALETTE[index % PALETTE.len()]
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

/// Writes `svg` to `path`, atomically.
fn write_file(path: &Path, svg: &str) -> Result<(), PlotError> {
    crate::output::write_atomic(path, svg.as_bytes()).map_err(|source| PlotError::Write {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod test_support {
    //! What the tests of the pictures share: their files, reading an SVG back, and
    //! the data they draw.

    use super::*;
    use crate::env::world::Cells;
    use crate::train::curve::CurvePoint;

    /// A directory for the test's files: `PLOT_KEEP_DIR` if set (the files
    /// are kept there), else a fresh one under the system temp directory.
    pub(super) fn out_dir(test: &str) -> (PathBuf, bool) {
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
    pub(super) fn done(dir: PathBuf, keep: bool) {
        if !keep {
            std::fs::remove_dir_all(dir).unwrap();
        }
    }

    /// A `<text>` element of a picture: what it says and its attributes.
    #[derive(Debug)]
    pub(super) struct SvgText {
        pub(super) text: String,
        pub(super) anchor: Option<String>,
        pub(super) class: Option<String>,
    }

    /// The SVG in `file`, parsed as XML (a picture that is not well-formed
    /// fails here): its `<text>` elements, and the `fill` of its polygons.
    pub(super) fn read_svg(file: &Path) -> (Vec<SvgText>, Vec<String>) {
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

    pub(super) fn says(texts: &[SvgText], wanted: &str) -> usize {
        texts.iter().filter(|t| t.text == wanted).count()
    }

    /// The values of a plotters chart's y tick labels (right-aligned numbers).
    pub(super) fn y_ticks(texts: &[SvgText]) -> Vec<f64> {
        texts
            .iter()
            .filter(|t| t.anchor.as_deref() == Some("end"))
            .filter_map(|t| t.text.parse().ok())
            .collect()
    }

    pub(super) fn hex(c: RGBColor) -> String {
        format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
    }

    /// Phases shaped as a modular run's: three short ones, then a long one
    /// whose ratios sit in `high`; each with its exploit ratio.
    pub(super) fn curve(high: (f64, f64)) -> LearningCurve {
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

    pub(super) fn picture() -> WorldPicture {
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
}

#[cfg(test)]
mod tests {
    use super::test_support::{curve, picture};
    use super::*;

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
}
