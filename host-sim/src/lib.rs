//! The host side of `lcs-nostd`: benchmark environments, the simulator and
//! the command line.
#![deny(missing_docs)]

pub mod compare;
pub mod experiment;
pub mod link;
pub mod maze;
pub mod mux;
pub mod numeric;
pub mod output;
pub mod plot;
pub mod qemu;
pub mod remote;
pub mod robot_cli;
pub mod rules_file;
pub mod target_log;
pub mod teacher;
pub mod train;
pub mod world;
