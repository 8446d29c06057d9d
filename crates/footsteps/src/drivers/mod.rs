//! Drivers that command the simulated robot without the real pipeline: baselines and
//! stand-ins for tests and demos.

pub mod ground_truth;

pub use ground_truth::{GroundTruthDriver, GroundTruthDriverParams};
