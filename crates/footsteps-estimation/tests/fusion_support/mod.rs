//! Shared by the simulation tests of fusion and localisation: scenario loading, a
//! footsteps follower that drives the simulated robot, and the leader's camera point.
//!
//! The follower steers on the leader's *true* trail, not on the estimate under test, so
//! that a tracking failure shows up as an error of the estimate instead of changing the
//! robot's path (the control stack is tested in its own crate).

#![allow(dead_code)]

use footsteps_core::{Message, Point2, Pose2, Twist};
use footsteps_estimation::camera::{CameraParams, CameraProjector};
use footsteps_sim::{CameraTruth, ObservationSource, Scenario, Simulator, StepOutput};
use std::path::PathBuf;

/// A scenario of the repository's `scenarios/` folder.
pub fn scenario(name: &str) -> Scenario {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(format!("{name}.toml"));
    Scenario::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Pure pursuit along the leader's past positions, keeping a gap along the trail.
pub struct TrailFollower {
    trail: Vec<Point2>,
    progress: usize,
    /// Gap to keep to the leader along the trail (m).
    pub gap_m: f64,
    /// Pure-pursuit look-ahead (m).
    pub lookahead_m: f64,
    /// Top speed (m/s).
    pub max_speed_m_s: f64,
}

impl Default for TrailFollower {
    fn default() -> Self {
        Self {
            trail: Vec::new(),
            progress: 0,
            gap_m: 1.4,
            lookahead_m: 0.7,
            max_speed_m_s: 1.4,
        }
    }
}

impl TrailFollower {
    /// The command for the robot at `robot` (⟨W⟩) with the leader at `leader` (⟨W⟩).
    pub fn command(&mut self, robot: Pose2, leader: Point2) -> Twist {
        if self.trail.last().is_none_or(|p| p.distance(leader) > 0.05) {
            self.trail.push(leader);
        }
        let here = robot.position();
        while self.progress + 1 < self.trail.len()
            && self.trail[self.progress + 1].distance(here)
                <= self.trail[self.progress].distance(here) + 0.02
        {
            self.progress += 1;
        }
        let ahead = &self.trail[self.progress..];
        let remaining: f64 = ahead.windows(2).map(|w| w[0].distance(w[1])).sum::<f64>()
            + here.distance(self.trail[self.progress]);
        let target = ahead
            .iter()
            .copied()
            .find(|p| p.distance(here) >= self.lookahead_m)
            .unwrap_or(leader);
        let v = ((remaining - self.gap_m) * 1.2).clamp(0.0, self.max_speed_m_s);
        let local = robot.inverse() * target;
        let alpha = local.angle();
        let omega = if v < 0.05 {
            0.0
        } else {
            (2.0 * v * alpha.sin() / local.norm().max(0.3)).clamp(-1.5, 1.5)
        };
        Twist::new(if alpha.abs() > 1.2 { 0.0 } else { v }, omega)
    }
}

/// The leader's camera point in ⟨L⟩ for each leader observation of a step: what a perfect
/// vision identifier would hand to fusion (box + depth projected by `crate::camera`).
pub fn leader_camera_points(
    projector: &CameraProjector,
    out: &StepOutput,
) -> Vec<(footsteps_core::Timestamp, Point2)> {
    let mut points = Vec::new();
    let frames = out.messages.iter().filter_map(|m| match m {
        Message::People(p) => Some(p),
        _ => None,
    });
    for (frame, truth) in frames.zip(out.camera_truth.iter()) {
        let CameraTruth { labels, .. } = truth;
        for (obs, label) in frame.observations.iter().zip(labels) {
            if let ObservationSource::Person(id) = label.source
                && id.is_leader()
                && let Ok(p) = projector.project_observation(obs)
            {
                points.push((frame.stamp, p.position_in_lidar()));
            }
        }
    }
    points
}

/// A camera projector with the simulator's intrinsics and extrinsic.
pub fn projector(sim: &Simulator) -> CameraProjector {
    CameraProjector::new(
        sim.intrinsics(),
        sim.mounts().lidar_from_camera,
        CameraParams::default(),
    )
    .unwrap()
}
