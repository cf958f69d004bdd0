//! What a run leaves behind: rules files and plots.

pub mod plot;
pub mod rules_file;
