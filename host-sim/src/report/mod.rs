//! What a run leaves behind: rules files, the fixed-vs-float comparison and
//! the plots.

pub mod compare;
pub mod plot;
pub mod rules_file;
