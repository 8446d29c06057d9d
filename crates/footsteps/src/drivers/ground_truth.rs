//! A driver that cheats: it knows the leader's true walking path and follows it by pure
//! pursuit, keeping a constant arc-length distance behind the leader and stopping when the
//! leader stops. It is the upper bound a real pipeline can aim for, and the stand-in that
//! makes `footsteps sim` useful before the pipeline exists.
//!
//! A LIDAR safety stop keeps it honest about obstacles it cannot know of: any return in a
//! corridor of the robot's width ahead makes it stop.

use footsteps_core::{LaserScan, Point2, Pose2, Twist};
use footsteps_sim::GroundTruth;

/// Parameters of the ground-truth driver.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundTruthDriverParams {
    /// Arc length to keep behind the leader along its path (m). Default 1.5.
    pub follow_distance_m: f64,
    /// Pure-pursuit look-ahead along the path (m). Default 0.6; larger is smoother but
    /// cuts corners.
    pub lookahead_m: f64,
    /// Speed limit (m/s). Default 1.5.
    pub max_speed_m_s: f64,
    /// Gain from distance error to speed (1/s). Default 1.0.
    pub distance_gain: f64,
    /// Leader path points closer than this to the previous one are not recorded (m).
    /// Default 0.05.
    pub record_spacing_m: f64,
    /// Length of the LIDAR safety corridor in front of the robot's centre (m). Default 0.9.
    pub safety_length_m: f64,
    /// Half-width of the safety corridor (m). Default 0.35.
    pub safety_half_width_m: f64,
    /// `robot_from_lidar`, to place scan points in the robot frame.
    pub robot_from_lidar: Pose2,
}

impl Default for GroundTruthDriverParams {
    fn default() -> Self {
        Self {
            follow_distance_m: 1.5,
            lookahead_m: 0.6,
            max_speed_m_s: 1.5,
            distance_gain: 1.0,
            record_spacing_m: 0.05,
            safety_length_m: 0.9,
            safety_half_width_m: 0.35,
            robot_from_lidar: Pose2::IDENTITY,
        }
    }
}

/// The cheating follower.
#[derive(Debug, Clone)]
pub struct GroundTruthDriver {
    params: GroundTruthDriverParams,
    /// The leader's path so far, starting at the robot's initial position.
    path: Vec<Point2>,
    /// Arc length at each path point (m).
    arc: Vec<f64>,
    /// Index of the path segment the robot was last closest to.
    progress: usize,
    /// Whether the last scan showed something in the safety corridor.
    blocked: bool,
}

impl GroundTruthDriver {
    /// A driver with the given parameters; the path starts at the first truth seen.
    pub fn new(params: GroundTruthDriverParams) -> Self {
        Self {
            params,
            path: Vec::new(),
            arc: Vec::new(),
            progress: 0,
            blocked: false,
        }
    }

    /// The leader path recorded so far.
    pub fn path(&self) -> &[Point2] {
        &self.path
    }

    /// Whether the safety stop is active.
    pub fn blocked(&self) -> bool {
        self.blocked
    }

    fn record(&mut self, p: Point2) {
        match self.path.last() {
            Some(&last) if last.distance(p) < self.params.record_spacing_m => {}
            Some(&last) => {
                let s = self.arc.last().copied().unwrap_or(0.0) + last.distance(p);
                self.path.push(p);
                self.arc.push(s);
            }
            None => {
                self.path.push(p);
                self.arc.push(0.0);
            }
        }
    }

    /// Updates the safety stop from a scan.
    pub fn observe_scan(&mut self, scan: &LaserScan) {
        let p = &self.params;
        self.blocked = scan.valid_points().any(|(_, q)| {
            let r = p.robot_from_lidar * q;
            r.x > 0.0 && r.x < p.safety_length_m && r.y.abs() < p.safety_half_width_m
        });
    }

