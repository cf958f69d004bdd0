//! What the pictures share: the error, the palette and layout of a curve
//! chart (its size, margins, fonts, y range, ticks and mesh), label boxes
//! that keep labels apart, and writing the SVG file.

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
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
pub(super) const CURVE_WIDTH: u32 = 960;
/// Height of the title band of a curve picture.
pub(super) const CURVE_TITLE_HEIGHT: u32 = 40;
/// Space around a chart.
pub(super) const CHART_MARGIN: u32 = 12;
/// Width of the y-axis labels and description.
pub(super) const Y_LABEL_AREA: u32 = 64;
/// Font size of phase names, marker values and legends.
pub(super) const LABEL_FONT: u32 = 14;

/// Colour `index` of the palette: of a phase, or of a series of band curves.
pub(super) fn palette_colour(index: usize) -> RGBColor {
    PALETTE[index % PALETTE.len()]
}

/// The y range shown for `values`: their span with a margin (8% of it, at
/// least 0.01) on each side, within `limits`; `limits` when none is finite.
pub(super) fn fitted_range(
    values: impl IntoIterator<Item = f64>,
    limits: (f64, f64),
) -> (f64, f64) {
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
pub(super) fn tick_decimals(span: f64) -> usize {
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
pub(super) fn lone_point_size(series: &[(f64, f64)]) -> u32 {
    if series.len() == 1 {
        4
    } else {
        0
    }
}

/// The grid and axes of a chart against step spanning steps `x0..x1`,
/// its y labels with `y_decimals` decimals.
pub(super) fn draw_mesh(
    chart: &mut ChartContext<'_, SVGBackend<'_>, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    (x_desc, y_desc): (&str, &str),
    (x0, x1): (f64, f64),
    y_decimals: usize,
) -> Result<(), Box<dyn std::error::Error>> {
    chart
        .configure_mesh()
        .x_desc(x_desc)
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
pub(super) struct LabelBox {
    pub(super) left: i32,
    pub(super) top: i32,
    pub(super) width: i32,
    pub(super) height: i32,
}

impl LabelBox {
    /// The box of `text` at `font` pixels with its top-left corner at `(left, top)`.
    pub(super) fn of(text: &str, font: u32, (left, top): (i32, i32)) -> Self {
        // About the mean advance of a sans-serif font, a little generous.
        let width = (text.chars().count() as f64 * font as f64 * 0.6).ceil() as i32;
        LabelBox {
            left,
            top,
            width,
            height: font as i32 + 2,
        }
    }

    pub(super) fn moved(self, dy: i32) -> Self {
        LabelBox {
            top: self.top + dy,
            ..self
        }
    }

    pub(super) fn overlaps(&self, other: &LabelBox) -> bool {
        const GAP: i32 = 3;
        self.left < other.left + other.width + GAP
            && other.left < self.left + self.width + GAP
            && self.top < other.top + other.height
            && other.top < self.top + self.height
    }
}

/// Writes `svg` to `path`, atomically.
pub(super) fn write_file(path: &Path, svg: &str) -> Result<(), PlotError> {
    crate::output::write_atomic(path, svg.as_bytes()).map_err(|source| PlotError::Write {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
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
}
