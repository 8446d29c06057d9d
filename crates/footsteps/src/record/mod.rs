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
//!
//! A recording survives the run being stopped: [`RunRecorder::interrupt_finisher`] is
//! the work a SIGINT/SIGTERM handler runs to close the file (summary and index), and a
//! file cut short by a kill is still read up to its last complete chunk. Before
//! recording, [`check_output`] refuses an existing file (unless forced) and always the
//! run's own input.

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
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use thiserror::Error;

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
    /// `None` once an interrupt handler has finished the file.
    shared: Arc<Mutex<Option<Recorder>>>,
    error: Option<McapLogError>,
    cadence: Cadence,
}

/// What decides when the path and the state are written again.
#[derive(Debug, Default)]
struct Cadence {
    last_path: Option<(Timestamp, usize)>,
    last_state: Option<(Timestamp, FollowerState)>,
}

/// Why a recording's output was refused.
#[derive(Debug, Error)]
pub enum OutputError {
    /// The output is one of the run's inputs.
    #[error("{path} is this run's input: a recording never overwrites its input")]
    IsInput {
        /// The output asked for.
        path: PathBuf,
    },
    /// The output exists and overwriting was not asked for.
    #[error("{path} exists: pass --force to overwrite it")]
    Exists {
        /// The output asked for.
        path: PathBuf,
    },
}

/// Whether `a` and `b` name the same file (both must exist).
fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
    }
    matches!(
        (std::fs::canonicalize(a), std::fs::canonicalize(b)),
        (Ok(x), Ok(y)) if x == y
    )
}

/// Checks a recording's output before it is created: never one of `inputs` (whatever
/// the name it is given by: a link, `./`, another case), and not an existing file
/// unless `force`.
pub fn check_output(path: &Path, force: bool, inputs: &[&Path]) -> Result<(), OutputError> {
    if !path.exists() {
        return Ok(());
    }
    if inputs.iter().any(|input| same_file(path, input)) {
        return Err(OutputError::IsInput {
            path: path.to_owned(),
        });
    }
    if !force {
        return Err(OutputError::Exists {
            path: path.to_owned(),
        });
    }
    Ok(())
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
                format!("control {} -> {} ({})", from.name(), to.name(), e.reason)
            }
            EventKind::AlarmOn => format!("alarm on ({})", e.reason),
            EventKind::AlarmOff => format!("alarm off ({})", e.reason),
            EventKind::InputRejected => format!("input rejected ({})", e.reason),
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
            shared: Arc::new(Mutex::new(Some(Recorder::create(path, config)?))),
            error: None,
            cadence: Cadence::default(),
        })
    }

    /// The work that closes the file when the process is interrupted: it takes the
    /// recorder (later writes of the run are skipped), writes the summary and index, and
    /// says so on stderr. Hand it to the SIGINT/SIGTERM handler.
    pub fn interrupt_finisher(&self) -> impl FnOnce() + Send + 'static {
        let shared = Arc::clone(&self.shared);
        move || {
            let taken = match shared.lock() {
                Ok(mut g) => g.take(),
                Err(poisoned) => poisoned.into_inner().take(),
            };
            if let Some(recorder) = taken {
                let path = recorder.file().to_owned();
                match recorder.finish() {
                    Ok(summary) => eprintln!(
                        "footsteps: interrupted; recording {} closed with {} messages",
                        path.display(),
                        summary.messages
                    ),
                    Err(e) => {
                        eprintln!("footsteps: interrupted; closing the recording failed: {e}")
                    }
                }
            }
        }
    }

    /// Runs one write unless an earlier one failed or the file was closed; keeps the
    /// first error.
    fn run(&mut self, write: impl FnOnce(&mut Recorder, &mut Cadence) -> Result<(), McapLogError>) {
        if self.error.is_some() {
            return;
        }
        let mut guard = match self.shared.lock() {
            Ok(g) => g,
            Err(poisoned) => poisoned.into_inner(),
        };
        let Some(recorder) = guard.as_mut() else {
            return;
        };
        let result = write(recorder, &mut self.cadence);
        drop(guard);
        if let Err(e) = result {
            self.error = Some(e);
        }
    }

    /// A sensor message the pipeline was fed (scan, odometry, camera frame or boxes).
    pub fn message(&mut self, message: &Message) {
        self.run(|r, _| r.message(message));
    }

    /// The true robot and leader poses (simulation), in the fixed frame.
    pub fn truth(&mut self, stamp: Timestamp, robot: Pose2, leader: Pose2) {
        self.run(|r, _| {
            r.ground_truth_robot(stamp, robot)
                .and_then(|()| r.ground_truth_leader(stamp, leader))
        });
    }

    /// The true pose of another person (simulation: pedestrian `id`), in the fixed frame.
    pub fn person_truth(&mut self, id: u64, stamp: Timestamp, pose: Pose2) {
        self.run(|r, _| r.ground_truth_person(id, stamp, pose));
    }

    /// What the follower answered to `message`: command, leader, robot pose and path
    /// (after scans), state and events.
    pub fn follower(&mut self, message: &Message, follower: &Follower, output: &FollowerOutput) {
        self.run(|r, c| write_follower(r, c, message, follower, output));
    }

    /// A leader estimate from the world filter (position, heading from the velocity,
    /// position covariance), for runs without a [`Follower`].
    pub fn leader(&mut self, leader: &LeaderEstimate) {
        self.run(|r, _| write_leader(r, leader));
    }

    /// The robot's pose estimate in the fixed frame, for runs without a [`Follower`].
    pub fn robot_pose(&mut self, stamp: Timestamp, fixed_from_robot: Pose2) {
        self.run(|r, _| r.robot_pose(stamp, fixed_from_robot));
    }

    /// A free-text event.
    pub fn event(&mut self, stamp: Timestamp, text: &str) {
        self.run(|r, _| r.event(stamp, text));
    }

    /// A wheel command.
    pub fn command(&mut self, stamp: Timestamp, twist: Twist) {
        self.run(|r, _| r.command(stamp, twist));
    }

    /// Finishes the file; the first write error of the run, if any, comes out here. A file
    /// an interrupt handler already closed reports no messages.
    pub fn finish(self) -> Result<RecordingSummary, McapLogError> {
        let taken = match self.shared.lock() {
            Ok(mut g) => g.take(),
            Err(poisoned) => poisoned.into_inner().take(),
        };
        if let Some(e) = self.error {
            return Err(e);
        }
        match taken {
            Some(recorder) => recorder.finish(),
            None => Ok(RecordingSummary {
                messages: 0,
                images: 0,
            }),
        }
    }
}

