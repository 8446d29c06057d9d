use serde::{Deserialize, Serialize};

/// A unicycle velocity command or measurement.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Twist {
    /// Forward speed (m/s).
    pub v: f64,
    /// Yaw rate (rad/s), positive counter-clockwise.
    pub omega: f64,
}

impl Twist {
    /// Standing still.
    pub const ZERO: Self = Self { v: 0.0, omega: 0.0 };

    /// A twist from its components.
    pub const fn new(v: f64, omega: f64) -> Self {
        Self { v, omega }
    }

    /// Both components are finite.
    pub fn is_finite(self) -> bool {
        self.v.is_finite() && self.omega.is_finite()
    }
}
