use std::f64::consts::{PI, TAU};

/// Wraps an angle into (−π, π]. Non-finite input stays non-finite (NaN), so that the
/// caller's own finiteness checks still see it.
pub fn wrap_angle(angle: f64) -> f64 {
    if (-PI..=PI).contains(&angle) && angle != -PI {
        return angle;
    }
    let wrapped = (angle + PI).rem_euclid(TAU) - PI;
    if wrapped == -PI { PI } else { wrapped }
}

/// The signed smallest rotation from `from` to `to`, in (−π, π].
pub fn angle_diff(to: f64, from: f64) -> f64 {
    wrap_angle(to - from)
}
