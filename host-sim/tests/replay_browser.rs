//! `host-sim replay`'s page in a real browser: headless Chromium loads it,
//! the page's own `#selftest` presses step forward, step back, play and
//! pause, and `--dump-dom` shows what happened; a screenshot shows it drew.
//! A page whose script throws is caught the same way, so the check can fail.
//!
//! Needs `chromium` (Debian's package; `CHROMIUM` names another binary):
//! `cargo test -p host-sim --test replay_browser -- --ignored`, as
//! scripts/test-all runs it.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{host_sim, scratch_dir};

/// Headless Chromium on `page` (with `hash`) and `flags`; its stdout. Each
/// run gets its own profile, so runs at once do not share a lock.
fn chromium(dir: &Path, page: &Path, hash: &str, flags: &[&str]) -> String {
    let binary = std::env::var("CHROMIUM").unwrap_or_else(|_| "chromium".into());
    let profile = dir.join(format!("profile-{}", hash.replace(['#', '='], "")));
    let mut child = Command::new(&binary)
        .args(["--headless", "--no-sandbox", "--disable-gpu"])
        .arg("--hide-scrollbars")
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(flags)
        .arg(format!("file://{}{hash}", page.display()))
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap_or_else(|e| panic!("{binary}: {e} (apt-get install chromium)"));
    // Read while it runs: a dumped page larger than the pipe's buffer
    // would otherwise block the browser until the deadline.
    let mut stdout = child.stdout.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut text = Vec::new();
        std::io::Read::read_to_end(&mut stdout, &mut text).map(|_| text)
    });
    // A browser that hangs fails the test instead of holding it.
    let deadline = Instant::now() + Duration::from_secs(120);
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("{binary} did not finish within 120 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    assert!(status.success(), "{binary}: {status}");
    let text = reader.join().unwrap().unwrap();
    String::from_utf8_lossy(&text).into_owned()
}

/// The value of `name` on the dumped page's `<html>` element.
fn html_attribute(dom: &str, name: &str) -> Option<String> {
    let start = dom.find("<html")?;
    let tag = &dom[start..start + dom[start..].find('>')?];
    let key = format!(" {name}=\"");
    let from = tag.find(&key)? + key.len();
    Some(tag[from..from + tag[from..].find('"')?].to_string())
}

/// The page's DOM after its self-test (`#selftest=PRESSES`), in virtual
/// time so the play step does not wait for the wall clock.
fn self_tested(dir: &Path, page: &Path, presses: u32) -> String {
    let hash = format!("#selftest={presses}");
    chromium(
        dir,
        page,
        &hash,
        &["--virtual-time-budget=10000", "--dump-dom"],
    )
}

