//! Recording a run into an MCAP file with ROS 2 schemas (`--record FILE.mcap` on `sim`,
//! `demo` and `replay`), viewable as is in Foxglove.
//!
//! [`RunRecorder`] wraps the footsteps-io [`Recorder`] and knows what a footsteps run
//! produces: the sensor messages the pipeline was fed, the [`Follower`]'s answers (wheel
//! command, leader estimate with covariance, reconstructed path, robot pose, state,
//! alarm, events) and, in simulation, the ground truth. It implements
//! [`PipelineObserver`], so `demo` records by handing it to
//! [`crate::run::run_pipeline_observed`].
//!
//! [`source`] is the other direction: a recorded bag (ROS 1 or MCAP) as replay inputs.
//!
//! A write error does not stop the run it records: the first error is kept, later writes
//! are skipped, and [`RunRecorder::finish`] returns it.

pub mod source;

use crate::follower::{Follower, FollowerEvent, FollowerOutput, FollowerState};
use crate::run::PipelineObserver;
use footsteps_control::EventKind;
use footsteps_core::{Message, Point2, Pose2, Timestamp, Twist};
use footsteps_estimation::filter::LeaderEstimate;
use footsteps_io::mcap_log::{
    McapLogError, Recorder, RecorderConfig, RecorderFrames, RecordingSummary,
};
use footsteps_sim::{SensorMounts, StepOutput};
use std::path::Path;

/// How often the reconstructed path is written at most (s of run time): it changes at
/// the scan rate, but each message holds the whole path.
pub const PATH_PERIOD_S: f64 = 0.5;
/// How often the state is repeated when it does not change (s), so that a viewer that
/// starts in the middle of a recording still shows it.
pub const STATE_PERIOD_S: f64 = 1.0;
/// Spacing of the poses of the recorded path (m).
pub const PATH_SPACING_M: f64 = 0.05;

/// Records the data, outputs and truth of one run; see the module docs.
#[derive(Debug)]
pub struct RunRecorder {
    recorder: Recorder,
    error: Option<McapLogError>,
    last_path: Option<(Timestamp, usize)>,
    last_state: Option<(Timestamp, FollowerState)>,
}

/// The recorder frames of a simulated robot: the fixed frame is the simulator's ⟨W⟩ and
/// the sensor mountings are the simulator's.
pub fn sim_frames(mounts: &SensorMounts) -> RecorderFrames {
    RecorderFrames {
        robot_from_lidar: mounts.robot_from_lidar,
        lidar_from_camera: mounts.lidar_from_camera,
        ..RecorderFrames::default()
    }
}

/// One line of text for an event on the events topic.
pub fn event_text(event: &FollowerEvent) -> String {
    match event {
        FollowerEvent::State { from, to, .. } => {
            format!("state {} -> {}", from.name(), to.name())
        }
        FollowerEvent::Fusion { from, to, .. } => {
            format!("fusion {} -> {}", from.name(), to.name())
        }
        FollowerEvent::Control(e) => match e.kind {
            EventKind::State { from, to } => {
                format!("control {from:?} -> {to:?} ({:?})", e.reason)
            }
            EventKind::AlarmOn => format!("alarm on ({:?})", e.reason),
            EventKind::AlarmOff => format!("alarm off ({:?})", e.reason),
            EventKind::InputRejected => format!("input rejected ({:?})", e.reason),
        },
    }
}

/// The stamp of an event.
fn event_stamp(event: &FollowerEvent) -> Timestamp {
    match event {
        FollowerEvent::State { stamp, .. } | FollowerEvent::Fusion { stamp, .. } => *stamp,
        FollowerEvent::Control(e) => e.stamp,
    }
}

impl RunRecorder {
    /// Creates the file.
    pub fn create(path: impl AsRef<Path>, config: RecorderConfig) -> Result<Self, McapLogError> {
        Ok(Self {
            recorder: Recorder::create(path, config)?,
            error: None,
            last_path: None,
            last_state: None,
        })
    }

    /// Keeps the first error; later writes are skipped.
    fn keep(&mut self, result: Result<(), McapLogError>) {
        if let Err(e) = result
            && self.error.is_none()
        {
            self.error = Some(e);
        }
    }

    /// Whether writing still goes on (no error so far).
    fn ok(&self) -> bool {
        self.error.is_none()
    }

    /// A sensor message the pipeline was fed (scan, odometry, camera frame or boxes).
    pub fn message(&mut self, message: &Message) {
        if self.ok() {
            let r = self.recorder.message(message);
            self.keep(r);
        }
    }

    /// The true robot and leader poses (simulation), in the fixed frame.
    pub fn truth(&mut self, stamp: Timestamp, robot: Pose2, leader: Pose2) {
        if self.ok() {
            let r = self
                .recorder
                .ground_truth_robot(stamp, robot)
                .and_then(|()| self.recorder.ground_truth_leader(stamp, leader));
            self.keep(r);
        }
    }

