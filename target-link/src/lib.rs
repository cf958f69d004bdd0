//! Talking to the firmware's targets from the host, for `host-sim`, `cargo
//! xtask` and the cargo runner alike: the one QEMU command line and the
//! emulator it starts ([`qemu`]), where the firmware ELFs are, the link
//! firmware's defmt log (`log`, with the feature `log`), and the strength
//! types' names ([`Numeric`]); and the thumb builds ([`toolchain`],
//! [`firmware`]) and firmware runs ([`run`]) behind the target cost
//! ([`cost`]), read from the ELFs ([`elf`], [`size`]) and the measure
//! program's output ([`measure`]).
//!
//! It is small on purpose: `cargo xtask` (the thumb builds, the QEMU runs)
//! and `firmware-runner` (the cargo runner) depend on it and not on the
//! simulator, and the simulator calls it for the target cost instead of
//! running `cargo xtask`. The defmt decoder is most of its dependencies, so
//! only what shows the log (host-sim, the runner) turns on `log`.

pub mod cost;
pub mod elf;
pub mod firmware;
#[cfg(feature = "log")]
pub mod log;
pub mod measure;
pub mod numeric;
pub mod qemu;
pub mod run;
pub mod size;
pub mod toolchain;

pub use numeric::Numeric;
