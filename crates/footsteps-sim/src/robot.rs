//! The robot: a unicycle whose commanded twist is clamped to speed limits and slewed by
//! acceleration limits, integrated exactly over each physics step, with a footprint for
//! collision tests against walls, obstacles and people.

use crate::geometry::{Circle, Segment};
use footsteps_core::{Point2, Pose2, Twist, unicycle_step_exact};
use serde::{Deserialize, Serialize};

/// The robot's outline on the floor, in ⟨R⟩.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Footprint {
    /// A disc centred on the robot origin.
    Circle {
        /// Radius (m).
        radius_m: f64,
    },
    /// A rectangle centred on the robot origin, `length_m` along x.
    Rectangle {
        /// Extent along the robot's x axis (m).
        length_m: f64,
        /// Extent along the robot's y axis (m).
        width_m: f64,
    },
}

impl Footprint {
    /// Radius of the smallest disc around the origin that contains the footprint (m).
    pub fn bounding_radius(&self) -> f64 {
        match *self {
            Footprint::Circle { radius_m } => radius_m,
            Footprint::Rectangle { length_m, width_m } => 0.5 * length_m.hypot(width_m),
        }
    }

    /// The footprint grown by `margin_m` on every side.
    pub fn inflated(&self, margin_m: f64) -> Footprint {
        match *self {
            Footprint::Circle { radius_m } => Footprint::Circle {
                radius_m: radius_m + margin_m,
            },
            Footprint::Rectangle { length_m, width_m } => Footprint::Rectangle {
                length_m: length_m + 2.0 * margin_m,
                width_m: width_m + 2.0 * margin_m,
            },
        }
    }

    /// Whether the footprint at `world_from_robot` overlaps a segment.
    pub fn hits_segment(&self, world_from_robot: Pose2, segment: &Segment) -> bool {
        match *self {
            Footprint::Circle { radius_m } => {
                segment.distance_to_point(world_from_robot.position()) < radius_m
            }
            Footprint::Rectangle { length_m, width_m } => {
                let robot_from_world = world_from_robot.inverse();
                let a = robot_from_world * segment.a;
                let b = robot_from_world * segment.b;
                let (hx, hy) = (0.5 * length_m, 0.5 * width_m);
                let inside = |p: Point2| p.x.abs() < hx && p.y.abs() < hy;
                if inside(a) || inside(b) {
                    return true;
                }
                let corners = [
                    Point2::new(hx, hy),
                    Point2::new(-hx, hy),
                    Point2::new(-hx, -hy),
                    Point2::new(hx, -hy),
                ];
                let local = Segment::new(a, b);
                (0..4).any(|i| local.intersects(&Segment::new(corners[i], corners[(i + 1) % 4])))
            }
        }
    }

    /// Whether the footprint at `world_from_robot` overlaps a circle.
    pub fn hits_circle(&self, world_from_robot: Pose2, circle: &Circle) -> bool {
        match *self {
            Footprint::Circle { radius_m } => {
                world_from_robot.position().distance(circle.centre) < radius_m + circle.radius_m
            }
            Footprint::Rectangle { length_m, width_m } => {
                let c = world_from_robot.inverse() * circle.centre;
                let nearest = Point2::new(
                    c.x.clamp(-0.5 * length_m, 0.5 * length_m),
                    c.y.clamp(-0.5 * width_m, 0.5 * width_m),
                );
                nearest.distance(c) < circle.radius_m
            }
        }
    }

    /// The outline as a closed polygon in ⟨W⟩ (a 16-gon for circles), for plots.
    pub fn outline(&self, world_from_robot: Pose2) -> Vec<Point2> {
        match *self {
            Footprint::Circle { radius_m } => (0..16)
                .map(|k| {
                    world_from_robot
                        * (Point2::from_angle(k as f64 * std::f64::consts::TAU / 16.0) * radius_m)
                })
                .collect(),
            Footprint::Rectangle { length_m, width_m } => {
                let (hx, hy) = (0.5 * length_m, 0.5 * width_m);
                [
                    Point2::new(hx, hy),
                    Point2::new(-hx, hy),
                    Point2::new(-hx, -hy),
                    Point2::new(hx, -hy),
                ]
                .into_iter()
                .map(|p| world_from_robot * p)
                .collect()
            }
        }
    }
}

/// Limits and shape of the simulated robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotParams {
    /// Forward speed limit (m/s). Default 1.5 (the paper's robot is walking-pace).
    pub max_speed_m_s: f64,
    /// Reverse speed limit (m/s, positive). Default 0.3.
    pub max_reverse_m_s: f64,
    /// Turn-rate limit (rad/s). Default 2.0.
    pub max_turn_rate_rad_s: f64,
    /// Linear acceleration limit (m/s²). Default 1.0.
    pub max_accel_m_s2: f64,
    /// Angular acceleration limit (rad/s²). Default 4.0.
    pub max_turn_accel_rad_s2: f64,
    /// Outline. Default a disc of 0.3 m radius.
    pub footprint: Footprint,
    /// When true (default), a motion that would push the footprint into a wall or an
    /// obstacle is refused and the robot stops, like a bumper; people never block it.
    pub stop_on_collision: bool,
}

