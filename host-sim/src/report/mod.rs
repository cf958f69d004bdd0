//! What a run leaves behind: rules files, plots and replays.

pub mod plot;
pub mod replay;
pub mod rules_file;
