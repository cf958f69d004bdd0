//! The replay as one self-contained HTML page: its style, its script and
//! its frames (as JSON) are all inline, so it opens from a file with no
//! network; the drawing is a canvas, so it needs no font but the browser's.

use super::{Replay, ReplayError};
use crate::report::plot::{GOAL_COLOUR, LAIR_COLOUR, OBJECT_COLOUR, OBSTACLE_COLOUR, ROBOT_COLOUR};

/// The page, with a `{{name}}` marker for each part [`page`] fills in.
const TEMPLATE: &str = include_str!("page.html");
const STYLE: &str = include_str!("page.css");
/// Draws the frames and runs the controls.
const SCRIPT: &str = include_str!("page.js");

/// Runs before the page's script, so that its errors, even one that stops
/// it from starting, are counted on `<html data-errors>` for whoever checks
/// the page (the browser test reads them).
const ERROR_CATCHER: &str = r#"
window.addEventListener("error", function (event) {
  var root = document.documentElement;
  root.setAttribute("data-errors", String(Number(root.getAttribute("data-errors")) + 1));
  root.setAttribute("data-last-error", String(event.message) + " (line " + event.lineno + ")");
});
"#;

/// The page's colours: the world picture's (`path.svg`), and its own.
fn colours() -> String {
    [
        ("robot", ROBOT_COLOUR),
        ("object", OBJECT_COLOUR),
        ("obstacle", OBSTACLE_COLOUR),
        ("goal", GOAL_COLOUR),
        ("lair", LAIR_COLOUR),
        ("emergency", "#fdf0c2"),
        ("lost", "#f1d7f5"),
        ("right", "#2ca02c"),
        ("wrong", "#d62728"),
    ]
    .iter()
    .map(|(name, value)| format!("--{name}: {value};"))
    .collect::<Vec<_>>()
    .join(" ")
}

/// `replay` as JSON that cannot end the `<script>` element holding it:
/// `<` only occurs inside JSON strings, where `\u003c` means the same.
fn data_json(replay: &Replay) -> Result<String, ReplayError> {
    Ok(serde_json::to_string(replay)?.replace('<', "\\u003c"))
}

/// The HTML page that animates `replay`.
pub fn page(replay: &Replay) -> Result<String, ReplayError> {
    // The frames go in last, so no marker inside them is ever replaced.
    Ok(TEMPLATE
        .replacen("{{error_catcher}}", ERROR_CATCHER, 1)
        .replacen("{{colours}}", &colours(), 1)
        .replacen("{{style}}", STYLE, 1)
        .replacen("{{script}}", SCRIPT, 1)
        .replacen("{{data}}", &data_json(replay)?, 1))
}

#[cfg(test)]
mod tests {
    use super::super::{record, About, MAX_STEPS};
    use super::*;
    use crate::env::world::{Map, WorldConfig};
    use crate::train::robot::RobotHierarchy;
    use lcs_nostd::robot::{robot_params, Inputs, Wiring};

    fn replay(steps: u64, about: About) -> Replay {
        let mut robot = RobotHierarchy::<lcs_nostd::I16F16>::new(
            robot_params(),
            5,
            Inputs::Needed,
            Wiring::Raw,
        )
        .unwrap();
        let world = WorldConfig::default();
        record(&mut robot, &Map::paper(), &world, (11, steps), about, &[]).unwrap()
    }

    /// The text of the page's `<script type="application/json">` element.
    fn embedded(page: &str) -> &str {
        let open = r#"<script type="application/json" id="replay-data">"#;
        let start = page.find(open).unwrap() + open.len();
        let end = start + page[start..].find("</script>").unwrap();
        &page[start..end]
    }

    #[test]
    fn the_frames_parse_back_one_per_cycle() {
        let replay = replay(120, About::default());
        let page = page(&replay).unwrap();
        let data: serde_json::Value = serde_json::from_str(embedded(&page)).unwrap();
        assert_eq!(data["frames"].as_array().unwrap().len(), 120);
        assert_eq!(data["systems"].as_array().unwrap().len(), 5);
        assert_eq!(data, serde_json::to_value(&replay).unwrap());
        let seed = u64::MAX.to_string();
        let about = About {
            seed: u64::MAX,
            ..About::default()
        };
        let page = super::page(&super::super::Replay { about, ..replay }).unwrap();
        let data: serde_json::Value = serde_json::from_str(embedded(&page)).unwrap();
        assert_eq!(data["about"]["seed"], seed.as_str(), "every digit, as text");
    }

    #[test]
    fn nothing_is_fetched_and_no_marker_is_left() {
        let page = page(&replay(50, About::default())).unwrap();
        for outside in [
            "http://",
            "https://",
            "<script src",
            "<link",
            "@import",
            "url(",
        ] {
            assert!(!page.contains(outside), "{outside}");
        }
        assert!(!page.contains("{{"), "every part is filled in");
        assert!(page.contains(ROBOT_COLOUR), "the picture's colours");
    }

    #[test]
    fn a_hostile_name_cannot_end_the_data_or_inject_markup() {
        let about = About {
            rules: "</script><script>alert(1)</script><!--".into(),
            map: "{{data}} & <b>".into(),
            ..About::default()
        };
        let page = page(&replay(3, about.clone())).unwrap();
        assert_eq!(
            page.matches("</script>").count(),
            3,
            "catcher, data, script"
        );
        let data: serde_json::Value = serde_json::from_str(embedded(&page)).unwrap();
        assert_eq!(data["about"]["rules"], about.rules.as_str());
        assert_eq!(data["about"]["map"], about.map.as_str());
    }

    #[test]
    fn the_longest_replay_stays_small() {
        let page = page(&replay(MAX_STEPS, About::default())).unwrap();
        assert!(page.len() < 2_500_000, "{} bytes", page.len());
    }
}
