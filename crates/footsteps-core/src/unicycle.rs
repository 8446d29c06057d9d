use crate::{Pose2, Twist};

/// One step of the paper's discrete unicycle (eq. 1): forward Euler over `dt` seconds
/// with the twist held constant. `dt` may vary from step to step.
pub fn unicycle_step(pose: Pose2, twist: Twist, dt: f64) -> Pose2 {
    let (s, c) = pose.theta.sin_cos();
    Pose2::new(
        pose.x + c * twist.v * dt,
        pose.y + s * twist.v * dt,
        pose.theta + twist.omega * dt,
    )
}

/// The exact unicycle motion over `dt` with a constant twist (an arc of radius v/ω), for
/// simulation ground truth, where Euler's error would bias long runs.
pub fn unicycle_step_exact(pose: Pose2, twist: Twist, dt: f64) -> Pose2 {
    let dtheta = twist.omega * dt;
    if dtheta.abs() < 1e-9 {
        // The arc is a straight line to within rounding; the midpoint heading is exact to O(dθ²).
        let mid = pose.theta + 0.5 * dtheta;
        return Pose2::new(
            pose.x + mid.cos() * twist.v * dt,
            pose.y + mid.sin() * twist.v * dt,
            pose.theta + dtheta,
        );
    }
    let r = twist.v / twist.omega;
    let theta1 = pose.theta + dtheta;
    Pose2::new(
        pose.x + r * (theta1.sin() - pose.theta.sin()),
        pose.y - r * (theta1.cos() - pose.theta.cos()),
        theta1,
    )
}
