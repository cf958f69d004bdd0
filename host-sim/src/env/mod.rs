//! What a learner senses and does: the benchmark environments and the
//! robot's world with its teacher.

pub mod mux;
pub mod teacher;
pub mod woods;
pub mod world;
