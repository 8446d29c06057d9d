use serde::{Deserialize, Serialize};

/// A point in time, in integer nanoseconds since an arbitrary epoch (the run's start in
/// simulation, the Unix epoch for recorded data). Integers keep long runs exact.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize,
)]
#[serde(transparent)]
pub struct Timestamp {
    nanos: i64,
}

impl Timestamp {
    /// The epoch itself.
    pub const ZERO: Self = Self { nanos: 0 };

    /// From integer nanoseconds.
    pub const fn from_nanos(nanos: i64) -> Self {
        Self { nanos }
    }

    /// From seconds, rounded to the nearest nanosecond.
    pub fn from_secs_f64(secs: f64) -> Self {
        Self {
            nanos: (secs * 1e9).round() as i64,
        }
    }

    /// Integer nanoseconds since the epoch.
    pub const fn nanos(self) -> i64 {
        self.nanos
    }

    /// Seconds since the epoch.
    pub fn as_secs_f64(self) -> f64 {
        self.nanos as f64 * 1e-9
    }

    /// `self − earlier` in seconds (negative if `earlier` is later).
    pub fn secs_since(self, earlier: Timestamp) -> f64 {
        (self.nanos - earlier.nanos) as f64 * 1e-9
    }

    /// This time shifted by `secs` seconds.
    pub fn add_secs(self, secs: f64) -> Self {
        Self {
            nanos: self.nanos + (secs * 1e9).round() as i64,
        }
    }
}

impl std::fmt::Display for Timestamp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:.6} s", self.as_secs_f64())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seconds_round_trip_to_the_nanosecond() {
        let t = Timestamp::from_secs_f64(1_234.567_890_123);
        assert_eq!(t.nanos(), 1_234_567_890_123);
        assert!((t.as_secs_f64() - 1_234.567_890_123).abs() < 1e-9);
        assert!((t.add_secs(0.5).secs_since(t) - 0.5).abs() < 1e-12);
    }
}
