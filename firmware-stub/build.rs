//! Copies the board's memory layout, `memory-<board>.x` for the one
//! `board-<board>` feature (`memory-mps2-an386.x`, `memory-microbit.x`,
//! `memory-microbit-v2.x`), to
//! `$OUT_DIR/memory.x` where cortex-m-rt's `link.x` INCLUDEs it, and passes
//! `-Tlink.x` and defmt's `-Tdefmt.x` for the programs only, so no RUSTFLAGS
//! or `.cargo/config` is needed; and makes the linker keep the board note
//! (`board_note!` in `src/lib.rs`). No file in the package may be called
//! `memory.x`: the linker runs here and would find it first.
//!
//! defmt keeps only `error` logs unless `DEFMT_LOG` says otherwise; this crate
//! is compiled with `DEFMT_LOG=info` unless the build's environment sets it.

use std::{env, fs, path::PathBuf};

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").unwrap());
    // CARGO_FEATURE_BOARD_MPS2_AN386 -> "mps2-an386".
    let boards: Vec<String> = env::vars()
        .filter_map(|(key, _)| {
            let board = key.strip_prefix("CARGO_FEATURE_BOARD_")?;
            Some(board.to_lowercase().replace('_', "-"))
        })
        .collect();
    let [board] = &boards[..] else {
        panic!(
            "firmware-stub needs exactly one board feature (board-mps2-an386, the default, \
             or --no-default-features --features board-microbit or board-microbit-v2); \
             got {boards:?}"
        );
    };
    let memory = format!("memory-{board}.x");
    fs::copy(&memory, out.join("memory.x")).unwrap_or_else(|e| panic!("{memory}: {e}"));
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rustc-link-arg-bins=-Tlink.x");
    println!("cargo:rustc-link-arg-bins=-Tdefmt.x");
    // The board note (`board_note!`), kept in every program for the host.
    println!("cargo:rustc-link-arg-bins=--undefined=__firmware_board_note");
    // defmt's macros read DEFMT_LOG while this crate compiles.
    let level = env::var("DEFMT_LOG").unwrap_or_else(|_| "info".into());
    println!("cargo:rustc-env=DEFMT_LOG={level}");
    println!("cargo:rerun-if-env-changed=DEFMT_LOG");
    println!("cargo:rerun-if-changed={memory}");
    println!("cargo:rerun-if-changed=build.rs");
}
