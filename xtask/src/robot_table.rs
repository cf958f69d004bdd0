//! `robot-table`: the robot's figures as markdown tables (the README's and
//! `docs/robot-table.md`): every training mode and ablation over seeds
//! 1..=N for I16F16 and f32, and the modular controller's frozen ratio on
//! worlds it has never seen.
//!
//! ```sh
//! cargo xtask robot-table                  # everything (about 15 minutes on 2 cores)
//! cargo xtask robot-table --seeds 3        # a quick look
//! cargo xtask robot-table --only modes     # one table: modes, ablations or unseen
//! cargo xtask robot-table -- --steps 20000 # arguments for every training run
//! ```
//!
//! Each run is `host-sim train ... --json`; the figures are read from its
//! JSON summary (and from `host-sim eval --json` for the unseen worlds).

use crate::error::{bail, Context, Error, Result};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use target_link::qemu::repository;

/// The shipped evaluation maps (`maps/<name>.txt`).
const SHIPPED: [&str; 4] = ["warehouse", "rooms", "open", "corridors"];
/// Generated maps in the unseen table.
const GENERATED: u32 = 20;
const NUMERICS: [&str; 2] = ["i16f16", "f32"];

/// The runs of a table: the row's name and the flags `train` gets, split
/// at spaces.
const MODES: &[(&str, &str)] = &[
    ("modular", ""),
    ("holistic", "--mode holistic"),
    ("monolithic", "--mode monolithic"),
];
const ABLATIONS: &[(&str, &str)] = &[
    (
        "modular, engineered wiring (--wiring engineered)",
        "--wiring engineered",
    ),
    (
        "modular, --inputs full --wiring engineered",
        "--inputs full --wiring engineered",
    ),
    ("modular, brigade off (--discount 0)", "--discount 0"),
    ("modular, exact rules (--exact-rules)", "--exact-rules"),
    ("modular, --penalty 0", "--penalty 0"),
    ("modular, --inputs full", "--inputs full"),
    ("holistic, --penalty 0", "--mode holistic --penalty 0"),
    (
        "holistic, --penalty 0, brigade off",
        "--mode holistic --penalty 0 --discount 0",
    ),
    (
        "holistic, --penalty 0 --explore-uniform 0.05",
        "--mode holistic --penalty 0 --explore-uniform 0.05",
    ),
    (
        "holistic, --penalty 0 --explore-uniform 0.05, brigade off",
        "--mode holistic --penalty 0 --explore-uniform 0.05 --discount 0",
    ),
];

const HEADER: &str = "| run | numeric | frozen exploit ratio: mean (min-max) | cumulative ratio \
| window ratio | steps learning | CHASE's own ratio, first phase | seconds |\n\
|---|---|---|---|---|---|---|---|";

/// A table of the three.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Table {
    /// Training modes.
    Modes,
    /// Ablations of the modular and holistic runs.
    Ablations,
    /// The default controller on worlds never seen.
    Unseen,
}

/// `robot-table`'s arguments.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Seeds 1..=SEEDS for every row.
    #[arg(long, default_value_t = 10)]
    pub seeds: u64,
    /// Runs at a time (default: the cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Only this table.
    #[arg(long, value_enum)]
    pub only: Option<Table>,
    /// Arguments for every training run.
    #[arg(last = true)]
    pub extra: Vec<String>,
}

