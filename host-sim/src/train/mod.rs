//! Training: the benchmark trial loops and the robot's training schedule.

pub mod robot;
pub mod trials;
