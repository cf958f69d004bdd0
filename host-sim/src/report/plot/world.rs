//! The world picture: the grid, its obstacles, the goal and the lair, and
//! the paths of the robot and of the object, written by hand as SVG text.

use super::common::{write_file, LabelBox, PlotError};
use crate::env::world::Cells;
use std::fmt::Write as _;
use std::path::Path;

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

/// The SVG text of `picture`; its cells are known to be inside the grid.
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

#[cfg(test)]
mod tests {
    use super::super::test_support::{done, out_dir, picture, read_svg, says};
    use super::*;

    #[test]
    fn step_numbers_stay_few() {
        assert_eq!(step_label_every(0), 1);
        assert_eq!(step_label_every(15), 1);
        assert_eq!(step_label_every(16), 2);
        assert_eq!(step_label_every(151), 20);
        assert_eq!(step_label_every(10_001), 1000);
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
}
