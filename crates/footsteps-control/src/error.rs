use footsteps_core::Pose2;
use thiserror::Error;

/// Errors of footsteps-control: bad analytic paths, bad parameters and start checks.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ControlError {
    /// A path needs at least one piece.
    #[error("a piecewise path needs at least one piece")]
    EmptyPath,
    /// The start pose of a path is not finite.
    #[error("path start pose {start:?} is not finite")]
    InvalidPathStart {
        /// The offending pose.
        start: Pose2,
    },
    /// A piece of a piecewise path has a non-finite curvature or a non-positive length.
    #[error(
        "piece {index}: curvature {curvature} 1/m and length {length} m (need finite, length > 0)"
    )]
    InvalidPiece {
        /// Index of the piece.
        index: usize,
        /// Its curvature (1/m).
        curvature: f64,
        /// Its length (m).
        length: f64,
    },
    /// A parameter is outside its documented domain.
    #[error("parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// The parameter's name, as `struct.field`.
        field: &'static str,
        /// The offending value.
        value: f64,
        /// What the value must satisfy.
        reason: &'static str,
    },
    /// The stored path is empty or cannot be evaluated, so it cannot be repeated.
    #[error("the stored path cannot be driven: {reason}")]
    UnusablePath {
        /// Why.
        reason: String,
    },
    /// The robot is too far from the start of the path it should repeat.
    #[error(
        "the robot at ({robot_x:.3}, {robot_y:.3}) m is {distance_m:.3} m from the path's start at \
         ({start_x:.3}, {start_y:.3}) m (at most {max_distance_m} m allowed): drive it to the start first"
    )]
    StartTooFar {
        /// Robot x in the world (m).
        robot_x: f64,
        /// Robot y in the world (m).
        robot_y: f64,
        /// Path start x in the world (m).
        start_x: f64,
        /// Path start y in the world (m).
        start_y: f64,
        /// Distance between them (m).
        distance_m: f64,
        /// The allowed distance (m).
        max_distance_m: f64,
    },
    /// The robot's heading differs too much from the path's start heading.
    #[error(
        "the robot's heading differs by {heading_error_rad:.3} rad from the path's start heading \
         (at most {max_heading_error_rad} rad allowed): turn it to face along the path"
    )]
    StartHeadingOff {
        /// Heading difference (rad).
        heading_error_rad: f64,
        /// The allowed difference (rad).
        max_heading_error_rad: f64,
    },
}
