//! Teach and repeat: before a stored path is driven again without a leader, the robot must
//! stand near its start and face along it.

use crate::error::ControlError;
use crate::frenet::FrenetPath;
use footsteps_core::{Pose2, angle_diff};

/// How close to a stored path's start the robot must be to repeat it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StartTolerance {
    /// Largest distance (m) from the path's first point, default 0.5.
    pub max_distance_m: f64,
    /// Largest heading difference (rad) from the path's start tangent, default 0.5.
    pub max_heading_error_rad: f64,
}

impl Default for StartTolerance {
    fn default() -> Self {
        Self {
            max_distance_m: 0.5,
            max_heading_error_rad: 0.5,
        }
    }
}

/// Checks that a robot at `world_from_robot` may start repeating `path`: the path has a
/// positive finite length and the robot is within `tolerance` of its start.
pub fn check_start<P: FrenetPath + ?Sized>(
    path: &P,
    world_from_robot: Pose2,
    tolerance: &StartTolerance,
) -> Result<(), ControlError> {
    let length = path.length();
    if !(length.is_finite() && length > 0.0) {
        return Err(ControlError::UnusablePath {
            reason: format!("its length is {length} m"),
        });
    }
    let start = path.pose_at(0.0);
    if !start.is_finite() {
        return Err(ControlError::UnusablePath {
            reason: format!("its start pose is {start:?}"),
        });
    }
    if !world_from_robot.is_finite() {
        return Err(ControlError::UnusablePath {
            reason: format!("the robot pose {world_from_robot:?} is not finite"),
        });
    }
    let distance_m = start.position().distance(world_from_robot.position());
    if distance_m > tolerance.max_distance_m {
        return Err(ControlError::StartTooFar {
            robot_x: world_from_robot.x,
            robot_y: world_from_robot.y,
            start_x: start.x,
            start_y: start.y,
            distance_m,
            max_distance_m: tolerance.max_distance_m,
        });
    }
    let heading_error_rad = angle_diff(world_from_robot.theta, start.theta);
    if heading_error_rad.abs() > tolerance.max_heading_error_rad {
        return Err(ControlError::StartHeadingOff {
            heading_error_rad,
            max_heading_error_rad: tolerance.max_heading_error_rad,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::piecewise::PiecewisePath;

    #[test]
    fn start_check_names_the_distance_and_heading() {
        let path = PiecewisePath::line(Pose2::new(1.0, 1.0, 0.0), 5.0).unwrap();
        let tol = StartTolerance::default();
        assert!(check_start(&path, Pose2::new(1.2, 0.9, 0.1), &tol).is_ok());
        let err = check_start(&path, Pose2::new(3.0, 1.0, 0.0), &tol).unwrap_err();
        assert!(
            matches!(err, ControlError::StartTooFar { distance_m, .. } if (distance_m - 2.0).abs() < 1e-12)
        );
        assert!(
            err.to_string().contains("2.000 m from the path's start"),
            "{err}"
        );
        let err = check_start(&path, Pose2::new(1.0, 1.0, 1.0), &tol).unwrap_err();
        assert!(matches!(err, ControlError::StartHeadingOff { .. }), "{err}");
    }
}