impl Default for RobotParams {
    fn default() -> Self {
        Self {
            max_speed_m_s: 1.5,
            max_reverse_m_s: 0.3,
            max_turn_rate_rad_s: 2.0,
            max_accel_m_s2: 1.0,
            max_turn_accel_rad_s2: 4.0,
            footprint: Footprint::Circle { radius_m: 0.3 },
            stop_on_collision: true,
        }
    }
}

/// The robot's dynamic state.
#[derive(Debug, Clone)]
pub(crate) struct Robot {
    pub(crate) params: RobotParams,
    pub(crate) pose: Pose2,
    pub(crate) twist: Twist,
}

impl Robot {
    pub(crate) fn new(params: RobotParams, pose: Pose2) -> Self {
        Self {
            params,
            pose,
            twist: Twist::ZERO,
        }
    }

    /// The twist actually realised over the next `dt` for a `command`: clamped to the
    /// speed limits, then slewed toward it within the acceleration limits. A non-finite
    /// command counts as a stop.
    pub(crate) fn realised_twist(&self, command: Twist, dt: f64) -> Twist {
        let p = &self.params;
        let command = if command.is_finite() {
            command
        } else {
            Twist::ZERO
        };
        let v = command.v.clamp(-p.max_reverse_m_s, p.max_speed_m_s);
        let w = command
            .omega
            .clamp(-p.max_turn_rate_rad_s, p.max_turn_rate_rad_s);
        let dv = (v - self.twist.v).clamp(-p.max_accel_m_s2 * dt, p.max_accel_m_s2 * dt);
        let dw = (w - self.twist.omega)
            .clamp(-p.max_turn_accel_rad_s2 * dt, p.max_turn_accel_rad_s2 * dt);
        Twist::new(self.twist.v + dv, self.twist.omega + dw)
    }

    /// The pose after moving with `twist` for `dt` (not applied).
    pub(crate) fn predicted_pose(&self, twist: Twist, dt: f64) -> Pose2 {
        unicycle_step_exact(self.pose, twist, dt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_are_clamped_and_slewed() {
        let robot = Robot::new(RobotParams::default(), Pose2::IDENTITY);
        let t = robot.realised_twist(Twist::new(5.0, -9.0), 0.01);
        assert!(
            (t.v - 0.01).abs() < 1e-12 && (t.omega + 0.04).abs() < 1e-12,
            "{t:?}"
        );
        assert_eq!(
            robot.realised_twist(Twist::new(f64::NAN, 1.0), 0.01),
            Twist::ZERO
        );
    }

    #[test]
    fn footprints_touch_walls_and_people() {
        let wall = Segment::new(Point2::new(1.0, -1.0), Point2::new(1.0, 1.0));
        let disc = Footprint::Circle { radius_m: 0.3 };
        assert!(!disc.hits_segment(Pose2::new(0.6, 0.0, 0.0), &wall));
        assert!(disc.hits_segment(Pose2::new(0.75, 0.0, 0.0), &wall));
        let rect = Footprint::Rectangle {
            length_m: 0.8,
            width_m: 0.4,
        };
        assert!(rect.hits_segment(Pose2::new(0.65, 0.0, 0.0), &wall));
        assert!(!rect.hits_segment(Pose2::new(0.65, 0.0, std::f64::consts::FRAC_PI_2), &wall));
        let person = Circle::new(Point2::new(0.0, 0.7), 0.225);
        assert!(!rect.hits_circle(Pose2::IDENTITY, &person));
        assert!(rect.hits_circle(Pose2::new(0.0, 0.3, 0.0), &person));
    }
}

#[cfg(test)]
mod properties {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { rng_seed: proptest::test_runner::RngSeed::Fixed(20261217), ..ProptestConfig::default() })]
        /// Whatever is commanded (even NaN or huge values), the realised twist stays within
        /// the speed limits and changes by at most the acceleration limits per step.
        #[test]
        fn realised_twists_respect_every_limit(
            commands in proptest::collection::vec((-10.0f64..10.0, -10.0f64..10.0, 0u8..20), 1..200),
        ) {
            let p = RobotParams::default();
            let dt = 0.01;
            let mut robot = Robot::new(p.clone(), Pose2::IDENTITY);
            for (v, w, k) in commands {
                let command = if k == 0 { Twist::new(f64::NAN, w) } else { Twist::new(v, w) };
                let t = robot.realised_twist(command, dt);
                prop_assert!(t.v <= p.max_speed_m_s + 1e-12 && t.v >= -p.max_reverse_m_s - 1e-12);
                prop_assert!(t.omega.abs() <= p.max_turn_rate_rad_s + 1e-12);
                prop_assert!((t.v - robot.twist.v).abs() <= p.max_accel_m_s2 * dt + 1e-12);
                prop_assert!((t.omega - robot.twist.omega).abs() <= p.max_turn_accel_rad_s2 * dt + 1e-12);
                robot.pose = robot.predicted_pose(t, dt);
                robot.twist = t;
                prop_assert!(robot.pose.is_finite());
            }
        }
    }
}
