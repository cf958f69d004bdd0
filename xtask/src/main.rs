//! `cargo xtask`: the project's firmware, QEMU and measurement tasks. How to
//! build for the thumb targets on this machine, run the firmware under QEMU
//! and measure it lives in `target-link` (`toolchain`, `firmware`, `run`,
//! `cost`), which host-sim calls too; here are the tasks. The cargo runner
//! is `firmware-runner`, a crate of its own so that xtask builds without the
//! defmt decoder; `cargo xtask run` builds it and runs the firmware through
//! it, and `cargo xtask qemu` is its alias ([`qemu`]).
//!
//! ```sh
//! cargo xtask build-firmware                       # every thumb build; link ELFs in target/thumb/elf/
//! cargo xtask run self-test                        # build a firmware program, boot it under QEMU
//! cargo xtask run measure --target thumbv6m-none-eabi --board microbit --release
//! cargo xtask flash link --release                 # the micro:bit v2 through probe-rs (real board)
//! cargo xtask qemu target/thumb/elf/firmware-stub-i16f16.elf   # boot an ELF (firmware-runner)
//! cargo xtask storage-check                        # the rule store on the NVMC of QEMU microbit
//! cargo xtask target-figures --json                # flash, RAM and instructions per step
//! cargo xtask budget-check                         # fails when a cycle outgrows xtask/cycle-budget.toml
//! ```
//!
//! `cargo xtask --help` lists every task. A task that fails says why on
//! stderr and exits with a non-zero status.

mod budget;
mod error;
mod qemu;
mod robot_table;
mod stats;
mod storage_check;
mod tasks;
mod uart_echo;

use clap::{Parser, Subcommand};
use std::process::ExitCode;
use target_link::Numeric;

/// The project's firmware, QEMU and measurement tasks.
#[derive(Debug, Parser)]
#[command(name = "cargo xtask", bin_name = "cargo xtask", version)]
struct Cli {
    #[command(subcommand)]
    task: Task,
}

