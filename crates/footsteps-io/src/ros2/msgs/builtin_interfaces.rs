//! `builtin_interfaces`: time and duration.

use super::ros_message;
use footsteps_core::Timestamp;
use serde::{Deserialize, Serialize};

/// `builtin_interfaces/Time`: seconds and nanoseconds (since the Unix epoch for
/// recorded data; since the run's start for simulated runs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Time {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds, in [0, 1e9).
    pub nanosec: u32,
}
ros_message!(Time, "builtin_interfaces/msg/Time");

impl From<Timestamp> for Time {
    /// Splits integer nanoseconds; times beyond ±68 years of the epoch saturate.
    fn from(t: Timestamp) -> Self {
        let n = t.nanos();
        let sec = n
            .div_euclid(1_000_000_000)
            .clamp(i32::MIN as i64, i32::MAX as i64) as i32;
        Self {
            sec,
            nanosec: n.rem_euclid(1_000_000_000) as u32,
        }
    }
}

impl From<Time> for Timestamp {
    fn from(t: Time) -> Self {
        Timestamp::from_nanos(t.sec as i64 * 1_000_000_000 + t.nanosec as i64)
    }
}

/// `builtin_interfaces/Duration`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Duration {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds, in [0, 1e9).
    pub nanosec: u32,
}
ros_message!(Duration, "builtin_interfaces/msg/Duration");