fn write_follower(
    recorder: &mut Recorder,
    cadence: &mut Cadence,
    message: &Message,
    follower: &Follower,
    output: &FollowerOutput,
) -> Result<(), McapLogError> {
    let stamp = message.stamp();
    if let Some(twist) = output.command {
        recorder.command(stamp, twist)?;
    }
    if let Some(leader) = &output.leader {
        write_leader(recorder, leader)?;
    }
    if let Message::Scan(_) = message {
        recorder.robot_pose(stamp, follower.world_from_robot())?;
        if let Some(update) = follower.last_update().filter(|u| u.stamp == stamp) {
            recorder.tracked_people(stamp, &update.people)?;
        }
        write_path(recorder, cadence, stamp, follower)?;
    }
    for event in &output.events {
        let t = event_stamp(event);
        recorder.event(t, &event_text(event))?;
        if let FollowerEvent::Control(e) = event {
            match e.kind {
                EventKind::AlarmOn => recorder.alarm(t, true)?,
                EventKind::AlarmOff => recorder.alarm(t, false)?,
                _ => {}
            }
        }
    }
    let due = match cadence.last_state {
        None => true,
        Some((t, s)) => s != output.state || stamp.secs_since(t) >= STATE_PERIOD_S,
    };
    if due {
        recorder.state(stamp, output.state.name())?;
        cadence.last_state = Some((stamp, output.state));
    }
    Ok(())
}

fn write_leader(recorder: &mut Recorder, leader: &LeaderEstimate) -> Result<(), McapLogError> {
    let c = &leader.covariance;
    let covariance = [[c[(0, 0)], c[(0, 1)]], [c[(1, 0)], c[(1, 1)]]];
    // The heading of a standing leader is undefined; atan2(0, 0) = 0 then.
    let heading = leader.velocity.y.atan2(leader.velocity.x);
    let heading = if heading.is_finite() { heading } else { 0.0 };
    recorder.leader(leader.stamp, leader.position, heading, &covariance)
}

/// Writes the path when it has grown, at most every [`PATH_PERIOD_S`].
fn write_path(
    recorder: &mut Recorder,
    cadence: &mut Cadence,
    stamp: Timestamp,
    follower: &Follower,
) -> Result<(), McapLogError> {
    let waypoints = follower.waypoints().len();
    let due = match cadence.last_path {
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
    cadence.last_path = Some((stamp, waypoints));
    recorder.path(stamp, &points)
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
