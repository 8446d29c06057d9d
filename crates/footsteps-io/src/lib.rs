//! Recorded data and figures: run logs, plots, ROS 1 bags, MCAP and ROS 2 CDR messages.
//! The only library crate that knows file and wire formats.

pub mod mcap_log;
pub mod plot;
pub mod ros1;
pub mod ros2;
pub mod runlog;
