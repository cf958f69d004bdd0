//! Training: the benchmark trial loops, the robot's training schedule, and
//! the task figures of its frozen evaluations and of the baseline policies.

pub mod baseline;
pub mod curve;
pub mod robot;
pub mod stuck;
pub mod task;
pub mod trials;
