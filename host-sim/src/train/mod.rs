//! Training: the benchmark trial loops and the robot's training schedule.

pub mod curve;
pub mod robot;
pub mod stuck;
pub mod task;
pub mod trials;