#[derive(Debug, Subcommand)]
enum Task {
    /// Every thumb build: lcs-nostd (v7em, v7em+defmt, v6m), every firmware
    /// program (debug, both targets, and the micro:bit and micro:bit v2
    /// boards), and the release link program (the micro:bit v2's too),
    /// whose ELFs for the default board go to
    /// target/thumb/elf/firmware-stub-{i16f16,f32}.elf, and with XCS nodes
    /// (the feature `xcs`) to firmware-stub-{i16f16,f32}-xcs.elf.
    #[command(visible_alias = "thumb-build")]
    BuildFirmware,
    /// Builds a firmware program (src/bin/) and boots it under QEMU through
    /// cargo's runner; exits with the firmware's status.
    Run(tasks::RunArgs),
    /// Builds a firmware program for a real board (the micro:bit v2) and
    /// runs it there with `probe-rs run --chip <the ELF's chip>`: flashed,
    /// its RTT log shown; exits with the firmware's status. Needs probe-rs
    /// and the board on USB.
    Flash(tasks::FlashArgs),
    /// Boots a firmware ELF under QEMU with `firmware-runner [OPTIONS] ELF`
    /// (the cargo runner of the thumb targets; `cargo xtask qemu --help`
    /// is its help): text passes through, a defmt log is decoded with the
    /// ELF; exits with the firmware's status.
    #[command(visible_alias = "qemu-run", disable_help_flag = true)]
    Qemu {
        /// The runner's options, then the ELF.
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
    /// Checks the firmware's UART0 driver end to end: random bytes through
    /// the uart-echo program on QEMU come back identical.
    UartEchoCheck {
        /// Bytes to echo.
        #[arg(default_value_t = 400)]
        bytes: usize,
        /// Seed of the random bytes (default: from the clock; printed).
        #[arg(long)]
        seed: Option<u64>,
    },
    /// Checks the HardFault handler: the fault program must make QEMU exit
    /// with a failing status within seconds, with the fault's report.
    FaultCheck,
    /// Checks the rule store on the boards' flash: the storage-check program
    /// saves, loads back, wraps the region and cuts the power at every step
    /// of a save, on QEMU microbit (the nRF51's NVMC) and mps2-an386 (RAM).
    StorageCheck,
    /// Instructions per step on the target: the measure program under QEMU
    /// with -icount (M4F on mps2-an386, M0 on microbit).
    Measure {
        /// Skip the Cortex-M0 runs.
        #[arg(long)]
        no_m0: bool,
    },
    /// The target cost of each numeric type, tab-separated on stdout: flash
    /// and mean instructions of a learning step and of a hierarchy learning
    /// cycle, per core (what `host-sim compare --target-cost` measures).
    TargetCost {
        /// Skip the Cortex-M0.
        #[arg(long)]
        no_m0: bool,
        /// One JSON array of {core, numeric, metric, value} instead of the table.
        #[arg(long)]
        json: bool,
        /// The numeric types (default: all four).
        #[arg(value_enum)]
        numerics: Vec<Numeric>,
    },
    /// The target figures: flash and static RAM of the release link program
    /// for both cores and numeric types, then the measure runs.
    TargetFigures {
        /// Skip the Cortex-M0 runs.
        #[arg(long)]
        no_m0: bool,
        /// End with one line holding the README's key figures as a JSON object.
        #[arg(long)]
        json: bool,
    },
    /// The instruction budget: measures the I16F16 cycles on both cores and
    /// fails when one rises more than the tolerance above
    /// xtask/cycle-budget.toml.
    BudgetCheck {
        /// Write the measured figures into the budget file instead.
        #[arg(long)]
        update: bool,
    },
    /// Flash and static RAM of the release link program for the Cortex-M4F.
    SizeReport {
        /// More arguments for cargo build, such as `--features f32`.
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        cargo_args: Vec<String>,
    },
    /// Runs the thumb toolchain's cargo (rustup's with thumb targets, or
    /// Debian's with -Z build-std) with these arguments, target dir
    /// target/thumb: e.g. `thumb-cargo clippy --manifest-path
    /// firmware-stub/Cargo.toml --target thumbv7em-none-eabihf -- -D warnings`.
    ThumbCargo {
        /// The cargo command and its arguments.
        #[arg(trailing_var_arg = true, allow_hyphen_values = true, required = true)]
        args: Vec<String>,
    },
    /// Prints, as shell `export` lines, what plain `cargo` needs in its
    /// environment to build for the thumb targets here (nothing where
    /// rustup has them): `eval "$(cargo xtask thumb-env)"`, then `cd
    /// firmware-stub && cargo run --release --bin self-test`.
    ThumbEnv,
    /// The robot's figures as markdown tables (the README's): every training
    /// mode and ablation over seeds, and the modular controller on worlds it
    /// has never seen (runs `host-sim train --json` many times).
    RobotTable(robot_table::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.task {
        Task::BuildFirmware => tasks::build_firmware(),
        Task::Run(args) => tasks::run(&args),
        Task::Flash(args) => tasks::flash(&args),
        Task::Qemu { args } => qemu::qemu(&args),
        Task::UartEchoCheck { bytes, seed } => uart_echo::check(bytes, seed),
        Task::FaultCheck => tasks::fault_check(),
        Task::StorageCheck => storage_check::check(),
        Task::Measure { no_m0 } => tasks::measure(!no_m0).map(|_| 0),
        Task::TargetCost {
            no_m0,
            json,
            numerics,
        } => tasks::target_cost(!no_m0, json, &numerics),
        Task::TargetFigures { no_m0, json } => tasks::target_figures(!no_m0, json),
        Task::BudgetCheck { update } => budget::check(update),
        Task::SizeReport { cargo_args } => tasks::size_report(&cargo_args),
        Task::ThumbCargo { args } => tasks::thumb_cargo(&args),
        Task::ThumbEnv => tasks::thumb_env(),
        Task::RobotTable(args) => robot_table::run(&args),
    };
    match result {
        Ok(0) => ExitCode::SUCCESS,
        Ok(status) => ExitCode::from(u8::try_from(status).unwrap_or(1).max(1)),
        Err(error) => {
            eprintln!("xtask: error: {error}");
            ExitCode::FAILURE
        }
    }
}