    /// The true pose of another person (simulation: pedestrian `id`), in the fixed frame.
    pub fn person_truth(&mut self, id: u64, stamp: Timestamp, pose: Pose2) {
        if self.ok() {
            let r = self.recorder.ground_truth_person(id, stamp, pose);
            self.keep(r);
        }
    }

    /// What the follower answered to `message`: command, leader, robot pose and path
    /// (after scans), state and events.
    pub fn follower(&mut self, message: &Message, follower: &Follower, output: &FollowerOutput) {
        if !self.ok() {
            return;
        }
        let stamp = message.stamp();
        let r = self.write_follower(stamp, message, follower, output);
        self.keep(r);
    }

    fn write_follower(
        &mut self,
        stamp: Timestamp,
        message: &Message,
        follower: &Follower,
        output: &FollowerOutput,
    ) -> Result<(), McapLogError> {
        if let Some(twist) = output.command {
            self.recorder.command(stamp, twist)?;
        }
        if let Some(leader) = &output.leader {
            self.write_leader(leader)?;
        }
        if let Message::Scan(_) = message {
            self.recorder
                .robot_pose(stamp, follower.world_from_robot())?;
            self.path(stamp, follower)?;
        }
        for event in &output.events {
            let t = event_stamp(event);
            self.recorder.event(t, &event_text(event))?;
            if let FollowerEvent::Control(e) = event {
                match e.kind {
                    EventKind::AlarmOn => self.recorder.alarm(t, true)?,
                    EventKind::AlarmOff => self.recorder.alarm(t, false)?,
                    _ => {}
                }
            }
        }
        let due = match self.last_state {
            None => true,
            Some((t, s)) => s != output.state || stamp.secs_since(t) >= STATE_PERIOD_S,
        };
        if due {
            self.recorder.state(stamp, output.state.name())?;
            self.last_state = Some((stamp, output.state));
        }
        Ok(())
    }

    fn write_leader(&mut self, leader: &LeaderEstimate) -> Result<(), McapLogError> {
        let c = &leader.covariance;
        let covariance = [[c[(0, 0)], c[(0, 1)]], [c[(1, 0)], c[(1, 1)]]];
        // The heading of a standing leader is undefined; atan2(0, 0) = 0 then.
        let heading = leader.velocity.y.atan2(leader.velocity.x);
        let heading = if heading.is_finite() { heading } else { 0.0 };
        self.recorder
            .leader(leader.stamp, leader.position, heading, &covariance)
    }

    /// A leader estimate from the world filter (position, heading from the velocity,
    /// position covariance), for runs without a [`Follower`].
    pub fn leader(&mut self, leader: &LeaderEstimate) {
        if self.ok() {
            let r = self.write_leader(leader);
            self.keep(r);
        }
    }

    /// The robot's pose estimate in the fixed frame, for runs without a [`Follower`].
    pub fn robot_pose(&mut self, stamp: Timestamp, fixed_from_robot: Pose2) {
        if self.ok() {
            let r = self.recorder.robot_pose(stamp, fixed_from_robot);
            self.keep(r);
        }
    }

    /// A free-text event.
    pub fn event(&mut self, stamp: Timestamp, text: &str) {
        if self.ok() {
            let r = self.recorder.event(stamp, text);
            self.keep(r);
        }
    }

    /// A wheel command.
    pub fn command(&mut self, stamp: Timestamp, twist: Twist) {
        if self.ok() {
            let r = self.recorder.command(stamp, twist);
            self.keep(r);
        }
    }

    /// Writes the path when it has grown, at most every [`PATH_PERIOD_S`].
    fn path(&mut self, stamp: Timestamp, follower: &Follower) -> Result<(), McapLogError> {
        let waypoints = follower.waypoints().len();
        let due = match self.last_path {
            None => true,
            Some((t, n)) => n != waypoints && stamp.secs_since(t) >= PATH_PERIOD_S,
        };
        let Some(path) = follower.path().filter(|_| due) else {
            return Ok(());
        };
        let Ok(samples) = path.sample(PATH_SPACING_M) else {
            // A path that cannot be sampled is not written; the next one will be.
            return Ok(());
        };
        let points: Vec<Point2> = samples.into_iter().map(|p| Point2::new(p.x, p.y)).collect();
        self.last_path = Some((stamp, waypoints));
        self.recorder.path(stamp, &points)
    }

    /// Finishes the file; the first write error of the run, if any, comes out here.
    pub fn finish(self) -> Result<RecordingSummary, McapLogError> {
        if let Some(e) = self.error {
            return Err(e);
        }
        self.recorder.finish()
    }
}

impl PipelineObserver for RunRecorder {
    fn follower(&mut self, message: &Message, follower: &Follower, output: &FollowerOutput) {
        RunRecorder::follower(self, message, follower, output);
    }

    fn step(&mut self, step: &StepOutput) {
        for m in &step.messages {
            self.message(m);
        }
        self.truth(step.stamp, step.truth.robot, step.truth.leader.pose);
        for p in &step.truth.pedestrians {
            self.person_truth(u64::from(p.id.0), step.stamp, p.pose);
        }
    }
}
