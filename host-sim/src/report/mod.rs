//! What a run leaves behind: rules files, their readable text, plots and replays.

pub mod plot;
pub mod replay;
pub mod rules_file;
pub mod rules_text;