/// Runs the release host-sim with `args`; its last stdout line as JSON.
fn host_sim(args: &[String]) -> Result<Value> {
    let binary = repository().join("target/release/host-sim");
    let out = Command::new(&binary)
        .args(args)
        .output()
        .context(|| format!("cannot run {}", binary.display()))?;
    if !out.status.success() {
        bail!(
            "host-sim {} failed:\n{}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let stdout = String::from_utf8_lossy(&out.stdout);
    let last = stdout.trim().lines().last().unwrap_or_default();
    serde_json::from_str(last)
        .context(|| format!("host-sim {}: not JSON: {last:?}", args.join(" ")))
}

/// One training run's JSON summary and where its rules are.
struct Trained {
    summary: Value,
    rules: PathBuf,
}

fn train(workdir: &Path, numeric: &str, seed: u64, extra: &[String]) -> Result<Trained> {
    let mut tag = vec![numeric.to_string(), seed.to_string()];
    tag.extend(extra.iter().map(|a| a.trim_matches('-').to_string()));
    let out = workdir.join(tag.join("-"));
    let mut args: Vec<String> = ["train", "--numeric", numeric, "--seed"]
        .map(String::from)
        .into();
    args.push(seed.to_string());
    // The unseen table trains the modes table's default runs again, into the
    // same directories of this invocation's own workdir.
    args.extend([
        "--out".into(),
        out.display().to_string(),
        "--json".into(),
        "--force".into(),
    ]);
    args.extend_from_slice(extra);
    Ok(Trained {
        summary: host_sim(&args)?,
        rules: out.join("rules.lcsr"),
    })
}

/// A number in a summary, or an error naming the path.
fn number(value: &Value, path: &[&str]) -> Result<f64> {
    let mut at = value;
    for key in path {
        at = match key.parse::<usize>() {
            Ok(index) => &at[index],
            Err(_) => &at[*key],
        };
    }
    at.as_f64().ok_or_else(|| {
        Error(format!(
            "host-sim's JSON has no number at {}",
            path.join(".")
        ))
    })
}

/// The frozen ratio of `trained` on every unseen world: the shipped maps,
/// then `generated`.
fn unseen(trained: &Trained) -> Result<Vec<f64>> {
    let rules = trained.rules.display().to_string();
    let mut ratios = Vec::new();
    for name in SHIPPED {
        let map = repository().join("maps").join(format!("{name}.txt"));
        let args = [
            "eval",
            "--rules",
            &rules,
            "--map",
            &map.display().to_string(),
            "--json",
        ]
        .map(String::from);
        ratios.push(number(&host_sim(&args)?, &["exploit_correct_ratio"])?);
    }
    let generated = GENERATED.to_string();
    let args = [
        "eval",
        "--rules",
        &rules,
        "--generated",
        &generated,
        "--steps",
        "5000",
        "--json",
    ]
    .map(String::from);
    ratios.push(number(&host_sim(&args)?, &["exploit_correct_ratio"])?);
    Ok(ratios)
}

fn mean(values: &[f64]) -> f64 {
    values.iter().sum::<f64>() / values.len() as f64
}

fn min(values: &[f64]) -> f64 {
    values.iter().copied().fold(f64::INFINITY, f64::min)
}

fn max(values: &[f64]) -> f64 {
    values.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// `mean (min-max)` with four decimals.
fn spread(values: &[f64]) -> String {
    format!(
        "{:.4} ({:.4}-{:.4})",
        mean(values),
        min(values),
        max(values)
    )
}

/// `x` rounded to a whole number (halves to even) with thousands commas.
fn thousands(x: f64) -> String {
    let digits = format!("{x:.0}");
    let (sign, digits) = match digits.strip_prefix('-') {
        Some(rest) => ("-", rest),
        None => ("", digits.as_str()),
    };
    let mut grouped = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            grouped.push(',');
        }
        grouped.push(c);
    }
    format!("{sign}{grouped}")
}

/// Whether a phase learns: its `learning` lists the learning nodes (a bool
/// in older summaries); empty, false or missing is a frozen phase.
fn learns(learning: &Value) -> bool {
    match learning {
        Value::Bool(b) => *b,
        Value::Array(nodes) => !nodes.is_empty(),
        _ => false,
    }
}

/// One row of the modes or ablations table.
fn row(name: &str, numeric: &str, runs: &[Trained]) -> Result<String> {
    let each = |path: &[&str]| -> Result<Vec<f64>> {
        runs.iter().map(|r| number(&r.summary, path)).collect()
    };
    let mut shaping = Vec::new();
    let mut chase = Vec::new();
    for run in runs {
        let phases = run.summary["phases"]
            .as_array()
            .ok_or_else(|| Error("host-sim's JSON has no phases".into()))?;
        let mut steps = 0.0;
        for phase in phases {
            if learns(&phase["learning"]) {
                steps += number(phase, &["steps"])?;
            }
        }
        shaping.push(steps);
        chase.push(
            phases
                .first()
                .and_then(|p| p["node_ratios"]["CHASE"]["ratio"].as_f64()),
        );
    }
    let chase = match chase.iter().copied().collect::<Option<Vec<f64>>>() {
        Some(values) => format!("{:.3}", mean(&values)),
        None => "-".into(),
    };
    Ok(format!(
        "| {name} | {numeric} | {} | {:.4} | {:.4} | {} | {chase} | {:.1} |",
        spread(&each(&["exploit_correct_ratio"])?),
        mean(&each(&["cumulative_correct_ratio"])?),
        mean(&each(&["window_correct_ratio"])?),
        thousands(mean(&shaping)),
        mean(&each(&["seconds"])?),
    ))
}

/// `f` over `items` on `jobs` threads, results in the items' order; the
/// first error wins.
fn parallel<T: Sync, R: Send>(
    items: &[T],
    jobs: usize,
    f: impl Fn(&T) -> Result<R> + Sync,
) -> Result<Vec<R>> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<R>>>> =
        Mutex::new((0..items.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, items.len().max(1)) {
            scope.spawn(|| loop {
                let index = next.fetch_add(1, Ordering::Relaxed);
                let Some(item) = items.get(index) else { break };
                let result = f(item);
                results.lock().expect("not poisoned")[index] = Some(result);
            });
        }
    });
    results
        .into_inner()
        .expect("not poisoned")
        .into_iter()
        .map(|r| r.expect("every item ran"))
        .collect()
}

