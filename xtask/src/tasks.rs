//! The tasks that build firmware and run it: `build-firmware`, `run`,
//! `flash`, `fault-check`, `measure`, `target-cost`, `target-figures`,
//! `size-report`, `thumb-cargo`.

use crate::error::{bail, Context, Result};
use crate::qemu::runner_exe;
use clap::ValueEnum;
use std::process::Stdio;
use std::time::{Duration, Instant};
use target_link::cost::{self, run_measure, Core, MeasureRun, Measured};
use target_link::elf::{BoardNote, RunsOn};
use target_link::firmware::{
    build_all, figures_board, Build, DEFAULT_BOARD, M0, M4F, MICROBIT, MICROBIT_V2,
};
use target_link::run::{self, probe_rs_run, RunnerOptions};
use target_link::size::Sizes;
use target_link::toolchain::Toolchain;
use target_link::Numeric;

/// `build-firmware`: everything that must build for the Cortex-M targets,
/// each cargo command echoed on stdout.
pub fn build_firmware() -> Result<i32> {
    let toolchain = Toolchain::detect()?;
    println!("thumb toolchain: {}", toolchain.describe());
    build_all(&toolchain, &mut |command| println!("{command}"))?;
    Ok(0)
}

/// Which firmware program to build, and how: `run`'s and `flash`'s
/// arguments.
#[derive(Debug, clap::Args)]
pub struct ProgramArgs {
    /// The program (firmware-stub/src/bin/): link, self-test, measure,
    /// uart-echo, fault, storage-check.
    pub program: String,
    /// The thumb target.
    #[arg(long, default_value = M4F)]
    pub target: String,
    /// Build with the release profile.
    #[arg(long)]
    pub release: bool,
    /// The controller's numeric type.
    #[arg(long, value_enum, default_value = "i16f16")]
    pub numeric: Numeric,
    /// The board (a firmware feature `board-<BOARD>`): mps2-an386 or
    /// microbit under QEMU, microbit-v2 on the hardware (default:
    /// mps2-an386 for `run`, microbit-v2 for `flash`).
    #[arg(long)]
    pub board: Option<String>,
    /// More firmware features.
    #[arg(long, value_delimiter = ',')]
    pub features: Vec<String>,
}

impl ProgramArgs {
    /// The build of the program, on `default_board` unless `--board` says.
    fn build<'a>(&'a self, default_board: &'a str) -> Build<'a> {
        Build {
            target: &self.target,
            release: self.release,
            numeric: self.numeric,
            board: self.board.as_deref().unwrap_or(default_board),
            bins: vec![&self.program],
            features: self.features.clone(),
            target_dir: None,
            quiet: false,
        }
    }
}

/// `run`'s arguments.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    #[command(flatten)]
    pub program: ProgramArgs,
    #[command(flatten)]
    pub runner: RunnerOptions,
}

/// `run`: `cargo run` of the program with `firmware-runner` as the runner,
/// built first with the host's cargo (so that no second cargo starts inside
/// the thumb toolchain's environment); the result is the firmware's exit
/// status. A program for the micro:bit v2 builds, and the runner then
/// hands it to probe-rs.
pub fn run(args: &RunArgs) -> Result<i32> {
    let toolchain = Toolchain::detect()?;
    let build = args.program.build(DEFAULT_BOARD);
    let mut runner = vec![runner_exe()?.display().to_string()];
    runner.extend(args.runner.to_args());
    // A string, not an array: cargo cannot merge an array into the string
    // of .cargo/config.toml, and splits a string at whitespace.
    if runner.iter().any(|part| part.contains(char::is_whitespace)) {
        bail!("the runner {runner:?} has whitespace in a part: cargo would split it there");
    }
    let runner = serde_json::to_string(&runner.join(" ")).expect("strings serialise");
    let mut cargo_args = vec!["run".to_string()];
    cargo_args.extend(build.args());
    cargo_args.extend([
        "--config".into(),
        format!("target.{}.runner={runner}", build.target),
    ]);
    let status = toolchain
        .cargo(&cargo_args)
        .status()
        .context(|| "cannot run cargo".into())?;
    Ok(status.code().unwrap_or(1))
}

/// `flash`'s arguments.
#[derive(Debug, clap::Args)]
pub struct FlashArgs {
    #[command(flatten)]
    pub program: ProgramArgs,
    /// More arguments for `probe-rs run`, after `--` (such as `--probe
    /// VID:PID` or `--connect-under-reset`).
    #[arg(last = true)]
    pub probe_rs_args: Vec<String>,
}

