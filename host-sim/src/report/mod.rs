//! What a run leaves behind: rules files, their readable text, and plots.

pub mod plot;
pub mod rules_file;
pub mod rules_text;