    /// The closest point of the path to `q` near the current progress: (arc length, index).
    fn project(&mut self, q: Point2) -> f64 {
        if self.path.len() < 2 {
            return 0.0;
        }
        let mut best = (f64::INFINITY, self.arc[0], self.progress);
        // Search a window ahead of the last progress so that a path crossing itself does not
        // make the robot jump.
        let end = self.path.len() - 1;
        let lo = self.progress.saturating_sub(5);
        for i in lo..end {
            let (a, b) = (self.path[i], self.path[i + 1]);
            let e = b - a;
            let len2 = e.norm_squared();
            let t = if len2 > 0.0 {
                ((q - a).dot(e) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let d = (a + e * t).distance(q);
            if d < best.0 {
                best = (d, self.arc[i] + t * (self.arc[i + 1] - self.arc[i]), i);
            }
            if self.arc[i] > self.arc[self.progress] + 5.0 {
                break;
            }
        }
        self.progress = best.2;
        best.1
    }

    /// The path point at arc length `s` (clamped to the path).
    fn point_at(&self, s: f64) -> Point2 {
        let Some(&last) = self.path.last() else {
            return Point2::ORIGIN;
        };
        let i = self.arc.partition_point(|&a| a <= s);
        if i == 0 {
            return self.path[0];
        }
        if i >= self.path.len() {
            return last;
        }
        let (s0, s1) = (self.arc[i - 1], self.arc[i]);
        let t = if s1 > s0 { (s - s0) / (s1 - s0) } else { 0.0 };
        self.path[i - 1] + (self.path[i] - self.path[i - 1]) * t
    }

    /// The command for the current truth.
    pub fn command(&mut self, truth: &GroundTruth) -> Twist {
        if self.path.is_empty() {
            self.record(truth.robot.position());
        }
        self.record(truth.leader.pose.position());
        let p = self.params.clone();
        let s_robot = self.project(truth.robot.position());
        let s_leader = self.arc.last().copied().unwrap_or(0.0);
        let gap = s_leader - s_robot;
        if self.blocked || gap <= p.follow_distance_m {
            return Twist::ZERO;
        }
        let v = (truth.leader.speed_m_s + p.distance_gain * (gap - p.follow_distance_m))
            .clamp(0.0, p.max_speed_m_s);
        let target = self.point_at((s_robot + p.lookahead_m).min(s_leader));
        let local = truth.robot.inverse() * target;
        let l2 = local.norm_squared();
        if l2 < 1e-6 {
            return Twist::ZERO;
        }
        // Pure pursuit: the arc through the target has curvature 2y/L².
        let curvature = 2.0 * local.y / l2;
        // Turn on the spot when the target is behind (e.g. right after the bootstrap).
        if local.x < 0.0 {
            return Twist::new(0.0, 1.5f64.copysign(local.y));
        }
        Twist::new(v, v * curvature)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use footsteps_sim::{Scenario, SimMap, Simulator, polyline_segments};

    #[test]
    fn the_driver_follows_a_leader_around_a_corner_within_a_few_centimetres() {
        let walls = polyline_segments(
            &[
                Point2::new(-2.0, -2.0),
                Point2::new(14.0, -2.0),
                Point2::new(14.0, 12.0),
                Point2::new(-2.0, 12.0),
            ],
            true,
        );
        let map = SimMap::from_segments("box", walls);
        let route = vec![
            Point2::new(8.0, 0.0),
            Point2::new(10.0, 2.0),
            Point2::new(10.0, 9.0),
        ];
        let mut scenario = Scenario::simple(map, route, 30.0);
        scenario.sensors.camera.enabled = false;
        let mut sim = Simulator::new(&scenario, 1).unwrap();
        let params = GroundTruthDriverParams {
            robot_from_lidar: sim.mounts().robot_from_lidar,
            ..Default::default()
        };
        let mut driver = GroundTruthDriver::new(params);
        let mut truth = sim.truth();
        let mut worst: f64 = 0.0;
        while !sim.is_finished() {
            let out = sim.step(driver.command(&truth));
            assert!(
                out.events
                    .iter()
                    .all(|e| !matches!(e, footsteps_sim::SimEvent::Collision { .. })),
                "{:?}",
                out.events
            );
            truth = out.truth;
            if truth.stamp.as_secs_f64() > 8.0 {
                let d = driver
                    .path()
                    .iter()
                    .map(|p| p.distance(truth.robot.position()))
                    .fold(f64::INFINITY, f64::min);
                worst = worst.max(d);
            }
        }
        assert!(worst < 0.15, "worst distance to the footsteps {worst}");
        let gap = truth
            .leader
            .pose
            .position()
            .distance(truth.robot.position());
        assert!((1.2..=1.8).contains(&gap), "{gap}");
    }
}