/// `flash`: builds the program for a real board (the micro:bit v2 unless
/// `--board` says), then `probe-rs run --chip CHIP ELF` with the chip its
/// board note names: probe-rs flashes it, shows its RTT log decoded, and
/// exits with the firmware's status (a semihosting exit) or on Ctrl-C.
/// Fails, saying so and how to flash the ELF by hand, if probe-rs is not
/// installed.
pub fn flash(args: &FlashArgs) -> Result<i32> {
    let toolchain = Toolchain::detect()?;
    let build = args.program.build(MICROBIT_V2);
    build.run(&toolchain, &[])?;
    let elf = build.elf(&args.program.program);
    let chip = match BoardNote::of_elf_file(&elf)?.runs_on {
        RunsOn::Hardware { chip, .. } => chip,
        RunsOn::Qemu(machine) => bail!(
            "board {} runs under QEMU (machine {machine}), not on hardware: \
             cargo xtask run {} --board {}",
            build.board,
            args.program.program,
            build.board
        ),
    };
    Ok(probe_rs_run(&chip, &elf, &args.probe_rs_args)?)
}

/// `fault-check`: the fault program on every target and board must end the
/// QEMU run with status 1, quickly, with the HardFault report.
pub fn fault_check() -> Result<i32> {
    let toolchain = Toolchain::detect()?;
    // (target, board); each run right after its build, which leaves its ELF
    // in the same place.
    for (target, board) in [(M0, MICROBIT), (M0, DEFAULT_BOARD), (M4F, DEFAULT_BOARD)] {
        let build = Build {
            board,
            bins: vec!["fault"],
            quiet: true,
            ..Build::new(target)
        };
        build.run(&toolchain, &[])?;
        let elf = build.elf("fault");
        let qemu = run::for_elf(&elf)?;
        let start = Instant::now();
        let (status, output) = run::output(&qemu, Duration::from_secs(30))?;
        let took = start.elapsed();
        let report = output.lines().find(|l| l.starts_with("hard fault: pc "));
        let verdict = match (status.code(), report) {
            (Some(1), Some(_)) if took < Duration::from_secs(10) => None,
            (Some(1), Some(_)) => Some(format!("took {took:.1?}, want a few seconds at most")),
            (Some(1), None) => Some("no \"hard fault: pc ...\" report".into()),
            _ => Some(format!("QEMU exited with {status}, want status 1")),
        };
        if let Some(why) = verdict {
            bail!(
                "fault check, {target} on {}: {why}; the firmware printed:\n{output}",
                qemu.machine
            );
        }
        println!(
            "fault check, {target} on {}: QEMU exited 1 after {:.2} s: {}",
            qemu.machine,
            took.as_secs_f64(),
            report.unwrap_or_default()
        );
    }
    println!("fault check ok");
    Ok(0)
}