#[test]
#[ignore = "needs chromium: scripts/test-all runs it"]
fn the_replay_page_plays_in_a_browser() {
    let dir = scratch_dir("replay-browser");
    let out = dir.to_str().unwrap();
    let (code, _, stderr) = host_sim(&[
        "train",
        "--steps",
        "3000",
        "--eval-steps",
        "100",
        "--checkpoints",
        "--out",
        out,
    ]);
    assert_eq!(code, 0, "{stderr}");
    let rules = dir.join("rules.lcsr");
    let page = dir.join("replay.html");
    let (code, stdout, stderr) = host_sim(&[
        "replay",
        "--rules",
        rules.to_str().unwrap(),
        "--out",
        page.to_str().unwrap(),
        "--steps",
        "60",
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("60 frames"), "{stdout}");

    let dom = self_tested(&dir, &page, 7);
    let attribute = |name: &str| html_attribute(&dom, name);
    assert_eq!(
        attribute("data-selftest").as_deref(),
        Some("done"),
        "the self-test finished; last error: {:?}",
        attribute("data-last-error")
    );
    assert_eq!(attribute("data-errors").as_deref(), Some("0"));
    assert_eq!(attribute("data-frames").as_deref(), Some("60"));
    // Seven steps forward from frame 1, one back.
    assert_eq!(attribute("data-stepped-to").as_deref(), Some("7"));
    assert_eq!(attribute("data-counter").as_deref(), Some("frame 7 / 60"));
    let played: u32 = attribute("data-played-to").unwrap().parse().unwrap();
    assert!(played > 7, "playing moved on from frame 7 (to {played})");
    assert!(
        dom.contains("CHASE") && dom.contains("FINAL"),
        "the panel is filled"
    );
    // Each winning rule as show prints it: its index, the rule, its meaning.
    let rules_shown: Vec<&str> = dom
        .split(r#"<td class="rule">"#)
        .skip(1)
        .map(|cell| &cell[..cell.find("</td>").unwrap()])
        .collect();
    assert!(!rules_shown.is_empty(), "no rule cell in {dom}");
    assert!(
        rules_shown
            .iter()
            .any(|cell| cell.contains(" : ") && cell.contains(" then ")),
        "{rules_shown:?}"
    );

    let shot = dir.join("frame-20.png");
    chromium(
        &dir,
        &page,
        "#frame=20",
        &[
            "--virtual-time-budget=2000",
            "--window-size=1280,900",
            &format!("--screenshot={}", shot.display()),
        ],
    );
    let png = std::fs::read(&shot).expect("chromium wrote the screenshot");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let size = |at: usize| u32::from_be_bytes(png[at..at + 4].try_into().unwrap());
    assert_eq!((size(16), size(20)), (1280, 900), "IHDR width and height");
    // A blank page of that size compresses to a few KB; the grid, the
    // panel and the legend take far more.
    assert!(
        png.len() > 40_000,
        "{} bytes: a near-empty picture",
        png.len()
    );

    // Learning in progress: the controller as level 1's shaping left it,
    // SELECT and FINAL not trained yet, makes wrong moves; the page shows
    // one, with the rules that made it.
    let early = dir.join("early.html");
    let checkpoint = dir.join("rules-1-level-1.lcsr");
    let (code, _, stderr) = host_sim(&[
        "replay",
        "--rules",
        checkpoint.to_str().unwrap(),
        "--out",
        early.to_str().unwrap(),
        "--steps",
        "60",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let html = std::fs::read_to_string(&early).unwrap();
    let open = r#"<script type="application/json" id="replay-data">"#;
    let data = &html[html.find(open).unwrap() + open.len()..];
    let data: serde_json::Value =
        serde_json::from_str(&data[..data.find("</script>").unwrap()]).unwrap();
    let wrong = data["frames"]
        .as_array()
        .unwrap()
        .iter()
        .position(|frame| frame["correct"] == false)
        .expect("the level-1 checkpoint makes a wrong move in 60 cycles");
    let dom = chromium(
        &dir,
        &early,
        &format!("#frame={}", wrong + 1),
        &["--virtual-time-budget=2000", "--dump-dom"],
    );
    assert!(
        dom.contains(&format!("frame {} / 60", wrong + 1)),
        "the page opened that frame"
    );
    assert!(
        dom.contains(r#"<span class="wrong"> ✗ wrong</span>"#),
        "the wrong move is shown as wrong"
    );
    assert!(
        dom.contains(r#"<td class="rule">"#) && dom.contains(" then "),
        "the rules that made it"
    );

    // The check can fail: a script that throws is counted, and the
    // self-test never finishes.
    let html = std::fs::read_to_string(&page).unwrap();
    let broken = dir.join("broken.html");
    let script = "<script>\"use strict\";";
    assert!(html.contains(script));
    std::fs::write(
        &broken,
        html.replacen(script, &format!("{script} no_such_function();"), 1),
    )
    .unwrap();
    let dom = self_tested(&dir, &broken, 7);
    assert_eq!(html_attribute(&dom, "data-errors").as_deref(), Some("1"));
    assert!(html_attribute(&dom, "data-last-error")
        .unwrap()
        .contains("no_such_function"));
    assert_eq!(html_attribute(&dom, "data-selftest"), None);
}
