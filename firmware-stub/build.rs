//! Copies the memory layout, `memory-mps2-an386.x` (with the `microbit`
//! feature, `memory-microbit.x`), to `$OUT_DIR/memory.x` where cortex-m-rt's
//! `link.x` INCLUDEs it, and passes `-Tlink.x` and defmt's `-Tdefmt.x` for the
//! binary only, so no RUSTFLAGS or `.cargo/config` is needed. No file in the
//! package may be called `memory.x`: the linker runs here and would find it
//! first.
//!
//! defmt keeps only `error` logs unless `DEFMT_LOG` says otherwise; this crate
//! is compiled with `DEFMT_LOG=info` unless the build's environment sets it.

use std::{env, fs, path::PathBuf};

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").unwrap());
    let memory = if env::var_os("CARGO_FEATURE_MICROBIT").is_some() {
        "memory-microbit.x"
    } else {
        "memory-mps2-an386.x"
    };
    fs::copy(memory, out.join("memory.x")).unwrap();
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rustc-link-arg-bins=-Tlink.x");
    println!("cargo:rustc-link-arg-bins=-Tdefmt.x");
    // defmt's macros read DEFMT_LOG while this crate compiles.
    let level = env::var("DEFMT_LOG").unwrap_or_else(|_| "info".into());
    println!("cargo:rustc-env=DEFMT_LOG={level}");
    println!("cargo:rerun-if-env-changed=DEFMT_LOG");
    println!("cargo:rerun-if-changed=memory-mps2-an386.x");
    println!("cargo:rerun-if-changed=memory-microbit.x");
    println!("cargo:rerun-if-changed=build.rs");
}
