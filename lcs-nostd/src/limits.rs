//! Bounds of the engine that the errors name too, in a module of their own
//! that imports nothing, so that no module's import of the errors makes a
//! circle.

/// The most messages a list may hold (the GA keeps a copy of the last list
/// for niche mutation).
pub const MAX_LIST: usize = 8;

/// The most actions an XCS learner takes.
pub const MAX_ACTIONS: usize = 32;
