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
//! (mean curves with bands) and `world` (the world picture); `common` holds
//! what they share (the error, the palette, the layout of a chart, label boxes,
//! writing the file). This module names their public items, so that every path
//! `report::plot::X` stays what it was.

mod bands;
mod common;
mod learning;
mod world;

pub use bands::{band_curves_svg, BandPanel, BandPoint, BandSeries, PanelKind, Reference};
pub use common::PlotError;
pub use learning::{learning_curve_svg, LearningCurve, PhaseCurve};
pub use world::{
    world_svg, WorldPicture, GOAL_COLOUR, LAIR_COLOUR, OBJECT_COLOUR, OBSTACLE_COLOUR, ROBOT_COLOUR,
};

#[cfg(test)]
mod test_support {
    //! What the tests of the pictures share: their files, reading an SVG back, and
    //! the data they draw.

    use super::{LearningCurve, PhaseCurve, WorldPicture};
    use crate::env::world::Cells;
    use crate::train::curve::CurvePoint;
    use plotters::style::RGBColor;
    use std::path::{Path, PathBuf};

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
