//! The host side of `lcs-nostd`: benchmark environments, the robot's
//! training, the link to a device, and reports.
//!
//! The modules are layers; each imports only from the layers above it in
//! this list:
//! - [`numeric`], [`output`]: the strength types by name, files written
//!   atomically and output directories swapped in whole, under a lock;
//! - [`env`](mod@env): what a learner senses and does: the multiplexer, the woods,
//!   the robot's world and its teacher;
//! - [`train`]: the trial loops and the robot's training schedule;
//! - [`link`]: transports, the remote trainee, QEMU, the device's log;
//! - [`report`]: rules files, plots and the replay page;
//! - [`session`]: the robot trained on a target, evaluated, shown, replayed;
//! - [`compare`]: the fixed-vs-float comparison, runs of sessions.
//!
//! The command line itself (argument types, one function per subcommand)
//! lives in the binary, `src/main.rs` and `src/cli/`.
#![deny(missing_docs)]

pub mod compare;
pub mod env;
pub mod link;
pub mod numeric;
pub mod output;
pub mod report;
pub mod session;
pub mod train;
