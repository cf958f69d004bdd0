//! The command line: bad input gets a clear error and exit code 2; good
//! input ends with one JSON line. `compare`: a tiny comparison fills every
//! column of the table and every key of the JSON.

use std::process::Command;

mod common;
use common::{host_sim, scratch_dir};

/// The JSON object a `--json` run prints as its last line of `stdout`.
fn last_json(stdout: &str) -> serde_json::Value {
    serde_json::from_str(stdout.lines().last().unwrap()).unwrap()
}

#[test]
fn mux_json_is_the_last_line() {
    let (code, stdout, _) = host_sim(&[
        "mux", "--bits", "6", "--trials", "3000", "--seed", "2", "--json",
    ]);
    assert_eq!(code, 0);
    let last = stdout.lines().last().unwrap();
    let v: serde_json::Value = serde_json::from_str(last).unwrap();
    for key in [
        "task",
        "seed",
        "numeric",
        "trials",
        "exploit_accuracy",
        "trials_to_95",
        "trials_to_98",
    ] {
        assert!(v.get(key).is_some(), "missing {key} in {last}");
    }
    assert_eq!(v["task"], "mux");
    assert_eq!(v["numeric"], "i16f16");
    assert_eq!(v["trials"], 3000);
}

#[test]
fn mux_runs_xcs_and_reports_pairs_to_99() {
    // Seed 2's XCS on the 6-multiplexer, 4,000 pairs, with `extra` flags.
    let xcs_run = |extra: &[&str]| {
        let mut args = vec!["mux", "--learner", "xcs", "--trials", "8000", "--seed", "2"];
        args.extend_from_slice(extra);
        args.push("--json");
        host_sim(&args)
    };
    let (code, stdout, stderr) = xcs_run(&[]);
    assert_eq!(code, 0, "{stderr}");
    let v = last_json(&stdout);
    assert_eq!(v["learner"], "xcs");
    // Seed 2 reaches 99% at pair 1,594 and answers all of the last 1000.
    let pairs = v["pairs_to_99"].as_u64().unwrap();
    assert!(pairs <= 3500, "{v}");
    assert!(v["exploit_accuracy"].as_f64().unwrap() >= 0.99, "{v}");
    assert!(v["micro_classifiers"].as_u64().unwrap() <= 400);
    assert_eq!(v["xcs_params"]["eps0"], 10.0);
    assert_eq!(v["xcs_params"]["beta"].as_f64().unwrap() as f32, 0.2);
    // XCSF's ways are the defaults, echoed in the JSON.
    assert_eq!(v["xcs_params"]["exploit_updates"], true);
    assert_eq!(v["xcs_params"]["error_first"], true);
    assert_eq!(v["xcs_params"]["mutation"], "SelfAdaptive");
    // [O] mostly learned: 15 of the 16 optimal rules (seed 2), most of the
    // population.
    assert!(v["optimal_rules"].as_u64().unwrap() >= 14, "{v}");
    let optimal = v["optimal_numerosity"].as_u64().unwrap();
    assert!(
        optimal * 2 > v["micro_classifiers"].as_u64().unwrap(),
        "{v}"
    );
    // Butz and Wilson's pseudo-code instead: another run, echoed in the JSON.
    let (code, stdout, stderr) = xcs_run(&[
        "--exploit-updates",
        "false",
        "--error-first",
        "false",
        "--xcs-mutation",
        "fixed",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let wilson = last_json(&stdout);
    assert_eq!(wilson["xcs_params"]["exploit_updates"], false);
    assert_eq!(wilson["xcs_params"]["error_first"], false);
    assert_eq!(wilson["xcs_params"]["mutation"], "Fixed");
    assert_ne!(wilson["pairs_to_99"], v["pairs_to_99"], "{wilson}");
    // The flags are XCS's: the strength learner refuses each.
    for flag in ["--exploit-updates", "--error-first"] {
        let (code, _, stderr) = host_sim(&["mux", "--learner", "strength", flag, "false"]);
        assert_ne!(code, 0);
        assert!(
            stderr.contains(&format!("{flag} applies to --learner xcs")),
            "{stderr}"
        );
    }
    let (code, _, stderr) = host_sim(&["maze", "--learner", "strength", "--xcs-mutation", "fixed"]);
    assert_ne!(code, 0);
    assert!(
        stderr.contains("--xcs-mutation applies to --learner xcs"),
        "{stderr}"
    );
    for key in [
        "trials_to_95",
        "trials_to_98",
        "covers",
        "ga_runs",
        "saturations",
    ] {
        assert!(v.get(key).is_some(), "missing {key} in {v}");
    }
    // XCS is the default; the strength learner reports the key too (null
    // when never met).
    let (code, stdout, _) = host_sim(&["mux", "--trials", "2000", "--json"]);
    assert_eq!(code, 0);
    assert_eq!(last_json(&stdout)["learner"], "xcs");
    let (code, stdout, _) =
        host_sim(&["mux", "--learner", "strength", "--trials", "2000", "--json"]);
    assert_eq!(code, 0);
    let v = last_json(&stdout);
    assert_eq!(v["learner"], "strength");
    assert!(v.get("pairs_to_99").is_some(), "{v}");
    // The strength learner's flags do not apply to XCS.
    let (code, _, stderr) = host_sim(&["mux", "--learner", "xcs", "--bid-tax", "0.2"]);
    assert_ne!(code, 0);
    assert!(stderr.contains("do not apply to XCS"), "{stderr}");
}

#[test]
fn maze_json_reports_steps() {
    let map = concat!(env!("CARGO_MANIFEST_DIR"), "/../maps/woods1.txt");
    let (code, stdout, stderr) = host_sim(&[
        "maze",
        "--map",
        map,
        "--trials",
        "400",
        "--numeric",
        "f64",
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let v = last_json(&stdout);
    assert_eq!(v["task"], "maze");
    assert!(v["steps_to_food"].as_f64().unwrap() >= 1.0);
    assert_eq!(v["optimal_steps"], 1.6875);
}

#[test]
fn maze_runs_xcs_deterministically() {
    let args = [
        "maze",
        "--learner",
        "xcs",
        "--trials",
        "10000",
        "--population",
        "400",
        "--seed",
        "1",
        "--json",
    ];
    let (code, stdout, stderr) = host_sim(&args);
    assert_eq!(code, 0, "{stderr}");
    let mut v = last_json(&stdout);
    assert_eq!(v["learner"], "xcs");
    assert_eq!(v["exploit_window"], 1000);
    assert_eq!(v["xcs_params"]["gamma"].as_f64().unwrap() as f32, 0.71);
    assert_eq!(v["xcs_params"]["eps0"], 10.0);
    assert_eq!(v["xcs_params"]["exploit_updates"], true);
    assert!(v["micro_classifiers"].as_u64().unwrap() <= 400, "{v}");
    // Seed 1: 1.711 steps to food over the last 1000 exploit trials, none
    // cut off at the 50-step limit (see the unit test in trials.rs).
    let steps = v["steps_to_food"].as_f64().unwrap();
    assert!((1.6875..=1.8).contains(&steps), "{v}");
    for key in [
        "timed_out_share",
        "exploit_timeouts",
        "optimal_steps",
        "covers",
    ] {
        assert!(v.get(key).is_some(), "missing {key} in {v}");
    }
    // The same seed gives the same figures, the wall time aside.
    let (code, stdout, _) = host_sim(&args);
    assert_eq!(code, 0);
    let mut again = last_json(&stdout);
    for figures in [&mut v, &mut again] {
        figures.as_object_mut().unwrap().remove("seconds");
    }
    assert_eq!(v, again);
    // XCS is the default and says so; the strength learner is named.
    let (code, stdout, _) = host_sim(&["maze", "--trials", "200", "--json"]);
    assert_eq!(code, 0);
    assert_eq!(last_json(&stdout)["learner"], "xcs");
    let (code, stdout, _) =
        host_sim(&["maze", "--learner", "strength", "--trials", "200", "--json"]);
    assert_eq!(code, 0);
    assert_eq!(last_json(&stdout)["learner"], "strength");
    // Its parameter flags do not apply to XCS.
    let (code, _, stderr) = host_sim(&["maze", "--learner", "xcs", "--bid-tax", "0.2"]);
    assert_ne!(code, 0);
    assert!(stderr.contains("do not apply to XCS"), "{stderr}");
}

#[test]
fn a_maze_whose_food_is_beyond_the_step_limit_is_refused() {
    let dir = scratch_dir("maze-limit");
    // A 256 x 256 open torus with one food: the farthest cell is 128 steps away.
    let mut open = vec![".".repeat(256); 256];
    open[0].replace_range(0..1, "F");
    let map = dir.join("open.txt");
    std::fs::write(&map, open.join("\n")).unwrap();
    let map = map.to_str().unwrap();
    let out = dir.join("mz");
    let out = out.to_str().unwrap();
    let (code, _, stderr) = host_sim(&["maze", "--map", map, "--trials", "4", "--out", out]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("the farthest empty cell is 128 steps from food, more than a trial's 50"),
        "{stderr}"
    );
    assert!(stderr.contains("--step-limit 128"), "{stderr}");
    // Allowed the steps, every trial is counted honestly, timed out or not.
    let (code, stdout, stderr) = host_sim(&[
        "maze",
        "--map",
        map,
        "--trials",
        "4",
        "--step-limit",
        "128",
        "--out",
        out,
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let v = last_json(&stdout);
    assert_eq!(v["step_limit"], 128);
    assert!(v["exploit_timeouts"].as_u64().unwrap() <= 2, "{v}");
    let share = v["timed_out_share"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&share), "{v}");
    // Food that some empty cell cannot reach has no optimum to report.
    let walled = dir.join("walled.txt");
    std::fs::write(&walled, ".....\n.OOO.\n.O.O.\n.OOO.\nF....\n").unwrap();
    let (code, _, stderr) = host_sim(&["maze", "--map", walled.to_str().unwrap(), "--trials", "4"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("line 3, column 3: no food can be reached"),
        "{stderr}"
    );
}

#[test]
fn mux_and_maze_write_their_curves_into_out() {
    let dir = scratch_dir("curves");
    let mux = dir.join("mux");
    let (code, stdout, stderr) =
        host_sim(&["mux", "--trials", "2000", "--out", mux.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("wrote "), "{stdout}");
    let csv = std::fs::read_to_string(mux.join("curve.csv")).unwrap();
    assert!(csv.starts_with("trial,exploit_accuracy\n"));
    assert_eq!(csv.lines().count(), 1 + 20);
    let svg = std::fs::read_to_string(mux.join("curve.svg")).unwrap();
    assert!(svg.starts_with("<svg"));
    // The axes say what the data count, and the legend names the series whole.
    let texts = svg_texts(&mux.join("curve.svg"));
    for text in [
        "trial",
        "exploit accuracy",
        "right answers, last 1000 exploit trials",
    ] {
        assert!(texts.iter().any(|t| t == text), "{text} not in {texts:?}");
    }
    // Every exploit answer: the even trials, 1 right, 0 wrong.
    let answers = std::fs::read_to_string(mux.join("exploits.csv")).unwrap();
    let rows: Vec<(u32, u32)> = answers
        .lines()
        .skip(1)
        .map(|l| {
            let (trial, right) = l.split_once(',').unwrap();
            (trial.parse().unwrap(), right.parse().unwrap())
        })
        .collect();
    assert!(answers.starts_with("trial,right\n"));
    assert_eq!(rows.len(), 1000);
    assert!(rows
        .iter()
        .enumerate()
        .all(|(i, &(t, r))| t == 2 * (i as u32 + 1) && r <= 1));
    // A second run into the same directory needs --force, as train's does.
    let (code, _, stderr) = host_sim(&["mux", "--trials", "2000", "--out", mux.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(stderr.contains("--force"), "{stderr}");
    let maze = dir.join("maze");
    let (code, _, stderr) = host_sim(&["maze", "--trials", "200", "--out", maze.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    let csv = std::fs::read_to_string(maze.join("curve.csv")).unwrap();
    assert!(csv.starts_with("trial,steps_to_food\n"), "{csv}");
    // The woods plot is in steps to food, with the optimum as a line.
    let texts = svg_texts(&maze.join("curve.svg"));
    for text in ["trial", "steps to food", "optimum 1.69 steps"] {
        assert!(texts.iter().any(|t| t == text), "{text} not in {texts:?}");
    }
    // The optimum's dashes: many short black segments.
    let svg = std::fs::read_to_string(maze.join("curve.svg")).unwrap();
    let dashes = svg
        .matches(r##"<polyline fill="none" opacity="1" stroke="#000000" stroke-width="2""##)
        .count();
    assert!(dashes > 20, "{dashes} dashes");
    let steps = std::fs::read_to_string(maze.join("exploits.csv")).unwrap();
    assert!(steps.starts_with("trial,steps\n"));
    assert_eq!(steps.lines().count(), 1 + 100);
}

#[test]
fn exploits_csv_recomputes_pairs_to_99() {
    // XCSF's count from the file: the first pair whose last 1000 exploit
    // answers hold 990 right ones.
    let out = scratch_dir("exploits").join("mux");
    let (code, stdout, stderr) = host_sim(&[
        "mux",
        "--learner",
        "xcs",
        "--trials",
        "8000",
        "--seed",
        "2",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let v = last_json(&stdout);
    let answers = std::fs::read_to_string(out.join("exploits.csv")).unwrap();
    let right: Vec<u32> = answers
        .lines()
        .skip(1)
        .map(|l| l.split_once(',').unwrap().1.parse().unwrap())
        .collect();
    let pair = (1000..=right.len())
        .find(|&n| right[n - 1000..n].iter().sum::<u32>() >= 990)
        .map(|n| n as u64);
    assert_eq!(v["pairs_to_99"].as_u64(), pair, "{v}");
    assert!(pair.is_some());
}

#[test]
fn maze_runs_from_any_directory_on_its_built_in_map() {
    let elsewhere = scratch_dir("elsewhere");
    let out = Command::new(env!("CARGO_BIN_EXE_host-sim"))
        .args(["maze", "--trials", "200", "--json"])
        .current_dir(&elsewhere)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let stdout = String::from_utf8(out.stdout).unwrap();
    let v = last_json(&stdout);
    assert_eq!(v["map"], "built-in woods1");
    assert_eq!(v["optimal_steps"], 1.6875);
}

#[test]
fn bad_input_gets_a_clear_error() {
    // Each case's arguments, split at spaces, and what its error says.
    let cases = [
        ("mux --bits 7", "not a multiplexer size"),
        (
            "mux --population 100",
            "population size 100 is not supported",
        ),
        (
            "mux --learner strength --bid-coefficient 2",
            "--bid-coefficient 2: bid_coefficient must be in (0, 1)",
        ),
        ("mux --numeric i8", "invalid value 'i8'"),
        ("mux --window 18446744073709551615", "is not in 1..=100000"),
        ("mux --window 1000000000", "is not in 1..=100000"),
        ("mux --reward NaN", "--reward NaN: must be in (0, 10000]"),
        (
            "compare --steps 18446744073709551615",
            "is not in 0..=100000000",
        ),
        ("mux --reward=-100", "--reward -100: must be in (0, 10000]"),
        ("train --reward NaN", "--reward NaN: must be in (0, 10000]"),
        (
            "train --penalty NaN",
            "--penalty NaN: must be in [0, 30000]",
        ),
        (
            "train --penalty=-100",
            "--penalty -100: must be in [0, 30000]",
        ),
        (
            "train --bid-coefficient 1e-6",
            "--bid-coefficient 0.000001: i16f16 holds it as 0",
        ),
        (
            "train --numeric i20f12 --life-tax 0.0001",
            "--life-tax 0.0001: i20f12 holds it as 0",
        ),
        (
            "train --life-tax 1 --bid-tax 1",
            "--life-tax 1: life_tax must be in [0, 1)",
        ),
        (
            "train --ga-period 1 --ga-pairs 255 --crowding-factor 255",
            "--ga-pairs 255: ga_pairs must be between 1 and 4",
        ),
        (
            "train --episode-limit 4294967295",
            "episode_limit must be between 1 and 10000",
        ),
        ("train --eval-steps 0", "0 is not in 1..=10000000"),
        ("show --rules /dev/zero", "larger than 1048576 bytes"),
        ("eval --rules /dev/zero", "larger than 1048576 bytes"),
        (
            "maze --map /nonexistent/map.txt",
            "cannot read /nonexistent/map.txt",
        ),
        // A reward the strength type holds as zero teaches nothing.
        (
            "mux --reward 1e-7",
            "--reward 0.0000001: i16f16 holds it as 0",
        ),
        (
            "train --reward 1e-7",
            "--reward 0.0000001: i16f16 holds it as 0",
        ),
        (
            "train --penalty 0.00001 --numeric i20f12",
            "--penalty 0.00001: i20f12 holds it as 0",
        ),
        (
            "compare --reward 1e-7 --numerics f32,i16f16",
            "--reward 0.0000001: i16f16 holds it as 0",
        ),
        ("train --shaping-cap 0", "0 is not in 1.."),
        ("maze --step-limit 0", "0 is not in 1..=100000"),
    ];
    for (args, expected) in cases {
        let args: Vec<&str> = args.split(' ').collect();
        let (code, _, stderr) = host_sim(&args);
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
    }
}

#[test]
fn runs_estimated_above_an_hour_are_refused_without_long() {
    let dir = scratch_dir("long-runs");
    let maps = vec![concat!(env!("CARGO_MANIFEST_DIR"), "/../maps/corridors.txt"); 257].join(",");
    let cases = [
        (
            format!(
                "compare --steps 100000000 --seeds 1000 --out {}/c",
                dir.display()
            ),
            "compare: 400000000000 cycles would take about",
        ),
        (
            format!(
                "eval --rules {}/none.lcsr --generated 1000 --steps 10000000",
                dir.display()
            ),
            "eval: 10000000000 cycles would take about 1.8 h",
        ),
        (
            format!(
                "maze --trials 100000000 --step-limit 100000 --population 1600 --out {}/m",
                dir.display()
            ),
            "maze: 100000000 trials would take about",
        ),
        (
            format!("train --maps {maps} --out {}/t", dir.display()),
            "--maps: 257 maps, at most 256",
        ),
    ];
    for (args, expected) in cases {
        let args: Vec<&str> = args.split(' ').collect();
        let (code, _, stderr) = host_sim(&args);
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        if expected.contains("would take") {
            assert!(stderr.contains("pass --long"), "{stderr}");
        }
    }
    assert!(
        std::fs::read_dir(&dir).unwrap().next().is_none(),
        "nothing written"
    );
}

#[test]
fn a_run_off_a_terminal_reports_its_progress_in_lines() {
    let out = scratch_dir("progress-lines");
    let out = out.to_str().unwrap();
    let run = Command::new(env!("CARGO_BIN_EXE_host-sim"))
        .args([
            "train",
            "--steps",
            "60000",
            "--eval-steps",
            "100",
            "--out",
            out,
            "--json",
        ])
        .env("HOST_SIM_PROGRESS_SECONDS", "0")
        .output()
        .unwrap();
    let stderr = String::from_utf8(run.stderr).unwrap();
    assert!(run.status.success(), "{stderr}");
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("host-sim: train: "))
        .collect();
    assert!(lines.len() >= 2, "{stderr}");
    assert!(lines[0].contains(" of 60000 cycles ("), "{}", lines[0]);
    // stdout stays one JSON line.
    let stdout = String::from_utf8(run.stdout).unwrap();
    assert_eq!(stdout.lines().count(), 1, "{stdout}");
}

#[test]
fn bad_map_names_line_and_column() {
    let dir = std::env::temp_dir().join(format!("host-sim-map-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.txt");
    std::fs::write(&path, ".....\n.OXF.\n.....\n").unwrap();
    let (code, _, stderr) = host_sim(&["maze", "--map", path.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(stderr.contains("line 2, column 3"), "{stderr}");
}

/// What the `<text>` elements of the SVG picture `file` say, read as XML.
fn svg_texts(file: &std::path::Path) -> Vec<String> {
    let svg = std::fs::read_to_string(file).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").trim().to_string())
        .collect()
}

/// A short `train` (2,000 steps, 100 frozen cycles) into `out`, with `more`.
fn train_briefly(out: &std::path::Path, more: &[&str]) -> (i32, String, String) {
    train_into(out, &["--steps", "2000", "--eval-steps", "100"], more)
}

/// `train` with `flags` and `more` into `out`.
fn train_into(out: &std::path::Path, flags: &[&str], more: &[&str]) -> (i32, String, String) {
    let mut args = vec!["train"];
    args.extend_from_slice(flags);
    args.extend_from_slice(&["--out", out.to_str().unwrap()]);
    args.extend_from_slice(more);
    host_sim(&args)
}

#[test]
fn train_writes_its_outputs_and_eval_and_show_read_them() {
    let out = scratch_dir("train");
    let out_str = out.to_str().unwrap();
    // Every node on its classifier system, so that `show` lists all five
    // (the default's XCS nodes have a test of their own below).
    let (code, stdout, stderr) = host_sim(&[
        "train",
        "--learner",
        "strength",
        "--steps",
        "20000",
        "--eval-steps",
        "2000",
        "--out",
        out_str,
        "--bid-noise",
        "0.125",
        "--trace",
        out.join("trace.csv").to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let v = last_json(&stdout);
    // The trace has a row per cycle, and the paper's ratio is the mean of its
    // `correct` column: the controller's own move judged on every cycle.
    let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    // The size a large trace is announced with bounds the real one closely.
    let lists = Some((
        lcs_nostd::robot::Inputs::Needed,
        lcs_nostd::robot::Wiring::Raw,
    ));
    let bound = host_sim::session::trace_bytes(20000, lists) as usize;
    assert!(
        trace.len() <= bound && trace.len() > bound * 9 / 10,
        "{}",
        trace.len()
    );
    // Every bit string is marked (so a reader guessing types, pandas, keeps
    // it as text): the moves, the posts and each list entry. The checks
    // below read the bits alone.
    let mark = host_sim::session::BITS;
    let first: Vec<&str> = trace.lines().nth(1).unwrap().split(',').collect();
    for (i, cell) in first.iter().enumerate() {
        let bits = cell.split(' ').all(|e| {
            e.strip_prefix(mark)
                .is_some_and(|b| !b.is_empty() && b.bytes().all(|c| c == b'0' || c == b'1'))
        });
        assert_eq!(
            bits,
            [2, 3, 4].contains(&i) || (7..12).contains(&i) || i >= 17,
            "{cell}"
        );
    }
    let trace = trace
        .replace(&format!(",{mark}"), ",")
        .replace(&format!(" {mark}"), " ");
    let mut lines = trace.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for column in [
        "step",
        "phase",
        "percept",
        "controller_move",
        "executed_move",
        "teacher_drives",
        "correct",
        "posted_chase",
        "posted_final",
    ] {
        assert!(header.contains(&column), "missing column {column}");
    }
    let at = |name: &str| header.iter().position(|&c| c == name).unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 20_000);
    let correct = rows.iter().filter(|r| r[at("correct")] == "1").count();
    let cumulative = v["cumulative_correct_ratio"].as_f64().unwrap();
    assert!((cumulative - correct as f64 / rows.len() as f64).abs() < 1e-12);
    // The raw lists, as logged, hold verbatim detector bits and posts:
    // AVOID's and FINAL's ring entries are the percept's bits 6-13 under
    // the detectors' tag, and FINAL's first entry is SELECT's post.
    for r in &rows {
        let ring = format!("{}000", &r[at("percept")][6..14]);
        let avoid: Vec<&str> = r[at("list_avoid")].split(' ').collect();
        let last: Vec<&str> = r[at("list_final")].split(' ').collect();
        assert_eq!((avoid.len(), last.len()), (2, 3), "{r:?}");
        assert!(
            avoid.contains(&ring.as_str()) && last.contains(&ring.as_str()),
            "{r:?}"
        );
        assert_eq!(&last[0][..4], r[at("posted_select")], "{r:?}");
        assert_eq!(r[at("list_chase")].len(), 4, "{r:?}");
    }
    // The speed of learning, recomputed from the same column: the first
    // cycle whose last 1000 moves hold at least 95% (99%) correct ones, and
    // the ratio over the learning phases' rows alone.
    let right: Vec<u32> = rows
        .iter()
        .map(|r| u32::from(r[at("correct")] == "1"))
        .collect();
    let first_at = |threshold: f64| {
        (1000..=right.len())
            .find(|&end| {
                f64::from(right[end - 1000..end].iter().sum::<u32>()) / 1000.0 >= threshold
            })
            .map(|end| rows[end - 1][at("step")].parse::<u64>().unwrap())
    };
    assert_eq!(v["cycles_to_095"].as_u64(), first_at(0.95), "{v}");
    assert_eq!(v["cycles_to_099"].as_u64(), first_at(0.99), "{v}");
    let learning: Vec<u32> = rows
        .iter()
        .zip(&right)
        .filter(|(r, _)| r[at("phase")] != "operation")
        .map(|(_, &c)| c)
        .collect();
    let learning_ratio = f64::from(learning.iter().sum::<u32>()) / learning.len() as f64;
    assert!((v["learning_correct_ratio"].as_f64().unwrap() - learning_ratio).abs() < 1e-12);
    // Every row's verdict is the teacher's on the controller's move, even
    // while the trainer drives the robot with its own.
    let mut driven_apart = 0;
    for row in &rows {
        let percept = lcs_nostd::Message::from_str_bits(row[at("percept")]).unwrap();
        let percept = lcs_nostd::robot::Percept::from_message(percept).unwrap();
        let read = |column: &str| {
            let bits = lcs_nostd::Message::from_str_bits(row[at(column)]).unwrap();
            lcs_nostd::robot::Move::from_message(bits).unwrap()
        };
        let judged =
            host_sim::env::teacher::correct_move(&percept).accepts(read("controller_move"));
        assert_eq!(row[at("correct")] == "1", judged, "step {}", row[0]);
        assert_eq!(row[at("controller_move")], row[at("posted_final")]);
        driven_apart += (row[at("teacher_drives")] == "1"
            && row[at("executed_move")] != row[at("controller_move")])
            as usize;
    }
    assert!(driven_apart > 0);
    // The rules file keeps the parameters, so eval runs the rules under them.
    let saved = std::fs::read(out.join("rules.lcsr")).unwrap();
    let (header, _) = host_sim::report::rules_file::decode(&saved).unwrap();
    assert_eq!(header.params.bid_noise, 0.125);
    for key in [
        "mode",
        "numeric",
        "seed",
        "steps",
        "exploit_correct_ratio",
        "cumulative_correct_ratio",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["mode"], "modular");
    assert_eq!(v["numeric"], "i16f16");
    assert_eq!(v["phases"].as_array().unwrap().len(), 4);
    assert!(v["specificity"]["AVOID"].as_f64().is_some());
    for file in [
        "curve.csv",
        "curve.svg",
        "rules.lcsr",
        "rules.txt",
        "path.svg",
    ] {
        assert!(out.join(file).metadata().unwrap().len() > 0, "{file}");
    }
    // The curve names every phase and marks its frozen exploit ratio.
    let curve = svg_texts(&out.join("curve.svg"));
    for phase in v["phases"].as_array().unwrap() {
        let name = phase["name"].as_str().unwrap();
        assert!(curve.iter().any(|t| t == name), "{name}: {curve:?}");
        let exploit = format!("{:.4}", phase["exploit_ratio"].as_f64().unwrap());
        assert!(curve.contains(&exploit), "{exploit}: {curve:?}");
    }
    // The picture says how its episode ended, and numbers its steps.
    let path = svg_texts(&out.join("path.svg"));
    assert!(
        path.iter().any(|t| t.contains(" moves correct (")),
        "{path:?}"
    );
    assert!(path.iter().any(|t| t.parse::<u32>().is_ok()), "{path:?}");
    let rules = out.join("rules.lcsr");
    let rules = rules.to_str().unwrap();
    let (code, stdout, _) = host_sim(&["eval", "--rules", rules, "--steps", "2000", "--json"]);
    assert_eq!(code, 0);
    let e = last_json(&stdout);
    // By default eval runs the rules in the world training evaluated them in.
    assert_eq!(e["exploit_correct_ratio"], v["exploit_correct_ratio"]);
    for key in [
        "task",
        "teacher_task",
        "pursuer_task",
        "catch_rate_vs_teacher",
    ] {
        assert_eq!(e[key], v[key], "{key}");
    }
    let (code, stdout, _) = host_sim(&["show", "--rules", rules]);
    assert_eq!(code, 0);
    assert!(stdout.starts_with("rules of a modular controller: i16f16 strengths"));
    // One home: rules.txt is what show prints.
    assert_eq!(
        std::fs::read_to_string(out.join("rules.txt")).unwrap(),
        stdout
    );
    // No condition such as `##01` at the start of a line reads as a heading.
    assert!(stdout.lines().all(|line| !line.starts_with('#')));
    for node in ["CHASE", "ESCAPE", "AVOID", "SELECT", "FINAL"] {
        assert!(
            stdout.contains(&format!("\n{node}: 32 classifiers as ")),
            "{node}"
        );
    }
    assert!(stdout.contains("if object "), "CHASE's fields decoded");
    // The default wiring is raw: AVOID reads the ring and SELECT's move as
    // they are, and posts a move in world directions.
    let avoid = &stdout[stdout.find("\nAVOID: ").unwrap()..stdout.find("\nSELECT: ").unwrap()];
    assert!(
        avoid.contains("SELECT's move") && avoid.contains("detectors "),
        "AVOID's raw list decoded: {avoid}"
    );
    assert!(!avoid.contains(" of the intended move"), "{avoid}");
    let (code, stdout, stderr) = host_sim(&["show", "--rules", rules, "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let shown = last_json(&stdout);
    assert_eq!(shown["mode"], "modular");
    for node in ["CHASE", "ESCAPE", "AVOID", "SELECT", "FINAL"] {
        let system = &shown["systems"][node];
        let rules = system["rules"].as_array().unwrap();
        // Copies merge: the counts sum to the classifiers, every pattern once.
        let counts: u64 = rules.iter().map(|r| r["count"].as_u64().unwrap()).sum();
        assert_eq!(counts, system["capacity"].as_u64().unwrap(), "{node}");
        let mut patterns: Vec<&str> = rules.iter().map(|r| r["rule"].as_str().unwrap()).collect();
        patterns.sort();
        patterns.dedup();
        assert_eq!(patterns.len(), rules.len(), "{node}");
        let strengths: Vec<f64> = rules
            .iter()
            .map(|r| r["strength"].as_f64().unwrap())
            .collect();
        assert!(
            strengths.windows(2).all(|w| w[0] >= w[1]),
            "{node}: strongest first"
        );
        for rule in rules {
            for key in [
                "specificity",
                "any_fields",
                "conditions",
                "action",
                "meaning",
            ] {
                assert!(rule.get(key).is_some(), "{node}: missing {key}");
            }
        }
    }
    let chase = &shown["systems"]["CHASE"]["rules"][0]["conditions"][0][0]["fields"];
    assert!(chase.get("object").is_some() && chase.get("emergency").is_some());
}

#[test]
fn train_says_what_it_ran_and_what_each_column_counts() {
    let out = scratch_dir("explained");
    let (code, stdout, stderr) = train_briefly(&out, &["--seed", "3", "--numeric", "f32"]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.starts_with("train: modular mode, 2000 steps, f32 strengths, seed 3"),
        "{stdout}"
    );
    assert!(stdout.contains("training world: the built-in paper map (24x16)"));
    // The evaluation seed, and where it comes from.
    let evaluation = format!(
        "evaluation world: the built-in paper map, seed {} (from --seed 3: evaluation_seed(3), \
         which eval of its rules takes by default), 100 frozen cycles",
        host_sim::train::robot::evaluation_seed(3)
    );
    assert!(stdout.contains(&evaluation), "{stdout}");
    // A legend entry under the table for every column.
    for column in [
        "steps",
        "driver",
        "cumulative",
        "window",
        "exploit",
        "catches",
        "own ratio",
        "specificity",
        "task",
    ] {
        let entry = format!("\n{column:<12}");
        assert!(
            stdout.contains(&entry),
            "no legend entry for {column}: {stdout}"
        );
    }
    assert!(stdout.contains("frozen after the phase"));
    // The task figures: a row for the controller and each baseline policy.
    for row in ["controller", "teacher", "toward", "pursuer", "random"] {
        assert!(
            stdout.lines().any(|l| l.starts_with(&format!("{row:<11} "))
                && l.split_whitespace().count() >= 5),
            "no task row for {row}: {stdout}"
        );
    }
    assert!(stdout.contains("\ncatch rate vs teacher: "), "{stdout}");
    let elapsed = stdout.lines().last().unwrap();
    assert!(
        elapsed.starts_with("elapsed ") && elapsed.ends_with(" s"),
        "{elapsed}"
    );
    // eval names its world too, and says whether it is training's.
    let rules = out.join("rules.lcsr");
    let (code, stdout, _) =
        host_sim(&["eval", "--rules", rules.to_str().unwrap(), "--steps", "100"]);
    assert_eq!(code, 0);
    let seed = host_sim::train::robot::evaluation_seed(3);
    assert!(
        stdout.contains(&format!(
            "\nevaluation world: the built-in paper map, seed {seed} (the training's evaluation \
             world, from --seed 3: evaluation_seed(3), which eval of its rules takes by default), \
             100 frozen cycles\n"
        )),
        "{stdout}"
    );
    let (_, stdout, _) = host_sim(&[
        "eval",
        "--rules",
        rules.to_str().unwrap(),
        "--steps",
        "100",
        "--seed",
        "5",
        "--json",
    ]);
    let e = last_json(&stdout);
    assert_eq!(e["map"], "the built-in paper map");
    assert_eq!(e["same_seed_as_training"], false);
}

#[test]
fn train_json_holds_the_settings_and_null_for_what_never_ran() {
    let out = scratch_dir("settings");
    let (code, stdout, stderr) = host_sim(&[
        "train",
        "--steps",
        "0",
        "--eval-steps",
        "100",
        "--out",
        out.to_str().unwrap(),
        "--bid-tax",
        "0.125",
        "--mode",
        "monolithic",
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let v = last_json(&stdout);
    assert_eq!(v["params"]["bid_tax"], 0.125);
    assert_eq!(v["params"]["ga_period"], 10);
    assert_eq!(v["steps"], 0);
    assert_eq!(v["seed"], 1);
    assert_eq!(v["numeric"], "i16f16");
    assert_eq!(v["map"], "the built-in paper map");
    assert_eq!(v["evaluation_world"]["cycles"], 100);
    assert_eq!(
        v["evaluation_world"]["seed"],
        host_sim::train::robot::evaluation_seed(1)
    );
    // The monolithic baseline's own penalty (docs/tuning.md).
    assert_eq!(v["training"]["penalty"], 300.0);
    assert!(v["seconds"].as_f64().is_some());
    // No cycle ran: no ratio, not 0.
    assert!(v["cumulative_correct_ratio"].is_null(), "{v}");
    assert!(v["window_correct_ratio"].is_null());
    assert!(v["learning_correct_ratio"].is_null());
    assert!(v["cycles_to_095"].is_null() && v["cycles_to_099"].is_null());
    assert!(v["phases"][0]["cumulative_ratio"].is_null());
    assert!(v["phases"][0]["node_ratios"]["FINAL"]["ratio"].is_null());
    // The monolithic baseline has no CHASE: null, not 0.
    assert!(v["specificity"]["CHASE"].is_null());
    assert!(v["specificity"]["FINAL"].as_f64().is_some());
    assert!(v["node_exploit_ratios"]["CHASE"]["ratio"].is_null());
    // The task figures: the controller's and, in the same world, each
    // baseline policy's; a mean over no catch is null.
    for key in [
        "task",
        "teacher_task",
        "toward_task",
        "pursuer_task",
        "random_task",
    ] {
        for figure in [
            "catches_per_1000",
            "mean_cycles_to_catch",
            "losses",
            "escapes",
            "stuck_episodes",
        ] {
            assert!(v[key].get(figure).is_some(), "missing {key}.{figure}");
        }
    }
    assert!(v["task"]["catches_per_1000"].as_f64().is_some());
    assert!(v["teacher_task"]["catches_per_1000"].as_f64().unwrap() > 0.0);
    let rate = v["task"]["catches_per_1000"].as_f64().unwrap()
        / v["teacher_task"]["catches_per_1000"].as_f64().unwrap();
    assert_eq!(v["catch_rate_vs_teacher"].as_f64(), Some(rate));
    if v["task"]["catches_per_1000"] == 0.0 {
        assert!(v["task"]["mean_cycles_to_catch"].is_null());
    }
}

#[test]
fn show_merges_the_copies_a_rule_base_holds() {
    use host_sim::report::rules_file::{encode, Header};
    use host_sim::train::robot::{robot_params, RobotHierarchy, TrainMode};
    use lcs_nostd::robot::{Inputs, Node, Wiring};
    let mut robot =
        RobotHierarchy::<lcs_nostd::I16F16>::new(robot_params(), 1, Inputs::Needed, Wiring::Raw)
            .unwrap();
    let mut rules = robot.rules();
    let first = rules[Node::Chase].classifiers[0];
    for copy in rules[Node::Chase].classifiers.iter_mut().take(5) {
        *copy = first;
    }
    robot.restore(&rules).unwrap();
    let header = Header::new(
        "i16f16",
        TrainMode::Modular,
        Inputs::Needed,
        1,
        0,
        robot_params(),
    );
    let dir = scratch_dir("copies");
    let path = dir.join("copies.lcsr");
    std::fs::write(&path, encode(&header, &robot.rules())).unwrap();
    let (code, stdout, stderr) = host_sim(&["show", "--rules", path.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let shown = last_json(&stdout);
    let chase = shown["systems"]["CHASE"]["rules"].as_array().unwrap();
    let merged = chase
        .iter()
        .map(|r| r["count"].as_u64().unwrap())
        .max()
        .unwrap();
    assert!(merged >= 5, "five copies show as one rule: {merged}");
    let counts: u64 = chase.iter().map(|r| r["count"].as_u64().unwrap()).sum();
    assert_eq!(counts, 32);
}

#[test]
fn a_rules_file_of_the_other_wiring_is_refused_with_its_wiring_named() {
    use host_sim::report::rules_file::{encode, Header};
    use host_sim::train::robot::{robot_params, RobotHierarchy, TrainMode};
    use lcs_nostd::robot::{Inputs, Wiring};
    let robot = RobotHierarchy::<lcs_nostd::I16F16>::new(
        robot_params(),
        1,
        Inputs::Needed,
        Wiring::Engineered,
    )
    .unwrap();
    let header = Header::new(
        "i16f16",
        TrainMode::Modular,
        Inputs::Needed,
        1,
        0,
        robot_params(),
    );
    let dir = scratch_dir("other-wiring");
    let path = dir.join("engineered.lcsr");
    std::fs::write(&path, encode(&header, &robot.rules())).unwrap();
    let file = path.to_str().unwrap();
    let (code, stdout, stderr) = host_sim(&["show", "--rules", file, "--json"]);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(last_json(&stdout)["wiring"], "engineered");
    let (code, _, stderr) =
        host_sim(&["eval", "--rules", file, "--wiring", "raw", "--steps", "10"]);
    assert_ne!(code, 0);
    assert!(
        stderr.contains("rules trained with the engineered wiring, not the raw one asked for"),
        "{stderr}"
    );
    let (code, _, stderr) = host_sim(&[
        "eval",
        "--rules",
        file,
        "--wiring",
        "engineered",
        "--steps",
        "10",
    ]);
    assert_eq!(code, 0, "{stderr}");
}

#[test]
fn a_corrupt_rules_file_is_refused() {
    let dir = scratch_dir("corrupt");
    let (code, _, _) = train_briefly(&dir, &["--mode", "monolithic"]);
    assert_eq!(code, 0);
    let path = dir.join("rules.lcsr");
    let mut bytes = std::fs::read(&path).unwrap();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0x10;
    let bad = dir.join("bad.lcsr");
    std::fs::write(&bad, &bytes).unwrap();
    for command in ["eval", "show"] {
        let (code, _, stderr) = host_sim(&[command, "--rules", bad.to_str().unwrap()]);
        assert_eq!(code, 2, "{stderr}");
        assert!(stderr.contains("corrupt rules file: CRC-32"), "{stderr}");
    }
    let (code, _, stderr) = host_sim(&["show", "--rules", path.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
}

/// A rules file whose CHASE rule has a condition bit outside its width,
/// the CRC recomputed: it decodes, but is refused, by `eval` and `show`.
#[test]
fn rules_with_masks_no_parser_makes_are_refused() {
    use host_sim::report::rules_file::{decode, decode_body, encode};
    use lcs_nostd::robot::HierarchyRules;
    use lcs_nostd::I16F16;
    let dir = scratch_dir("masks");
    // The strength-based hierarchy's file: five rule bases and nothing else.
    let (code, _, stderr) = train_briefly(&dir, &["--force", "--learner", "strength"]);
    assert_eq!(code, 0, "{stderr}");
    let bytes = std::fs::read(dir.join("rules.lcsr")).unwrap();
    let (header, body) = decode(&bytes).unwrap();
    let mut rules: HierarchyRules<I16F16> = decode_body(&header, body).unwrap();
    rules[lcs_nostd::robot::Node::Chase].classifiers[0].conditions[0].care |= 1 << 20;
    let forged = dir.join("forged.lcsr");
    std::fs::write(&forged, encode(&header, &rules)).unwrap();
    for command in ["eval", "show"] {
        let (code, _, stderr) = host_sim(&[command, "--rules", forged.to_str().unwrap()]);
        assert_eq!(code, 2, "{command}: {stderr}");
        assert!(stderr.contains("invalid rules"), "{command}: {stderr}");
    }
}

#[test]
fn an_earlier_run_is_kept_unless_forced() {
    let dir = scratch_dir("keep");
    let run = |seed: &str, force: bool| {
        let mut more = vec!["--seed", seed];
        if force {
            more.push("--force");
        }
        train_briefly(&dir, &more)
    };
    let (code, _, stderr) = run("1", true);
    assert_eq!(code, 0, "{stderr}");
    let old = std::fs::read(dir.join("rules.lcsr")).unwrap();
    let (code, _, stderr) = run("2", false);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("holds the results of an earlier run"),
        "{stderr}"
    );
    assert!(stderr.contains("--force"), "{stderr}");
    assert_eq!(std::fs::read(dir.join("rules.lcsr")).unwrap(), old);
    let (code, _, stderr) = run("2", true);
    assert_eq!(code, 0, "{stderr}");
    assert_ne!(std::fs::read(dir.join("rules.lcsr")).unwrap(), old);
    let file = dir.join("rules.lcsr");
    let (code, _, stderr) = host_sim(&["train", "--steps", "10", "--out", file.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(stderr.contains("rules.lcsr: not a directory"), "{stderr}");
}

/// `train --force` killed at each of its output writes and renames, and
/// failing with a full disk: `--out` always holds the complete old set of
/// files or the complete new one, never a mix, and no temporary file or
/// directory is left behind once the next run has claimed `--out`.
#[test]
#[ignore = "needs strace: scripts/test-all runs it"]
fn killed_writes_leave_the_old_or_the_new_set() {
    let dir = scratch_dir("killed");
    let out = dir.join("out");
    let out = out.to_str().unwrap();
    let train = |seed: &str, out: &str| {
        vec![
            env!("CARGO_BIN_EXE_host-sim").to_string(),
            "train".into(),
            "--steps".into(),
            "2000".into(),
            "--eval-steps".into(),
            "100".into(),
            "--seed".into(),
            seed.into(),
            "--out".into(),
            out.into(),
            "--force".into(),
        ]
    };
    let run = |prefix: &[&str], args: Vec<String>| {
        Command::new(prefix[0])
            .args(&prefix[1..])
            .args(&args)
            .output()
            .expect("strace runs")
    };
    let set = |d: &str| -> Vec<Vec<u8>> {
        let d = std::path::Path::new(d);
        let files = host_sim::session::TRAIN_FILES;
        files.map(|f| std::fs::read(d.join(f)).unwrap()).to_vec()
    };
    let reference = |seed: &str| {
        let fresh = dir.join(format!("seed-{seed}"));
        let fresh = fresh.to_str().unwrap();
        assert!(run(&["env"], train(seed, fresh)).status.success());
        set(fresh)
    };
    let (old, new) = (reference("1"), reference("2"));
    let mut outcomes = std::collections::BTreeSet::new();
    for (syscall, action) in [
        ("write", "signal=KILL"),
        ("rename", "signal=KILL"),
        ("renameat2", "signal=KILL"),
        ("unlink", "signal=KILL"),
        ("rmdir", "signal=KILL"),
        ("write", "error=ENOSPC"),
    ] {
        for when in 1..=6 {
            assert!(run(&["env"], train("1", out)).status.success());
            assert!(set(out) == old, "the old set is in place");
            let inject = format!("inject={syscall}:{action}:when={when}");
            let done = run(
                &["strace", "-f", "-o", "/dev/null", "-e", &inject],
                train("2", out),
            );
            let now = set(out);
            assert!(now == old || now == new, "{inject}: a mix of two sets");
            if action == "error=ENOSPC" {
                assert_eq!(done.status.code(), Some(2), "{inject}");
            }
            outcomes.insert((syscall, action, now == new));
        }
    }
    // What a killed run left, the next claim of --out removes.
    assert!(run(&["env"], train("1", out)).status.success());
    let stray: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .chain(std::fs::read_dir(out).unwrap())
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|name| name.starts_with('.'))
        .collect();
    assert!(stray.is_empty(), "{stray:?} left behind");
    // The kills did land at different points: some before the new set, some after.
    assert!(outcomes.contains(&("write", "signal=KILL", false)));
    assert!(outcomes
        .iter()
        .any(|(_, a, new)| *a == "signal=KILL" && *new));
}

/// A directory that cannot be synced after the rename that put an output
/// in place: a warning that says so, not a failure, for a set and a page.
#[test]
#[ignore = "needs strace: scripts/test-all runs it"]
fn an_unsynced_rename_is_a_warning_not_a_failure() {
    let dir = scratch_dir("unsynced");
    let out = dir.join("out");
    let (code, _, stderr) = train_briefly(&out, &[]);
    assert_eq!(code, 0, "{stderr}");
    let old = std::fs::read(out.join("rules.lcsr")).unwrap();
    let page = dir.join("pages").join("replay.html");
    let rules = out.join("rules.lcsr");
    let train = vec![
        "train",
        "--steps",
        "2000",
        "--eval-steps",
        "100",
        "--seed",
        "2",
        "--force",
        "--out",
    ];
    let runs = [
        (train, out.to_str().unwrap(), dir.clone()),
        (
            vec![
                "replay",
                "--rules",
                rules.to_str().unwrap(),
                "--steps",
                "5",
                "--out",
            ],
            page.to_str().unwrap(),
            dir.join("pages"),
        ),
    ];
    std::fs::create_dir_all(dir.join("pages")).unwrap();
    for (args, path, synced) in runs {
        // Only the fsync of the directory the rename is in fails.
        let done = Command::new("strace")
            .args(["-f", "-o", "/dev/null", "-P", synced.to_str().unwrap()])
            .args(["-e", "trace=fsync", "-e", "inject=fsync:error=EIO"])
            .arg(env!("CARGO_BIN_EXE_host-sim"))
            .args(&args)
            .arg(path)
            .output()
            .expect("strace runs");
        let stderr = String::from_utf8_lossy(&done.stderr);
        assert!(done.status.success(), "{args:?}: {stderr}");
        assert!(stderr.contains("warning:"), "{args:?}: {stderr}");
        assert!(stderr.contains("may not be durable"), "{args:?}: {stderr}");
        assert!(std::path::Path::new(path).exists(), "{args:?}");
    }
    assert_ne!(std::fs::read(out.join("rules.lcsr")).unwrap(), old);
}

/// Asserts that a run exited 2 with an error that says `says`.
fn refused((code, _, stderr): (i32, String, String), says: &str) {
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains(says), "{stderr}");
}

/// Runs `setup` (a command needing root, such as `mknod` or `mount`), or
/// says why the test that needs it is skipped: false when it failed.
fn root_setup(test: &str, setup: &[&str]) -> bool {
    let done = Command::new(setup[0]).args(&setup[1..]).output();
    match done {
        Ok(done) if done.status.success() => true,
        Ok(done) => {
            let why = String::from_utf8_lossy(&done.stderr);
            eprintln!("{test}: skipped, `{}` failed: {why}", setup.join(" "));
            false
        }
        Err(e) => {
            eprintln!("{test}: skipped, `{}` cannot run: {e}", setup.join(" "));
            false
        }
    }
}

/// A file's type, as `ls -l` would tell it.
fn kind(path: &std::path::Path) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    let Ok(meta) = std::fs::symlink_metadata(path) else {
        return "missing";
    };
    let t = meta.file_type();
    match () {
        _ if t.is_symlink() => "symlink",
        _ if t.is_char_device() => "char device",
        _ if t.is_fifo() => "fifo",
        _ if t.is_dir() => "directory",
        _ => "file",
    }
}

#[test]
fn a_trace_or_page_goes_into_special_files_and_never_over_a_link() {
    let dir = scratch_dir("special");
    let out = dir.join("out");
    let null = dir.join("null");
    let page_link = dir.join("page-link");
    std::os::unix::fs::symlink("/proc/self/fd/1", &page_link).unwrap();
    let trace_link = dir.join("trace-link");
    std::os::unix::fs::symlink(dir.join("elsewhere.csv"), &trace_link).unwrap();
    refused(
        train_briefly(&out, &["--trace", trace_link.to_str().unwrap()]),
        "a symbolic link",
    );
    assert_eq!(kind(&trace_link), "symlink");
    let (code, _, stderr) = train_briefly(&out, &["--force"]);
    assert_eq!(code, 0, "{stderr}");
    let rules = out.join("rules.lcsr");
    let rules = rules.to_str().unwrap();
    let replay = |page: &std::path::Path, more: &[&str]| {
        let mut args = vec!["replay", "--rules", rules, "--steps", "5"];
        args.extend_from_slice(&["--out", page.to_str().unwrap()]);
        args.extend_from_slice(more);
        host_sim(&args)
    };
    refused(replay(&page_link, &["--force"]), "a symbolic link");
    assert_eq!(kind(&page_link), "symlink");

    // A FIFO is written through, with no --force: a reader gets every row.
    let fifo = dir.join("fifo");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    let (code, _, stderr) = train_briefly(&out, &["--force", "--trace", fifo.to_str().unwrap()]);
    // A run that never opened the FIFO would leave the reader waiting: an
    // opening that does not wait for a reader ends its wait.
    use std::os::unix::fs::OpenOptionsExt;
    let no_wait = nix::fcntl::OFlag::O_NONBLOCK.bits();
    let _ = std::fs::File::options()
        .write(true)
        .custom_flags(no_wait)
        .open(&fifo);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(reader.join().unwrap().lines().count(), 2001);
    assert_eq!(kind(&fifo), "fifo");

    // `-`: the trace on stdout, alone; the report goes to stderr.
    let (code, stdout, stderr) = train_briefly(&out, &["--force", "--trace", "-"]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.starts_with("step,phase,"), "{stdout}");
    assert_eq!(stdout.lines().count(), 2001);
    assert!(stderr.contains("wrote "), "{stderr}");
    let (code, stdout, stderr) = replay(std::path::Path::new("-"), &[]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.starts_with("<!DOCTYPE html>"), "{stdout}");
    assert!(stderr.starts_with("wrote - (5 frames"), "{stderr}");

    // Private device nodes only, never the system's.
    if !root_setup(
        "special files",
        &["mknod", null.to_str().unwrap(), "c", "1", "3"],
    ) {
        return;
    }
    for force in [&["--force"][..], &[]] {
        let mut more = vec!["--trace", null.to_str().unwrap()];
        more.extend_from_slice(force);
        let (code, _, stderr) = train_briefly(&dir.join("out-null"), &more);
        assert_eq!(code, 0, "{more:?}: {stderr}");
        assert_eq!(kind(&null), "char device", "{more:?}");
        std::fs::remove_dir_all(dir.join("out-null")).unwrap();
    }
    let (code, _, stderr) = replay(&null, &["--force"]);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(kind(&null), "char device");
}

#[test]
fn only_regular_files_of_a_run_are_replaced() {
    let dir = scratch_dir("not-regular");
    let target = dir.join("target.txt");
    std::fs::write(&target, "keep").unwrap();
    // Each command, with --force and --out its own directory.
    let check = |command: &str, name: &str| {
        let mut args: Vec<&str> = command.split(' ').collect();
        let out = dir.join(args[0]);
        std::fs::create_dir_all(&out).unwrap();
        let link = out.join(name);
        std::os::unix::fs::symlink(&target, &link).unwrap();
        args.extend(["--force", "--out", out.to_str().unwrap()]);
        refused(host_sim(&args), "not a regular file");
        assert_eq!(kind(&link), "symlink", "{command}");
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep");
    };
    check("train --steps 10", "rules.txt");
    check("mux --trials 10", "curve.svg");
    check("compare --seeds 1 --steps 10", "report.md");
}

#[test]
fn a_trace_that_is_an_output_or_a_dangling_out_is_refused() {
    let dir = scratch_dir("trace-output");
    let out = dir.join("out");
    let own = out.join("rules.lcsr");
    refused(
        train_briefly(&out, &["--trace", own.to_str().unwrap()]),
        "one of the run's own outputs",
    );
    let dangling = dir.join("dangling");
    std::os::unix::fs::symlink(dir.join("nowhere"), &dangling).unwrap();
    refused(train_briefly(&dangling, &[]), "a symbolic link to nothing");
}

#[test]
fn a_failed_trace_keeps_the_training_and_a_killed_one_is_cleaned() {
    let dir = scratch_dir("trace-fail");
    let small = dir.join("small");
    std::fs::create_dir_all(&small).unwrap();
    // A temporary of a run killed long ago: no process has this id.
    let stale = small.join(".t.csv.tmp-4194305");
    std::fs::write(&stale, "half").unwrap();
    let out = dir.join("out");
    let trace = small.join("t.csv");
    let (code, _, stderr) = train_briefly(&out, &["--trace", trace.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    assert!(!stale.exists(), "a killed run's trace temporary is removed");
    std::fs::remove_file(&trace).unwrap();

    let size = "size=64k";
    let mount = [
        "mount",
        "-t",
        "tmpfs",
        "-o",
        size,
        "tmpfs",
        small.to_str().unwrap(),
    ];
    if !root_setup("a full disk", &mount) {
        return;
    }
    let (code, _, stderr) = train_briefly(&out, &["--force", "--trace", trace.to_str().unwrap()]);
    let _ = Command::new("umount").arg(&small).status();
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains(&format!("cannot write {}", trace.display())),
        "{stderr}"
    );
    assert!(stderr.contains("outputs were written"), "{stderr}");
    for file in host_sim::session::TRAIN_FILES {
        assert!(out.join(file).is_file(), "{file}: {stderr}");
    }
}

#[test]
fn a_very_large_trace_is_announced_with_its_size() {
    use std::io::BufRead;
    let dir = scratch_dir("trace-large");
    let mut run = Command::new(env!("CARGO_BIN_EXE_host-sim"))
        .args(["train", "--steps", "100000000", "--out"])
        .arg(dir.join("out"))
        .arg("--trace")
        .arg(dir.join("t.csv"))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = run.stderr.take().unwrap();
    // The warning comes before training, after at most the run's estimate.
    let reading = std::thread::spawn(move || {
        let mut lines = std::io::BufReader::new(stderr).lines();
        let mut warning = String::new();
        for line in lines.by_ref().take(2).map_while(Result::ok) {
            if line.contains("warning: --trace") {
                warning = line;
                break;
            }
        }
        warning
    });
    let started = std::time::Instant::now();
    while !reading.is_finished() && started.elapsed().as_secs() < 20 {
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let _ = run.kill();
    let _ = run.wait();
    let warning = reading.join().unwrap();
    // 85 bytes of marked moves and flags, 103 of the raw lists' marked
    // entries, 9 of the step number.
    assert!(warning.contains("19.7 GB (197 bytes a row"), "{warning}");
}

#[test]
fn a_second_run_on_one_out_is_refused_while_the_first_runs() {
    let dir = scratch_dir("two-runs");
    let out = dir.join("out");
    let first = Command::new(env!("CARGO_BIN_EXE_host-sim"))
        .args(["train", "--steps", "30000", "--eval-steps", "100", "--out"])
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // The first has claimed --out once its fresh sibling exists.
    let claimed = || {
        std::fs::read_dir(&dir).unwrap().any(|e| {
            e.unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with(".out.new-")
        })
    };
    let started = std::time::Instant::now();
    while !claimed() && started.elapsed().as_secs() < 30 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let (code, _, stderr) = train_briefly(&out, &["--seed", "2"]);
    let first = first.wait_with_output().unwrap();
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    assert_eq!(code, 2, "the second run: {stderr}");
    assert!(stderr.contains("in use by another run"), "{stderr}");
}

#[test]
fn an_unwritable_out_is_refused_before_training() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch_dir("unwritable");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    // Root ignores mode bits: a read-only file system, or (not root) the mode.
    let root = Command::new("id").arg("-u").output().unwrap().stdout == b"0\n";
    let mount = dir.join("ro");
    let out = if root {
        let setup = ["mount", "-t", "tmpfs", "tmpfs", mount.to_str().unwrap()];
        std::fs::create_dir_all(&mount).unwrap();
        if !root_setup("unwritable --out", &setup) {
            return;
        }
        std::fs::create_dir_all(mount.join("out")).unwrap();
        let remount = ["mount", "-o", "remount,ro", mount.to_str().unwrap()];
        if !root_setup("unwritable --out", &remount) {
            let _ = Command::new("umount").arg(&mount).status();
            return;
        }
        mount.join("out")
    } else {
        std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o555)).unwrap();
        out
    };
    let (code, stdout, stderr) = train_briefly(&out, &[]);
    if root {
        let _ = Command::new("umount").arg(&mount).status();
    }
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains(&format!("cannot write {}", out.display())),
        "{stderr}"
    );
    assert!(
        !stdout.contains("training world"),
        "refused before training: {stdout}"
    );
}

#[test]
fn an_out_that_cannot_be_renamed_is_refused() {
    let dir = scratch_dir("unrenamable");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let inside = Command::new(env!("CARGO_BIN_EXE_host-sim"))
        .args(["train", "--steps", "10", "--out", "."])
        .current_dir(&out)
        .output()
        .unwrap();
    let text = |b: Vec<u8>| String::from_utf8(b).unwrap();
    let inside = (
        inside.status.code().unwrap(),
        text(inside.stdout),
        text(inside.stderr),
    );
    refused(inside, "holds the working directory");
    let mount = ["mount", "-t", "tmpfs", "tmpfs", out.to_str().unwrap()];
    if !root_setup("a mount point as --out", &mount) {
        return;
    }
    let done = train_briefly(&out, &[]);
    let _ = Command::new("umount").arg(&out).status();
    refused(done, "a mount point");
}

#[test]
fn bad_world_input_gets_line_and_column() {
    let dir = scratch_dir("world");
    let map = dir.join("map.txt");
    std::fs::write(&map, "G....\n..x..\n....L\n").unwrap();
    let (code, _, stderr) = host_sim(&["train", "--map", map.to_str().unwrap(), "--steps", "10"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("line 2, column 3"), "{stderr}");
    let config = dir.join("world.toml");
    std::fs::write(&config, "lost_radius = 1\nspeed = 3\n").unwrap();
    let (code, _, stderr) = host_sim(&[
        "train",
        "--config",
        config.to_str().unwrap(),
        "--steps",
        "10",
    ]);
    assert_eq!(code, 2);
    assert!(stderr.contains("line 2, column 1"), "{stderr}");
    let (code, _, stderr) = host_sim(&["train", "--lost-radius", "9", "--steps", "10"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("lost_radius"), "{stderr}");
    let (code, _, stderr) = host_sim(&["train", "--mode", "pittsburgh"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("invalid value 'pittsburgh'"), "{stderr}");
}

#[test]
fn ping_reports_the_device_or_a_clear_error() {
    let (code, stdout, _) = host_sim(&["ping", "--numeric", "f32"]);
    assert_eq!(code, 0);
    assert!(
        stdout.contains(&format!(
            "protocol {}, numeric f32, capacities [32, 32, 32, 32, 32]",
            lcs_nostd::protocol::PROTOCOL_VERSION
        )),
        "{stdout}"
    );
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let address = listener.local_addr().unwrap().to_string();
    drop(listener);
    let (code, _, stderr) = host_sim(&["ping", "--link", &format!("tcp:{address}")]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains(&format!("cannot reach the device at tcp:{address}")),
        "{stderr}"
    );
    let port = "serial:/dev/nonexistent-lcs-port@115200";
    let (code, _, stderr) = host_sim(&["ping", "--link", port]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains(&format!("cannot reach the device at {port}")),
        "{stderr}"
    );
    let (code, _, stderr) = host_sim(&["ping", "--link", "qemu", "--firmware", "/nonexistent.elf"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("/nonexistent.elf"), "{stderr}");
    let (code, _, stderr) = host_sim(&["train", "--mode", "monolithic", "--link", "qemu"]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("monolithic baseline runs only in process"),
        "{stderr}"
    );
    let (code, _, stderr) = host_sim(&["ping", "--link", "serial"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("unknown link"), "{stderr}");
}

/// A device on 127.0.0.1 that answers as the in-process one, but whose
/// `Hello` names strength type `numeric` and build `build`, and whose
/// `Stats` count `failed` failed saves: its address.
fn device_claiming(numeric: &str, build: &str, failed: u32) -> String {
    use lcs_nostd::protocol::{encode, Decoder, Device, Response, MAX_FRAME};
    use std::io::{Read, Write};
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let address = listener.local_addr().unwrap().to_string();
    let (numeric, build) = (numeric.to_string(), build.to_string());
    std::thread::spawn(move || {
        let (mut stream, _) = listener.accept().unwrap();
        let mut device: Device<f32> =
            Device::new(host_sim::train::robot::robot_params(), 1, "fake").unwrap();
        let mut buf = [0u8; 512];
        while let Ok(n @ 1..) = stream.read(&mut buf) {
            let mut replies = Vec::new();
            device.receive(&buf[..n], |frame| {
                Decoder::new().feed::<Response>(frame, |reply| replies.push(reply.unwrap()))
            });
            for mut reply in replies {
                match &mut reply.body {
                    Response::Hello(info) => {
                        info.numeric = numeric.as_str().try_into().unwrap();
                        info.build = build.as_str().try_into().unwrap();
                    }
                    Response::Stats { failed_saves, .. } => *failed_saves = failed,
                    _ => {}
                }
                let mut out = [0u8; MAX_FRAME];
                let _ = stream.write_all(encode(&reply, &mut out).unwrap());
            }
        }
    });
    address
}

#[test]
fn what_a_device_names_itself_cannot_drive_the_terminal() {
    let address = device_claiming("\x1b[2Jf32", "\x1b]0;owned\x07", 0);
    let (code, stdout, stderr) = host_sim(&["ping", "--link", &format!("tcp:{address}")]);
    assert_eq!(code, 0, "{stderr}");
    assert!(!stdout.contains('\x1b'), "{stdout:?}");
    assert!(stdout.contains("numeric \\u{1b}[2Jf32"), "{stdout}");
    assert!(stdout.contains("\\u{1b}]0;owned\\u{7}"), "{stdout}");
    // Training an f32 device named otherwise: the error and its hint quote the name.
    let address = device_claiming("\x1b[2Jf32", "fake", 0);
    let link = format!("tcp:{address}");
    let (code, _, stderr) = host_sim(&["train", "--numeric", "f32", "--link", &link]);
    assert_eq!(code, 2);
    assert!(!stderr.contains('\x1b'), "{stderr:?}");
    assert!(stderr.contains("pass --numeric \\u{1b}[2Jf32"), "{stderr}");
}

#[test]
fn ping_says_how_many_saves_failed_on_the_device() {
    let address = device_claiming("f32", "fake", 3);
    let (code, stdout, stderr) = host_sim(&["ping", "--link", &format!("tcp:{address}")]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains("saves of its rules that failed since boot: 3"),
        "{stdout}"
    );
}

fn out_dir(test: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("host-sim-compare-{}-{test}", std::process::id()))
}

/// Two seeds, two types (f64 not listed: it runs as the reference), 2,000 steps.
fn tiny(out: &std::path::Path, json: bool) -> (i32, String, String) {
    let mut args = vec![
        "compare",
        "--seeds",
        "2",
        "--numerics",
        "i16f16,i20f12",
        "--steps",
        "2000",
        "--eval-steps",
        "2000",
        "--jobs",
        "2",
        "--out",
        out.to_str().unwrap(),
    ];
    if json {
        args.push("--json");
    }
    host_sim(&args)
}

#[test]
fn tiny_comparison_fills_every_column() {
    let out = out_dir("table");
    let (code, stdout, stderr) = tiny(&out, false);
    assert_eq!(code, 0, "{stderr}");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    let table: Vec<&str> = report.lines().filter(|l| l.starts_with('|')).collect();
    assert_eq!(table.len(), 4, "header, rule, two rows:\n{report}");
    let columns = table[0].matches('|').count() - 1;
    assert_eq!(columns, 20);
    for row in &table[2..] {
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        assert_eq!(cells.len() - 2, columns, "{row}");
        for cell in &cells[1..cells.len() - 1] {
            assert!(
                !cell.is_empty() && !cell.contains("NaN"),
                "empty cell in {row}"
            );
        }
        assert!(row.contains("not measured (--target-cost)"), "{row}");
    }
    assert!(table[2].starts_with("| i16f16 ") && table[3].starts_with("| i20f12 "));
    // The terminal gets the key columns, narrow, and where the rest is.
    let lines: Vec<&str> = stdout.lines().collect();
    assert!(lines[0].starts_with("numeric "), "{stdout}");
    assert!(lines[1].starts_with("i16f16 ") && lines[2].starts_with("i20f12 "));
    for line in &lines[..3] {
        assert!(line.chars().count() <= 100, "too wide: {line}");
    }
    // Then the task figures, as narrow.
    assert!(
        lines[3].starts_with("numeric  catches per 1000"),
        "{stdout}"
    );
    assert!(lines[4].starts_with("i16f16 ") && lines[5].starts_with("i20f12 "));
    for line in &lines[3..6] {
        assert!(line.chars().count() <= 100, "too wide: {line}");
    }
    let full = format!(
        "what each column means: {}",
        out.join("report.md").display()
    );
    assert!(stdout.contains(&full), "{stdout}");
    let csv = std::fs::read_to_string(out.join("curves.csv")).unwrap();
    assert!(
        csv.lines().count() > 2 * 300,
        "a point every 5 steps per type"
    );
    assert!(csv.lines().nth(1).unwrap().starts_with("i16f16,"));
    let texts = svg_texts(&out.join("curves.svg"));
    for wanted in [
        "i16f16",
        "i20f12",
        "window ratio - f64's",
        "cumulative ratio - f64's",
    ] {
        assert!(texts.iter().any(|t| t == wanted), "{wanted}: {texts:?}");
    }
    std::fs::remove_dir_all(out).unwrap();
}

#[test]
fn tiny_comparison_json_has_every_key() {
    let out = out_dir("json");
    let (code, stdout, stderr) = tiny(&out, true);
    assert_eq!(code, 0, "{stderr}");
    let v = last_json(&stdout);
    for key in [
        "mode",
        "steps",
        "seeds",
        "link",
        "reference",
        "probes",
        "rows",
        "seconds",
        "files",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["reference"], "f64");
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    let spread = ["mean", "min", "max", "sd"];
    for row in rows {
        for key in [
            "exploit",
            "cumulative",
            "catches_per_1000",
            "teacher_catches_per_1000",
            "catch_rate_vs_teacher",
            "stuck_episodes",
        ] {
            for s in spread {
                assert!(row[key][s].is_number(), "{key}.{s} in {row}");
            }
        }
        for s in spread {
            assert!(row["agreement"]["moves"][s].is_number(), "{row}");
            assert!(row["agreement"]["rules"][s].is_number(), "{row}");
        }
        for key in ["exploit_vs_reference_pp", "saturations", "rounding_losses"] {
            assert!(row[key].is_number(), "{key} in {row}");
        }
        for key in ["steps_to_90", "steps_to_95"] {
            for k in ["threshold", "mean_step", "seeds"] {
                assert!(row[key].get(k).is_some(), "{key}.{k} in {row}");
            }
        }
        for k in ["mean_step", "min_step", "never"] {
            assert!(
                row["divergence"].get(k).is_some(),
                "divergence.{k} in {row}"
            );
        }
        for k in [
            "m4f_hierarchy_learn",
            "m4f_learn",
            "m0_learn",
            "m4f_flash",
            "m0_flash",
        ] {
            assert!(row["target_cost"].get(k).is_some(), "target_cost.{k}");
        }
    }
    std::fs::remove_dir_all(out).unwrap();
}

#[test]
fn bad_compare_input_exits_2_with_a_clear_error() {
    let out = out_dir("bad");
    let out = out.to_str().unwrap();
    for (args, message) in [
        (&["--seeds", "0"][..], "0 is not in 1..=1000"),
        (
            &["--seeds", "18446744073709551615"][..],
            "is not in 1..=1000",
        ),
        (
            &["--numerics", "i16f16,i16f16"][..],
            "i16f16 is listed twice",
        ),
        (&["--jobs", "0"][..], "0 is not in 1..=256"),
        (
            &["--numerics", "i20f12", "--life-tax", "0.0001"][..],
            "i20f12 holds it as 0",
        ),
        (
            &["--link", "qemu", "--numerics", "f64"][..],
            "the link qemu has nothing to run",
        ),
        (
            &[
                "--link",
                "tcp:127.0.0.1:1",
                "--jobs",
                "2",
                "--numerics",
                "f32,f64",
            ][..],
            "takes one run at a time",
        ),
        (
            &["--link", "qemu", "--numerics", "i20f12,f32"][..],
            "no i20f12 link firmware",
        ),
        (
            &["--link", "tcp:127.0.0.1:1", "--numerics", "i16f16,f32"][..],
            "one device build",
        ),
        (&["--numerics", "i16f16,q8"][..], "invalid value 'q8'"),
    ] {
        let mut all = vec!["compare", "--steps", "100", "--out", out];
        all.extend_from_slice(args);
        let (code, _, stderr) = host_sim(&all);
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert!(stderr.contains(message), "{args:?}: {stderr}");
    }
}

/// The page's frames: the JSON of its `replay-data` element.
fn replay_data(page: &std::path::Path) -> serde_json::Value {
    let html = std::fs::read_to_string(page).unwrap();
    let open = r#"<script type="application/json" id="replay-data">"#;
    let start = html.find(open).unwrap() + open.len();
    let end = start + html[start..].find("</script>").unwrap();
    serde_json::from_str(&html[start..end]).unwrap()
}

#[test]
fn replay_writes_a_page_and_refuses_what_eval_refuses() {
    let dir = scratch_dir("replay");
    let (code, _, stderr) = train_briefly(&dir, &["--force"]);
    assert_eq!(code, 0, "{stderr}");
    let rules = dir.join("rules.lcsr");
    let rules = rules.to_str().unwrap();
    let page = dir.join("pages").join("replay.html");
    let page_str = page.to_str().unwrap();
    let replay = |more: &[&str]| {
        let mut args = vec!["replay", "--rules", rules, "--out", page_str];
        args.extend_from_slice(more);
        host_sim(&args)
    };
    let (code, stdout, stderr) = replay(&["--steps", "30"]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.starts_with(&format!("wrote {page_str} (30 frames")),
        "{stdout}"
    );
    let data = replay_data(&page);
    assert_eq!(data["frames"].as_array().unwrap().len(), 30);
    // By default the replay shows the world eval evaluates in.
    let (_, eval, _) = host_sim(&["eval", "--rules", rules, "--steps", "30", "--json"]);
    let eval = last_json(&eval);
    assert_eq!(data["about"]["seed"], eval["seed"].to_string().as_str());
    let correct = eval["exploit_correct_ratio"].as_f64().unwrap() * 30.0;
    assert_eq!(data["correct"].as_f64().unwrap(), correct.round());

    let (code, _, stderr) = replay(&["--steps", "30"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("exists already"), "{stderr}");
    assert!(stderr.contains("--force"), "{stderr}");
    let (code, _, stderr) = replay(&["--steps", "40", "--force"]);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(replay_data(&page)["frames"].as_array().unwrap().len(), 40);
    for steps in ["0", "2001"] {
        let (code, _, stderr) = replay(&["--steps", steps, "--force"]);
        assert_eq!(code, 2, "{stderr}");
        assert!(stderr.contains("must hold 1 to 2000"), "{stderr}");
        assert!(stderr.contains("hint: --steps 1 to 2000"), "{stderr}");
    }
    let (code, _, stderr) = host_sim(&["replay", "--rules", rules, "--out", dir.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(stderr.contains("a directory"), "{stderr}");

    // A corrupt rules file: replay says what eval says.
    let mut bytes = std::fs::read(rules).unwrap();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0x10;
    let bad = dir.join("bad.lcsr");
    std::fs::write(&bad, &bytes).unwrap();
    let bad = bad.to_str().unwrap();
    let (_, _, eval_error) = host_sim(&["eval", "--rules", bad]);
    let (code, _, replay_error) =
        host_sim(&["replay", "--rules", bad, "--out", page_str, "--force"]);
    assert_eq!(code, 2);
    assert!(
        replay_error.contains("corrupt rules file"),
        "{replay_error}"
    );
    assert_eq!(replay_error, eval_error);
}

#[test]
fn every_flag_that_takes_a_value_shows_its_default() {
    // Flags with no default: the file to read, a choice of other worlds.
    let without = ["--rules <RULES>", "--generated <GENERATED>"];
    for command in [
        "train", "compare", "eval", "show", "replay", "ping", "mux", "maze",
    ] {
        let (code, stdout, _) = host_sim(&[command, "-h"]);
        assert_eq!(code, 0);
        // Each flag is a line starting with `--`, its help on the same line
        // or the next.
        let lines: Vec<&str> = stdout.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            let flag = line.trim_start();
            if !flag.starts_with("--") || !flag.contains(" <") {
                continue;
            }
            let help = format!("{line} {}", lines.get(i + 1).unwrap_or(&""));
            let exempt = without.iter().any(|w| flag.starts_with(w));
            assert!(help.contains("default") || exempt, "{command}: {help}");
        }
    }
    // The engine's defaults, read from the code, not copied.
    let params = host_sim::train::robot::robot_params();
    let (_, train, _) = host_sim(&["train", "-h"]);
    let line = train
        .lines()
        .skip_while(|l| !l.contains("--bid-coefficient"))
        .nth(1)
        .unwrap();
    assert!(
        line.ends_with(&format!("[default: {}]", params.bid_coefficient)),
        "{line}"
    );
    let (_, mux, _) = host_sim(&["mux", "-h"]);
    let line = mux
        .lines()
        .skip_while(|l| !l.contains("--credit"))
        .nth(1)
        .unwrap();
    assert!(line.contains("[default: action-set]"), "{line}");
    let line = mux
        .lines()
        .skip_while(|l| !l.contains("--mutation"))
        .nth(1)
        .unwrap();
    let mutation = host_sim::train::trials::mux_params().mutation;
    assert!(line.ends_with(&format!("[default: {mutation}]")), "{line}");
}

#[test]
fn paper_is_eq_1_as_written_and_refuses_another_specificity_weight() {
    let dir = std::env::temp_dir().join(format!("host-sim-paper-{}", std::process::id()));
    let rules = |name: &str, flags: &[&str]| {
        let out = dir.join(name);
        let (code, _, stderr) = train_briefly(&out, flags);
        assert_eq!(code, 0, "{stderr}");
        std::fs::read(out.join("rules.lcsr")).unwrap()
    };
    let paper = rules("paper", &["--paper"]);
    assert_eq!(paper, rules("weight-1", &["--specificity-weight", "1"]));
    assert_ne!(paper, rules("default", &[]), "--paper must change the bids");
    refused(
        train_briefly(
            &dir.join("both"),
            &["--paper", "--specificity-weight", "0.5"],
        ),
        "cannot be used with",
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn eval_over_maps_gives_each_maps_figure_and_all_together() {
    let dir = scratch_dir("eval-maps");
    let out = dir.join("out");
    let (code, _, stderr) = train_briefly(&out, &[]);
    assert_eq!(code, 0, "{stderr}");
    let rules = out.join("rules.lcsr");
    let rules = rules.to_str().unwrap();
    let map = |name: &str| format!("{}/../maps/{name}.txt", env!("CARGO_MANIFEST_DIR"));
    let eval = |flags: &[&str]| {
        let mut args = vec!["eval", "--rules", rules, "--steps", "2000", "--json"];
        args.extend_from_slice(flags);
        let (code, stdout, stderr) = host_sim(&args);
        assert_eq!(code, 0, "{stderr}");
        last_json(&stdout)
    };
    let (trap, rooms) = (map("trap"), map("rooms"));
    let both = eval(&["--maps", &format!("{trap},{rooms}")]);
    assert_eq!(both["maps"], 2);
    assert_eq!(both["steps"], 4000);
    for (k, one) in [&trap, &rooms].into_iter().enumerate() {
        // A map of the set is evaluated as `--map` evaluates it alone.
        let alone = eval(&["--map", one]);
        assert_eq!(
            both["map_ratios"][k], alone["exploit_correct_ratio"],
            "{one}"
        );
        assert_eq!(both["map_files"][k], one.as_str());
    }
    let (code, _, stderr) = host_sim(&[
        "eval",
        "--rules",
        rules,
        "--maps",
        &trap,
        "--generated",
        "2",
    ]);
    assert_eq!(code, 2, "{stderr}");
    let missing = dir.join("missing.txt");
    let (code, _, stderr) = host_sim(&[
        "eval",
        "--rules",
        rules,
        "--maps",
        missing.to_str().unwrap(),
    ]);
    assert!(code != 0 && stderr.contains("missing.txt"), "{stderr}");
}

/// The JSON of `host-sim eval` of `rules` for `steps` frozen cycles.
fn eval_json(rules: &std::path::Path, steps: u64) -> serde_json::Value {
    let steps = steps.to_string();
    json_of(&[
        "eval",
        "--rules",
        rules.to_str().unwrap(),
        "--steps",
        &steps,
        "--json",
    ])
}

/// The JSON of a `host-sim` run that must succeed.
fn json_of(args: &[&str]) -> serde_json::Value {
    let (code, stdout, stderr) = host_sim(args);
    assert_eq!(code, 0, "{args:?}: {stderr}");
    last_json(&stdout)
}

#[test]
fn modular_runs_avoid_and_final_on_xcs_unless_told_otherwise() {
    let run = |more: &[&str]| {
        let out = scratch_dir("train-default-learners");
        let (code, stdout, stderr) = train_briefly(&out, &[&["--json", "--force"], more].concat());
        assert_eq!(code, 0, "{stderr}");
        last_json(&stdout)
    };
    let nodes = |v: &serde_json::Value| v["xcs"]["nodes"].clone();
    let threshold = |v: &serde_json::Value| v["training"]["shaping"]["threshold"].as_f64();
    let default = run(&[]);
    assert_eq!(nodes(&default), serde_json::json!(["AVOID", "FINAL"]));
    assert_eq!(threshold(&default), Some(1.0), "{default}");
    let strength = run(&["--learner", "strength"]);
    assert_eq!(nodes(&strength), serde_json::json!([]));
    assert_eq!(threshold(&strength), Some(0.99), "{strength}");
    let told = run(&["--xcs-nodes", "final", "--shaping-threshold", "0.95"]);
    assert_eq!(nodes(&told), serde_json::json!(["FINAL"]));
    assert_eq!(threshold(&told), Some(0.95));
    for mode in ["holistic", "monolithic"] {
        assert_eq!(
            nodes(&run(&["--mode", mode])),
            serde_json::json!([]),
            "{mode}"
        );
    }
}

#[test]
fn xcs_pass_through_false_leaves_avoid_its_literal_moves_and_the_rules_say_so() {
    let out = scratch_dir("train-xcs-literal");
    let trained = xcs_avoid_briefly(&out, &["--xcs-pass-through", "false"]);
    assert_eq!(trained["xcs"]["pass_through"], false);
    let rules = out.join("rules.lcsr");
    let shown = json_of(&["show", "--rules", rules.to_str().unwrap(), "--json"]);
    assert_eq!(shown["xcs"]["pass_through"], false);
    assert_eq!(shown["xcs_nodes"][0]["actions"], 16);
    let text = std::fs::read_to_string(out.join("rules.txt")).unwrap();
    assert!(!text.contains("(pass-through)"), "{text}");
}

/// `train --json` of a brief run into `out` with `AVOID` alone on XCS
/// (N = 50) and `more`.
fn xcs_avoid_briefly(out: &std::path::Path, more: &[&str]) -> serde_json::Value {
    let flags = [
        "--xcs-nodes",
        "avoid",
        "--xcs-population",
        "50",
        "--steps",
        "2000",
        "--eval-steps",
        "200",
        "--json",
    ];
    let (code, stdout, stderr) = train_into(out, &flags, more);
    assert_eq!(code, 0, "{more:?}: {stderr}");
    last_json(&stdout)
}

/// Action-set subsumption is off at the robot's XCS nodes unless asked
/// for, and the rules file keeps which.
#[test]
fn xcs_as_subsumption_is_off_by_default_and_the_rules_keep_the_setting() {
    for (more, on) in [
        (&[][..], false),
        (&["--xcs-as-subsumption", "true"][..], true),
    ] {
        let out = scratch_dir(&format!("train-xcs-subsumption-{on}"));
        let trained = xcs_avoid_briefly(&out, more);
        assert_eq!(trained["xcs"]["params"]["as_subsumption"], on);
        assert_eq!(trained["xcs"]["params"]["ga_subsumption"], true);
        let rules = out.join("rules.lcsr");
        let shown = json_of(&["show", "--rules", rules.to_str().unwrap(), "--json"]);
        assert_eq!(shown["xcs"]["params"]["as_subsumption"], on);
    }
}

/// `--xcs-p-hash` gives a node its own `P#`, by name or everywhere; the
/// run says so and the rules file keeps it.
#[test]
fn xcs_p_hash_sets_a_node_s_p_hash_and_the_rules_keep_it() {
    for (more, avoid) in [
        (&["--xcs-p-hash", "avoid=0.75"][..], Some(0.75)),
        (&["--xcs-p-hash", "0.5"][..], Some(0.5)),
        (&["--xcs-p-hash", "0.5,avoid=0.25"][..], Some(0.25)),
        (&[][..], None),
    ] {
        let out = scratch_dir(&format!("train-xcs-p-hash-{}", more.join("-")));
        let trained = xcs_avoid_briefly(&out, more);
        let expected = match avoid {
            Some(p) => serde_json::json!({ "AVOID": p }),
            None => serde_json::json!({}),
        };
        assert_eq!(trained["xcs"]["p_hash_at"], expected, "{more:?}");
        assert_eq!(trained["xcs"]["params"]["p_hash"], 0.33);
        let rules = out.join("rules.lcsr");
        let shown = json_of(&["show", "--rules", rules.to_str().unwrap(), "--json"]);
        assert_eq!(shown["xcs"]["p_hash_at"], expected);
    }
    // P# 1 covers with `#` alone: AVOID's population is all `#`.
    let out = scratch_dir("train-xcs-p-hash-1");
    let trained = xcs_avoid_briefly(&out, &["--xcs-p-hash", "1"]);
    let rules = out.join("rules.lcsr");
    let shown = json_of(&["show", "--rules", rules.to_str().unwrap(), "--json"]);
    let conditions = shown["xcs_nodes"][0]["classifiers"].as_array().unwrap();
    let general = conditions
        .iter()
        .filter(|c| c["condition"].as_str().unwrap().chars().all(|b| b == '#'))
        .count();
    assert!(general > 0, "{trained}");
}

#[test]
fn train_runs_xcs_nodes_and_eval_show_and_replay_read_their_populations() {
    let out = scratch_dir("train-xcs");
    let rules = out.join("rules.lcsr");
    let trained = json_of(&[
        "train",
        "--xcs-nodes",
        "final,avoid",
        "--xcs-population",
        "500",
        "--steps",
        "20000",
        "--eval-steps",
        "2000",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    // In node order, whatever order the flag lists them in; every XCS
    // parameter echoed.
    assert_eq!(
        trained["xcs"]["nodes"],
        serde_json::json!(["AVOID", "FINAL"])
    );
    let params = &trained["xcs"]["params"];
    assert_eq!(params["max_population"], 500);
    for key in [
        "beta",
        "alpha",
        "eps0",
        "nu",
        "theta_ga",
        "chi",
        "mu",
        "theta_del",
        "delta",
        "theta_sub",
        "p_hash",
    ] {
        assert!(params[key].is_number(), "{key}");
    }
    let text = std::fs::read_to_string(out.join("rules.txt")).unwrap();
    assert!(
        text.contains("AVOID on XCS: ") && text.contains("FINAL on XCS: "),
        "{text}"
    );
    // No condition such as `##01` at the start of a line reads as a heading.
    assert!(text.lines().all(|line| !line.starts_with('#')), "{text}");
    // AVOID's pass-through actions are explained where its rules are, and
    // FINAL, which forwards, has none.
    let sections: Vec<&str> = text.split(" on XCS: ").collect();
    assert_eq!(sections.len(), 3, "{text}");
    assert!(sections[1].contains("(pass-through)"), "{text}");
    assert!(!sections[2].contains("pass-through"), "{text}");
    // Its actions read as the moves they post, # for a field passed through.
    let actions: Vec<&str> = sections[1]
        .lines()
        .filter_map(|line| line.split(" : ").nth(1))
        .filter_map(|rest| rest.split_whitespace().next())
        .filter(|&a| a != "action")
        .collect();
    assert!(!actions.is_empty(), "{text}");
    assert!(
        actions
            .iter()
            .all(|a| a.len() == 4 && a.chars().all(|c| matches!(c, '0' | '1' | '#'))),
        "{actions:?}"
    );
    // The rules file holds the populations: a frozen evaluation of it is
    // the training's own.
    let evaluated = eval_json(&rules, 2000);
    assert_eq!(
        evaluated["exploit_correct_ratio"],
        trained["exploit_correct_ratio"]
    );
    assert_eq!(
        evaluated["node_exploit_ratios"],
        trained["node_exploit_ratios"]
    );
    let shown = json_of(&["show", "--rules", rules.to_str().unwrap(), "--json"]);
    let nodes = shown["xcs_nodes"].as_array().unwrap();
    assert_eq!(nodes.len(), 2);
    for node in nodes {
        let micro: u64 = node["classifiers"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["numerosity"].as_u64().unwrap())
            .sum();
        assert_eq!(micro, node["micro_classifiers"].as_u64().unwrap());
        assert!(micro <= 500);
    }
    // AVOID has pass-through, FINAL forwards one of its two moves.
    let actions: Vec<(&str, u64)> = nodes
        .iter()
        .map(|n| (n["node"].as_str().unwrap(), n["actions"].as_u64().unwrap()))
        .collect();
    assert_eq!(actions, [("AVOID", 27), ("FINAL", 2)]);
    // The classifier systems XCS stands in for are not shown.
    let systems = shown["systems"].as_object().unwrap();
    assert!(
        !systems.contains_key("FINAL") && systems.contains_key("SELECT"),
        "{systems:?}"
    );
    let page = out.join("replay.html");
    let (code, _, stderr) = host_sim(&[
        "replay",
        "--rules",
        rules.to_str().unwrap(),
        "--steps",
        "200",
        "--out",
        page.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
}

/// Learning from consequences: one phase, the controller driving, FINAL
/// paid at the episodes' events only; the brigade's rule and the internal
/// state travel in the rules file, so `eval` reproduces the training's
/// frozen figures.
#[test]
fn train_learns_from_episode_outcomes_and_eval_reads_the_brigade_and_memory() {
    let out = scratch_dir("train-consequences");
    let rules = out.join("rules.lcsr");
    // A holistic run from outcomes into `dir`, with `more`.
    let from_outcomes = |dir: &std::path::Path, more: &[&str]| {
        let flags = [
            "--mode",
            "holistic",
            "--reward-at",
            "episode-end",
            "--reward",
            "1000",
            "--penalty",
            "200",
            "--cycle-cost",
            "1",
            "--steps",
            "5000",
            "--eval-steps",
            "2000",
            "--json",
        ];
        let (code, stdout, stderr) = train_into(dir, &flags, more);
        assert_eq!(code, 0, "{more:?}: {stderr}");
        last_json(&stdout)
    };
    let trained = from_outcomes(&out, &["--brigade", "bid", "--memory", "true"]);
    assert_eq!(trained["training"]["reward_at"], "episode-end");
    assert_eq!(trained["training"]["cycle_cost"], 1.0);
    assert_eq!(trained["params"]["brigade"], "Bid");
    assert_eq!(trained["params"]["memory"], true);
    let phases = trained["phases"].as_array().unwrap();
    assert_eq!(phases.len(), 1, "{phases:?}");
    assert_eq!(phases[0]["name"], "consequences");
    assert_eq!(phases[0]["driver"], "controller");
    assert_eq!(phases[0]["reward"], "episode");
    assert_eq!(phases[0]["steps"], 5000);
    let evaluated = eval_json(&rules, 2000);
    assert_eq!(
        evaluated["exploit_correct_ratio"],
        trained["exploit_correct_ratio"]
    );
    assert_eq!(evaluated["task"], trained["task"]);
    // Without memory or Holland's brigade the run is another.
    let plain = from_outcomes(&out.join("plain"), &[]);
    assert_eq!(plain["params"]["brigade"], "Earned");
    assert_ne!(plain["node_exploit_ratios"], trained["node_exploit_ratios"]);
    // XCS at every node, multi-step from the outcomes; eval reads the five
    // populations back.
    let xcs = from_outcomes(
        &out.join("xcs"),
        &["--learner", "xcs", "--xcs-population", "300"],
    );
    assert_eq!(
        xcs["xcs"]["nodes"],
        serde_json::json!(["CHASE", "ESCAPE", "AVOID", "SELECT", "FINAL"])
    );
    let evaluated = eval_json(&out.join("xcs").join("rules.lcsr"), 2000);
    assert_eq!(evaluated["task"], xcs["task"]);
    for (more, says) in [
        (
            &["--reward-at", "episode-end"][..],
            "--reward-at episode-end: must be teacher for modular shaping",
        ),
        (
            &[
                "--mode",
                "holistic",
                "--reward-at",
                "episode-end",
                "--cycle-cost=-1",
            ][..],
            "--cycle-cost -1: must be in [0, 1000]",
        ),
        (&["--brigade", "holland"][..], "holland"),
        (
            &["--cycle-cost", "1"][..],
            "--cycle-cost 1: must be in [0, 1000], and 0 unless --reward-at episode-end",
        ),
        (
            &["--mode", "monolithic", "--memory", "true"][..],
            "--memory true: must be false for the monolithic baseline",
        ),
        (
            &["--learner", "xcs", "--xcs-nodes", "avoid"][..],
            "cannot be used with",
        ),
        (
            &["--learner", "strength", "--xcs-population", "30"][..],
            "--xcs-population: needs nodes on XCS",
        ),
    ] {
        refused(train_briefly(&out.join("refused"), more), says);
    }
}

#[test]
fn xcs_nodes_out_of_their_bounds_are_refused() {
    let out = scratch_dir("train-xcs-refused");
    for (more, says) in [
        (
            &["--xcs-nodes", "final", "--mode", "monolithic"][..],
            "--xcs-nodes FINAL: must be none for the monolithic baseline",
        ),
        (
            &["--xcs-nodes", "final", "--penalty", "0"],
            "--penalty 0: must be above 0 when an XCS node takes the trainer's reward",
        ),
        (
            // Holistic training's own penalty is 0: FINAL on XCS needs one.
            &["--xcs-nodes", "final", "--mode", "holistic"],
            "--penalty 0: must be above 0 when an XCS node takes the trainer's reward",
        ),
        (
            &["--learner", "strength", "--xcs-pass-through", "false"],
            "--xcs-pass-through: needs nodes on XCS",
        ),
        (
            &["--mode", "holistic", "--xcs-pass-through", "false"],
            "--xcs-pass-through: needs nodes on XCS",
        ),
        (
            &["--learner", "strength", "--xcs-as-subsumption", "true"],
            "--xcs-as-subsumption: needs nodes on XCS",
        ),
        (
            // The default's nodes are replaced, not added to.
            &["--learner", "strength", "--xcs-nodes", "final"],
            "cannot be used with",
        ),
        (
            &["--xcs-nodes", "final", "--xcs-population", "4001"],
            "4001",
        ),
        (&["--xcs-nodes", "fnal"], "fnal"),
        (
            &["--learner", "strength", "--xcs-population", "30"],
            "--xcs-nodes",
        ),
        (
            &["--learner", "strength", "--xcs-p-hash", "0.8"],
            "--xcs-p-hash: needs nodes on XCS",
        ),
        (
            &["--xcs-p-hash", "chase=0.8"],
            "--xcs-p-hash chase=0.8: CHASE is not on XCS (--xcs-nodes)",
        ),
        (
            &["--xcs-p-hash", "avoid=1.5"],
            "1.5 is not a probability in [0, 1]",
        ),
        (&["--xcs-p-hash", "avoid=NaN"], "NaN is not a probability"),
        (&["--xcs-p-hash", "avod=0.8"], "\"avod\" is not a node"),
        (&["--xcs-p-hash", "avoid=high"], "\"high\" is not a number"),
    ] {
        refused(train_briefly(&out, more), says);
    }
    // Refused before anything is written.
    assert!(!out.exists() || std::fs::read_dir(&out).unwrap().next().is_none());
    refused(
        host_sim(&[
            "compare",
            "--seeds",
            "1",
            "--xcs-nodes",
            "final",
            "--out",
            out.join("c").to_str().unwrap(),
        ]),
        "compare does not take --xcs-nodes",
    );
}

/// A frozen XCS node or monolithic system that matches nothing draws at
/// random: `eval` of the rules file must still give the training's
/// figures, for every type.
#[test]
fn eval_repeats_an_in_process_training_whose_frozen_cycles_draw() {
    let runs = [
        &["--xcs-nodes", "escape", "--xcs-population", "20"][..],
        &["--mode", "monolithic"],
    ];
    for (numeric, run) in ["i16f16", "i20f12", "f32", "f64"]
        .into_iter()
        .flat_map(|n| runs.iter().map(move |r| (n, r)))
    {
        let out = scratch_dir(&format!("train-draws-{numeric}-{}", run[1]));
        let mut args = vec![
            "train",
            "--steps",
            "2000",
            "--eval-steps",
            "2000",
            "--numeric",
            numeric,
            "--out",
            out.to_str().unwrap(),
            "--json",
        ];
        args.extend_from_slice(run);
        let trained = json_of(&args);
        let rules = out.join("rules.lcsr");
        let evaluated = eval_json(&rules, 2000);
        for key in [
            "exploit_correct_ratio",
            "node_exploit_ratios",
            "catches",
            "losses",
        ] {
            assert_eq!(evaluated[key], trained[key], "{numeric} {run:?} {key}");
        }
    }
}

#[test]
fn a_rules_file_whose_header_and_body_name_other_xcs_nodes_is_refused() {
    let out = scratch_dir("train-xcs-mismatch");
    let (code, _, stderr) = train_briefly(&out, &["--xcs-nodes", "final"]);
    assert_eq!(code, 0, "{stderr}");
    let bytes = std::fs::read(out.join("rules.lcsr")).unwrap();
    let (mut header, body) = host_sim::report::rules_file::decode(&bytes).unwrap();
    header.xcs.nodes = lcs_nostd::robot::NodeSet::of(&[lcs_nostd::robot::Node::Avoid]);
    let mut forged = host_sim::report::rules_file::MAGIC.to_vec();
    forged.extend(postcard::to_stdvec(&header).unwrap());
    forged.extend_from_slice(body);
    let crc = lcs_nostd::protocol::crc32(&forged);
    forged.extend(crc.to_le_bytes());
    let path = out.join("forged.lcsr");
    std::fs::write(&path, forged).unwrap();
    for command in ["eval", "show", "replay"] {
        let page = out.join("forged.html");
        let mut args = vec![command, "--rules", path.to_str().unwrap()];
        if command == "replay" {
            args.extend(["--out", page.to_str().unwrap()]);
        }
        let (code, _, stderr) = host_sim(&args);
        assert_ne!(code, 0, "{command}");
        assert!(
            stderr
                .contains("the header puts [AVOID] on XCS, the body holds populations of [FINAL]"),
            "{command}: {stderr}"
        );
    }
}

#[test]
fn each_mode_starts_from_its_own_tuning_and_flags_override_it() {
    let out = scratch_dir("train-mode-defaults");
    let run = |extra: &[&str]| {
        let mut more = vec!["--force", "--json"];
        more.extend_from_slice(extra);
        let (code, stdout, stderr) = train_briefly(&out, &more);
        assert_eq!(code, 0, "{extra:?}: {stderr}");
        let summary = last_json(&stdout);
        let params = &summary["params"];
        (
            summary["training"]["penalty"].as_f64().unwrap(),
            params["explore_uniform"].as_f64().unwrap(),
            params["bid_tax"].as_f64().unwrap(),
        )
    };
    // f32 0.05 and 0.01 as JSON reads them back.
    let close = |(p, e, b): (f64, f64, f64), want: (f64, f64, f64)| {
        (p - want.0).abs() < 1e-6 && (e - want.1).abs() < 1e-6 && (b - want.2).abs() < 1e-6
    };
    let modular = run(&[]);
    assert!(close(modular, (3000.0, 0.25, 0.1)), "{modular:?}");
    let holistic = run(&["--mode", "holistic"]);
    assert!(close(holistic, (0.0, 0.05, 0.01)), "{holistic:?}");
    let monolithic = run(&["--mode", "monolithic"]);
    assert!(close(monolithic, (300.0, 0.25, 0.1)), "{monolithic:?}");
    let flagged = run(&[
        "--mode",
        "holistic",
        "--penalty",
        "3000",
        "--explore-uniform",
        "0.25",
        "--bid-tax",
        "0.1",
    ]);
    assert!(close(flagged, modular), "{flagged:?}");
    // The help says each mode's default.
    let (_, help, _) = host_sim(&["train", "--help"]);
    assert!(
        help.contains("[default: 3000; holistic 0, monolithic 300]"),
        "{help}"
    );
    assert!(help.contains("[default: 0.25; holistic 0.05]"), "{help}");
}

/// Every subcommand's `--help` groups its flags under the headings run,
/// world, engine, device and output; only `--help` stays under "Options".
#[test]
fn help_groups_every_flag_under_a_heading() {
    let headings = ["Run:", "World:", "Engine:", "Device:", "Output:"];
    for command in [
        "train", "eval", "compare", "mux", "maze", "replay", "show", "ping",
    ] {
        let (code, help, stderr) = host_sim(&[command, "--help"]);
        assert_eq!(code, 0, "{command}: {stderr}");
        let mut heading = None;
        let mut flags = 0;
        for line in help.lines() {
            if !line.starts_with(' ') && line.ends_with(':') {
                heading = Some(line);
                continue;
            }
            let Some(flag) = line.trim_start().strip_prefix("--") else {
                continue;
            };
            if !line.starts_with("      --") && !line.starts_with("  -") {
                continue; // a help text's line that begins with a flag
            }
            let flag = flag.split([' ', '<']).next().unwrap();
            match heading {
                Some("Options:") => assert_eq!(flag, "help", "{command}: --{flag} under Options"),
                Some(h) => {
                    assert!(headings.contains(&h), "{command}: heading {h}");
                    flags += 1;
                }
                None => panic!("{command}: --{flag} before any heading"),
            }
        }
        assert!(
            flags >= 2,
            "{command}: {flags} flags under headings\n{help}"
        );
    }
    let (_, train, _) = host_sim(&["train", "--help"]);
    let engine = train.find("\nEngine:").unwrap();
    assert!(train.find("--bid-tax").unwrap() > engine, "{train}");
}

/// docs/json.md's tables, by section heading: each key of the first
/// column, and whether it is optional (in italics).
fn documented_json_keys() -> Vec<(String, Vec<(String, bool)>)> {
    let doc =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/json.md")).unwrap();
    let mut sections: Vec<(String, Vec<(String, bool)>)> = Vec::new();
    for line in doc.lines() {
        if let Some(heading) = line.strip_prefix("## ") {
            sections.push((heading.to_string(), Vec::new()));
            continue;
        }
        let (Some((_, keys)), Some(first)) = (sections.last_mut(), line.strip_prefix("| ")) else {
            continue;
        };
        let cell = first.split(" | ").next().unwrap();
        if cell == "key" || cell.starts_with("---") {
            continue;
        }
        for key in cell.split(", ") {
            let optional = key.starts_with('*');
            keys.push((key.trim_matches(['*', '`']).to_string(), optional));
        }
    }
    sections
}

/// Every `--json` object carries `schema` and exactly the keys docs/json.md
/// lists for its command: none undocumented, none documented as always
/// there but missing.
#[test]
fn json_keys_are_the_documented_ones() {
    let out = scratch_dir("json-keys");
    let dir = out.to_str().unwrap();
    let rules = out.join("rules.lcsr");
    let rules = rules.to_str().unwrap();
    let small = ["--steps", "2000", "--eval-steps", "100"];
    let train = json_of(&[&["train", "--out", dir, "--json"][..], &small].concat());
    let runs: Vec<(&str, Vec<serde_json::Value>)> = vec![
        ("`train --json`", vec![train]),
        (
            "`eval --json`",
            vec![
                eval_json(&out.join("rules.lcsr"), 100),
                json_of(&[
                    "eval",
                    "--rules",
                    rules,
                    "--generated",
                    "2",
                    "--steps",
                    "50",
                    "--json",
                ]),
            ],
        ),
        (
            "`show --json`",
            vec![json_of(&["show", "--rules", rules, "--json"])],
        ),
        (
            "`mux --json` and `maze --json`",
            vec![
                json_of(&["mux", "--trials", "500", "--json"]),
                json_of(&["mux", "--trials", "500", "--learner", "strength", "--json"]),
                json_of(&["maze", "--trials", "50", "--json"]),
            ],
        ),
        (
            "`compare --json`",
            vec![json_of(
                &[
                    &["compare", "--seeds", "1", "--numerics", "i16f16", "--json"][..],
                    &["--out", out.join("compare").to_str().unwrap()],
                    &small,
                ]
                .concat(),
            )],
        ),
    ];
    let documented = documented_json_keys();
    assert_eq!(documented.len(), runs.len(), "{documented:?}");
    for ((heading, keys), (wanted, objects)) in documented.iter().zip(&runs) {
        assert_eq!(heading, wanted);
        let mut seen = std::collections::BTreeSet::new();
        for object in objects {
            assert_eq!(object["schema"], 1, "{heading}");
            let object = object.as_object().unwrap();
            for key in object.keys() {
                assert!(
                    keys.iter().any(|(k, _)| k == key),
                    "{heading}: {key} is not in docs/json.md"
                );
            }
            seen.extend(object.keys().cloned());
        }
        for (key, optional) in keys {
            assert!(
                *optional || seen.contains(key),
                "{heading}: {key} documented, never seen"
            );
            if !optional {
                for object in objects {
                    assert!(object.get(key).is_some(), "{heading}: {key} missing");
                }
            }
        }
    }
}

/// The columns of each table in `text` whose header line starts with one
/// of `headers` (columns two spaces apart), and whether each has a legend
/// entry after the last of them: a legend line that starts with it, or
/// `name:` in a legend's text; the systems' columns under the `own ratio`
/// entry.
fn columns_without_legend(text: &str, headers: &[&str]) -> Vec<String> {
    let lines: Vec<&str> = text.lines().collect();
    let mut columns = Vec::new();
    let mut last = 0;
    for header in headers {
        let (at, line) = lines
            .iter()
            .enumerate()
            .skip(last)
            .find(|(_, l)| l.starts_with(header))
            .unwrap_or_else(|| panic!("no table headed {header:?} in\n{text}"));
        columns.extend(line.split("  ").map(str::trim).filter(|c| !c.is_empty()));
        last = at + 1;
    }
    let legend = lines[last..].join("\n");
    let entry = |name: &str| {
        lines[last..]
            .iter()
            .any(|l| l.starts_with(&format!("{name} ")))
            || legend.contains(&format!("{name}:"))
            || (lcs_nostd::robot::Node::ALL.iter().any(|n| n.name() == name)
                && legend.contains("\nown ratio "))
    };
    columns
        .into_iter()
        .filter(|c| !entry(c))
        .map(String::from)
        .collect()
}

#[test]
fn eval_mux_maze_and_compare_print_tables_whose_every_column_has_a_legend_entry() {
    let out = scratch_dir("legends");
    let (code, _, stderr) = train_briefly(&out, &[]);
    assert_eq!(code, 0, "{stderr}");
    let rules = out.join("rules.lcsr");
    let rules = rules.to_str().unwrap();
    let run = |args: &[&str]| {
        let (code, stdout, stderr) = host_sim(args);
        assert_eq!(code, 0, "{args:?}: {stderr}");
        stdout
    };
    let compare_out = out.join("compare");
    let cases: Vec<(Vec<&str>, &[&str])> = vec![
        (
            vec!["eval", "--rules", rules, "--steps", "100"],
            &["map ", "own ratio", "task "],
        ),
        (
            vec![
                "eval",
                "--rules",
                rules,
                "--steps",
                "50",
                "--generated",
                "2",
            ],
            &["map ", "own ratio", "task "],
        ),
        (vec!["mux", "--trials", "500"], &["accuracy"]),
        (
            vec!["mux", "--trials", "500", "--learner", "strength"],
            &["accuracy"],
        ),
        (vec!["maze", "--trials", "50"], &["steps to food"]),
        (
            vec![
                "compare",
                "--seeds",
                "1",
                "--numerics",
                "i16f16",
                "--steps",
                "2000",
                "--eval-steps",
                "100",
                "--out",
                compare_out.to_str().unwrap(),
            ],
            &["numeric ", "numeric "],
        ),
    ];
    for (args, headers) in cases {
        let text = run(&args);
        let missing = columns_without_legend(&text, headers);
        assert!(
            missing.is_empty(),
            "{args:?}: no legend entry for {missing:?}\n{text}"
        );
    }
    // eval says where its seed comes from, and how to get it again.
    let text = run(&["eval", "--rules", rules, "--steps", "100"]);
    assert!(text.contains("from --seed 1: evaluation_seed(1)"), "{text}");
    let other = run(&["eval", "--rules", rules, "--steps", "100", "--seed", "9"]);
    assert!(
        other.contains("seed 9 (--seed; not the training's evaluation world"),
        "{other}"
    );
}

/// `train --checkpoints` keeps the controller as each phase left it: a
/// rules file per phase whose frozen evaluation is that phase's, the last
/// the trained controller's own.
#[test]
fn checkpoints_hold_each_phase_and_evaluate_to_its_figure() {
    let out = scratch_dir("checkpoints");
    let trained = json_of(&[
        "train",
        "--steps",
        "8000",
        "--eval-steps",
        "300",
        "--checkpoints",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    let phases = trained["phases"].as_array().unwrap();
    let names = host_sim::session::checkpoint_files(
        host_sim::train::robot::TrainMode::Modular,
        host_sim::train::robot::Feedback::Teacher,
    );
    assert_eq!(
        names,
        [
            "rules-1-level-1.lcsr",
            "rules-2-level-2.lcsr",
            "rules-3-level-3.lcsr",
            "rules-4-operation.lcsr"
        ]
    );
    let mut steps = 0;
    for (name, phase) in names.iter().zip(phases) {
        let eval = eval_json(&out.join(name), 300);
        assert_eq!(
            eval["exploit_correct_ratio"], phase["exploit_ratio"],
            "{name}"
        );
        steps += phase["steps"].as_u64().unwrap();
        let shown = json_of(&[
            "show",
            "--rules",
            out.join(name).to_str().unwrap(),
            "--json",
        ]);
        assert_eq!(
            shown["steps"].as_u64(),
            Some(steps),
            "{name}: cycles trained so far"
        );
    }
    let read = |name: &str| std::fs::read(out.join(name)).unwrap();
    assert_eq!(read("rules-4-operation.lcsr"), read("rules.lcsr"));
    assert_ne!(read("rules-1-level-1.lcsr"), read("rules.lcsr"));
    // Without the flag, none; and a run into the same --out replaces the set.
    let (code, _, stderr) = train_briefly(&out, &["--force"]);
    assert_eq!(code, 0, "{stderr}");
    assert!(!out.join("rules-1-level-1.lcsr").exists());
}