/// `robot-table`.
pub fn run(args: &Args) -> Result<i32> {
    target_link::toolchain::run(
        Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()))
            .args(["build", "-q", "--release", "-p", "host-sim"])
            .current_dir(repository()),
        "cargo build --release -p host-sim",
    )?;
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(2, std::num::NonZero::get));
    let seeds: Vec<u64> = (1..=args.seeds).collect();
    let workdir = std::env::temp_dir().join(format!("robot-table-{}", std::process::id()));
    std::fs::create_dir_all(&workdir).context(|| format!("cannot create {}", workdir.display()))?;
    let result = tables(args, jobs, &seeds, &workdir);
    let _ = std::fs::remove_dir_all(&workdir);
    result.map(|()| 0)
}

fn tables(args: &Args, jobs: usize, seeds: &[u64], workdir: &Path) -> Result<()> {
    let runs = |extra: &str, numeric: &str| {
        let mut extra: Vec<String> = extra.split_whitespace().map(String::from).collect();
        extra.extend(args.extra.iter().cloned());
        parallel(seeds, jobs, |&seed| train(workdir, numeric, seed, &extra))
    };
    let wanted = |table| args.only.is_none_or(|only| only == table);
    let n = args.seeds;
    // The tables of training runs: a row per run and numeric type.
    let trainings = [
        (
            Table::Modes,
            format!(
                "Modes, seeds 1-{n}, 300,000 steps (frozen: 20,000 cycles in the paper's world)"
            ),
            MODES,
        ),
        (
            Table::Ablations,
            format!("Ablations, seeds 1-{n}"),
            ABLATIONS,
        ),
    ];
    for (table, title, rows) in trainings {
        if !wanted(table) {
            continue;
        }
        println!("{title}\n");
        println!("{HEADER}");
        for (name, extra) in rows {
            for numeric in NUMERICS {
                println!("{}", row(name, numeric, &runs(extra, numeric)?)?);
            }
        }
        println!();
    }
    if wanted(Table::Unseen) {
        println!(
            "Worlds never seen: the default modular controller frozen, mean (min) over seeds \
             1-{n}; 'generated' is {GENERATED} generated maps\n"
        );
        let mut columns = vec!["paper"];
        columns.extend(SHIPPED);
        columns.push("generated");
        println!("| numeric | {} | mean of the unseen |", columns.join(" | "));
        println!("{}|", "|---".repeat(columns.len() + 2));
        for numeric in NUMERICS {
            let trained = runs("", numeric)?;
            let ratios = parallel(&trained, jobs, unseen)?;
            let paper: Vec<f64> = trained
                .iter()
                .map(|t| number(&t.summary, &["exploit_correct_ratio"]))
                .collect::<Result<_>>()?;
            let mut cells = vec![format!("{:.4}", mean(&paper))];
            let mut means = Vec::new();
            for world in 0..=SHIPPED.len() {
                let values: Vec<f64> = ratios.iter().map(|r| r[world]).collect();
                cells.push(format!("{:.4} ({:.4})", mean(&values), min(&values)));
                means.push(mean(&values));
            }
            cells.push(format!("{:.4}", mean(&means)));
            println!("| {numeric} | {} |", cells.join(" | "));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_formatted_as_the_tables_had_them() {
        assert_eq!(thousands(1234567.4), "1,234,567");
        assert_eq!(thousands(999.0), "999");
        assert_eq!(thousands(1000.0), "1,000");
        assert_eq!(thousands(2.5), "2", "halves to even, as Python's format");
        assert_eq!(spread(&[0.5, 0.25, 0.75]), "0.5000 (0.2500-0.7500)");
    }

    #[test]
    fn rows_read_the_summaries() {
        let summary = serde_json::json!({
            "exploit_correct_ratio": 0.9,
            "cumulative_correct_ratio": 0.8,
            "window_correct_ratio": 0.85,
            "seconds": 3.04,
            "phases": [
                {"learning": ["CHASE", "AVOID"], "steps": 1000, "node_ratios": {"CHASE": {"ratio": 0.5}}},
                {"learning": [], "steps": 20000, "node_ratios": {"CHASE": {"ratio": null}}},
                {"learning": true, "steps": 500},
                {"steps": 7}
            ]
        });
        let runs = [Trained {
            summary,
            rules: PathBuf::new(),
        }];
        assert_eq!(
            row("modular", "f32", &runs).unwrap(),
            "| modular | f32 | 0.9000 (0.9000-0.9000) | 0.8000 | 0.8500 | 1,500 | 0.500 | 3.0 |"
        );
    }

    #[test]
    fn parallel_keeps_the_order_and_reports_errors() {
        let items: Vec<u32> = (0..50).collect();
        assert_eq!(
            parallel(&items, 4, |&x| Ok(x * 2)).unwrap(),
            (0..50).map(|x| x * 2).collect::<Vec<_>>()
        );
        let failed = parallel(&items, 3, |&x| {
            if x == 7 {
                Err(Error("seven".into()))
            } else {
                Ok(x)
            }
        });
        assert_eq!(failed.unwrap_err().0, "seven");
    }
}