/// The measure runs, each core on its [`figures_board`].
pub fn measure_runs(m0: bool) -> Vec<MeasureRun> {
    let targets: &[&'static str] = if m0 { &[M4F, M0] } else { &[M4F] };
    targets
        .iter()
        .flat_map(|&target| {
            [Numeric::I16f16, Numeric::F32].map(|numeric| MeasureRun {
                target,
                numeric,
                board: figures_board(target, numeric),
            })
        })
        .collect()
}

/// `measure`: every run's figures, as instructions, with the calibration.
pub fn measure(m0: bool) -> Result<Vec<Measured>> {
    let toolchain = Toolchain::detect()?;
    let mut all = Vec::new();
    for run in measure_runs(m0) {
        let (measured, status) = run_measure(&toolchain, run, None)?;
        let ns = measured.ns_per_tick();
        println!(
            "== {} {} measure, board {}, on {}: 1 tick = {ns} ns, instructions = ticks * {ns} / {}",
            run.target,
            run.numeric.name(),
            run.board,
            measured.machine,
            target_link::measure::ns_per_instruction()
        );
        for line in &measured.readings.other {
            println!("{line}");
        }
        if !status.success() {
            bail!("the measure program failed ({status})");
        }
        let (report, ok) = measured.readings.report(ns)?;
        print!("{report}");
        if !ok {
            bail!("the calibration is off: the ticks-to-instructions formula does not hold");
        }
        all.push(measured);
    }
    Ok(all)
}

/// `target-cost`: see the task's help. The figures of
/// [`target_link::cost::measure`] as tab-separated lines on stdout (header,
/// then `core numeric metric value`), or one JSON array; progress on stderr.
pub fn target_cost(m0: bool, json: bool, numerics: &[Numeric]) -> Result<i32> {
    let numerics = if numerics.is_empty() {
        Numeric::value_variants()
    } else {
        numerics
    };
    let cores: &[Core] = if m0 { &Core::ALL } else { &[Core::M4f] };
    let costs = cost::measure(numerics, cores)?;
    // Core by core, as they were measured; a metric the firmware did not
    // report is left out.
    let rows: Vec<(&str, &str, &str, u64)> = cores
        .iter()
        .flat_map(|&core| {
            costs.iter().flat_map(move |(numeric, cost)| {
                cost.of_core(core)
                    .into_iter()
                    .filter_map(move |(metric, value)| {
                        Some((core.name(), numeric.name(), metric, value?))
                    })
            })
        })
        .collect();
    if json {
        let records: Vec<serde_json::Value> = rows
            .iter()
            .map(|&(core, numeric, metric, value)| {
                serde_json::json!({
                    "core": core,
                    "numeric": numeric,
                    "metric": metric,
                    "value": value,
                })
            })
            .collect();
        println!("{}", serde_json::Value::Array(records));
    } else {
        println!("core\tnumeric\tmetric\tvalue");
        for (core, numeric, metric, value) in rows {
            println!("{core}\t{numeric}\t{metric}\t{value}");
        }
    }
    Ok(0)
}

/// `target-figures`: the size table of the release link program, the
/// measure runs, and with `json` a last line of key figures.
pub fn target_figures(m0: bool, json: bool) -> Result<i32> {
    let toolchain = Toolchain::detect()?;
    println!("== release link firmware: flash and static RAM (bytes)");
    println!(
        "  {:<22} {:<11} {:<7} {:>8} {:>8} {:>8} {:>8} {:>8}",
        "target", "board", "numeric", "text", "data", "bss", "flash", "ram"
    );
    let mut link_m4f = None;
    for target in [M4F, M0] {
        for numeric in [Numeric::I16f16, Numeric::F32] {
            let board = figures_board(target, numeric);
            let build = Build {
                board,
                quiet: true,
                ..Build::release_bin(target, "link", numeric)
            };
            build.run_stdout_on_stderr(&toolchain)?;
            let sizes = Sizes::of_elf(&build.elf("link"))?;
            println!(
                "  {:<22} {:<11} {:<7} {:>8} {:>8} {:>8} {:>8} {:>8}",
                target,
                board,
                numeric.name(),
                sizes.text,
                sizes.data,
                sizes.bss,
                sizes.flash(),
                sizes.ram()
            );
            if target == M4F && numeric == Numeric::I16f16 {
                link_m4f = Some(sizes);
            }
        }
    }
    println!();
    let measured = measure(m0)?;
    if json {
        // One I16F16 run per core (on its figures_board).
        let mean = |target, name| {
            measured
                .iter()
                .find(|m| m.run.target == target && m.run.numeric == Numeric::I16f16)
                .and_then(|m| m.mean(name))
        };
        let link = link_m4f.expect("the loop measured it");
        let figures = serde_json::json!({
            "learn_cycle_m4f_i16f16": mean(M4F, "hierarchy-learn"),
            "exploit_cycle_m4f_i16f16": mean(M4F, "hierarchy-exploit"),
            "learn_cycle_m0_i16f16": mean(M0, "hierarchy-learn"),
            "exploit_cycle_m0_i16f16": mean(M0, "hierarchy-exploit"),
            // XCS on the 6-multiplexer in the board's macro-classifier
            // slots: N = 400 on the M4F (17 KB), 64 on the micro:bit.
            "xcs_learn_step_m4f_i16f16": mean(M4F, "xcs-learn"),
            "xcs_exploit_step_m4f_i16f16": mean(M4F, "xcs-exploit"),
            "xcs_learn_step_m0_i16f16": mean(M0, "xcs-learn"),
            "xcs_exploit_step_m0_i16f16": mean(M0, "xcs-exploit"),
            // The default command's controller, XCS at AVOID and FINAL in
            // 2,000 slots each (the M4F board only): every slot taken.
            "xcs_hierarchy_learn_cycle_m4f_i16f16": mean(M4F, "xcs-hierarchy-learn"),
            "xcs_hierarchy_exploit_cycle_m4f_i16f16": mean(M4F, "xcs-hierarchy-exploit"),
            "static_ram_link_m4f": link.ram(),
            "flash_link_m4f": link.flash(),
        });
        println!("{figures}");
    }
    Ok(0)
}

/// `size-report`: flash and static RAM of the release link program (M4F).
pub fn size_report(cargo_args: &[String]) -> Result<i32> {
    let toolchain = Toolchain::detect()?;
    let build = Build::release_bin(M4F, "link", Numeric::I16f16);
    build.run(&toolchain, cargo_args)?;
    let sizes = Sizes::of_elf(&build.elf("link"))?;
    println!(
        "text {}  data {}  bss {} bytes",
        sizes.text, sizes.data, sizes.bss
    );
    println!(
        "flash (text+data) {} bytes, static RAM (data+bss) {} bytes",
        sizes.flash(),
        sizes.ram()
    );
    if sizes.flash_ram > 0 {
        println!(
            "and the rule store's RAM flash (.flash_ram, not in bss above) {} bytes",
            sizes.flash_ram
        );
    }
    Ok(0)
}

/// `thumb-env`: the environment plain cargo needs for the thumb targets, as
/// shell `export` lines after a comment naming the toolchain.
pub fn thumb_env() -> Result<i32> {
    let toolchain = Toolchain::detect()?;
    println!("# {}", toolchain.describe());
    for (key, value) in toolchain.environment() {
        println!("export {key}={value}");
    }
    Ok(0)
}

/// `thumb-cargo`: the thumb toolchain's cargo with `args`.
pub fn thumb_cargo(args: &[String]) -> Result<i32> {
    let toolchain = Toolchain::detect()?;
    let status = toolchain
        .cargo(args)
        .stdin(Stdio::inherit())
        .status()
        .context(|| "cannot run cargo".into())?;
    Ok(status.code().unwrap_or(1))
}
