//! Talking to the firmware's targets from the host, for `host-sim` and
//! `cargo xtask` alike: the one QEMU command line and the emulator it
//! starts ([`qemu`]), where the firmware ELFs are, the link firmware's
//! defmt log ([`log`]), and the strength types' names ([`Numeric`]).
//!
//! It is small on purpose: `cargo xtask` (the thumb builds, the QEMU runs,
//! the cargo runner) depends on it and not on the simulator.

pub mod log;
pub mod numeric;
pub mod qemu;

pub use numeric::Numeric;
