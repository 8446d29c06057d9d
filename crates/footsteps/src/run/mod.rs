//! Runs the full pipeline in the simulator's loop and scores it against the ground truth.
//!
//! The simulator stands in for the robot, its sensors and the paper's OptiTrack: every
//! sensor message goes into the [`Follower`], whose wheel command drives the simulated
//! robot at the next physics step. The report compares what the robot did with what the
//! leader did (the following error is the distance from the robot to the leader's true
//! footsteps) and counts what the safety layer raised.

mod cpu_clock;
mod progress;
mod score;
mod vision_score;
mod vision_stack;

pub use score::{
    CollisionRecord, ExpectedCheck, IdentityScore, ROBOT_MOVING_M_S, RunReport, TimingStats,
    WRONG_TARGET_M,
};
pub use vision_score::{
    DETECTION_MATCH_IOU, DepthBand, LEADER_BOX_MATCH_IOU, RECALL_MAX_DEPTH_M, RECALL_MIN_VISIBLE,
    VisionScore,
};
pub use vision_stack::{VisionStackError, build_identifier, build_identifier_on};

use crate::follower::{
    Follower, FollowerError, FollowerEvent, FollowerOutput, FollowerParams, FollowerState,
    Recognition, SensorMounting,
};
use crate::report::error_stats::ErrorStats;
use footsteps_control::{EventKind, MotionState};
use footsteps_core::{Message, Point2, Twist};
use footsteps_estimation::fusion::FusionState;
use footsteps_sim::{
    CollisionTarget, PersonId, Scenario, SimError, SimEvent, Simulator, StepOutput,
};
use footsteps_vision::identify::LeaderIdentifier;
use std::collections::BTreeMap;
use thiserror::Error;

/// Why a run could not be carried out (a bad message is not one: it is counted and skipped).
#[derive(Debug, Error)]
pub enum RunError {
    /// The scenario could not be simulated.
    #[error("simulator: {0}")]
    Sim(#[from] SimError),
    /// The follower could not be built.
    #[error("follower: {0}")]
    Follower(#[from] FollowerError),
}

/// Options of a pipeline run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// The run's seed.
    pub seed: u64,
    /// Pipeline parameters; the sensor mounting is taken from the simulator.
    pub params: FollowerParams,
    /// Localise against the scenario's map (else dead-reckon from odometry).
    pub use_map: bool,
    /// Cell size of the occupancy grid rasterised from the map (m).
    pub map_resolution_m: f64,
    /// Record traces for figures (costs memory on long runs).
    pub keep_traces: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            seed: 0,
            params: FollowerParams::default(),
            use_map: true,
            map_resolution_m: 0.05,
            keep_traces: true,
        }
    }
}

/// Time series of a run, for figures.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Traces {
    /// The robot's true positions.
    pub robot: Vec<Point2>,
    /// The leader's true positions.
    pub leader: Vec<Point2>,
    /// Pedestrians' true positions, by id ([`person_name`] gives the scenario's name).
    pub pedestrians: BTreeMap<PersonId, Vec<Point2>>,
    /// The leader measurements the fusion accepted, in ⟨W⟩ (the paper's stars).
    pub leader_measured: Vec<Point2>,
    /// The filtered leader positions.
    pub leader_filtered: Vec<Point2>,
    /// The reconstructed path at the end, sampled every 5 cm.
    pub path: Vec<Point2>,
    /// (time s, following error m) once the robot moves.
    pub error_over_time: Vec<(f64, f64)>,
    /// What the pipeline did when, in the order the follower reported it: the report's stops, alarms and
    /// faults, and the fusion losing and re-acquiring the leader.
    pub events: Vec<RunEvent>,
}

/// A kind of [`RunEvent`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum RunEventKind {
    /// The supervisor stopped for an obstacle or a person (an entry into `Blocked`).
    Stop,
    /// The alarm switched on.
    Alarm,
    /// The pipeline entered its fault state.
    Fault,
    /// The fusion dropped the leader's track.
    LeaderLost,
    /// The fusion tracks the leader again after losing them.
    LeaderReacquired,
}

impl RunEventKind {
    /// Every kind, in legend order.
    pub const ALL: [RunEventKind; 5] = [
        RunEventKind::Stop,
        RunEventKind::Alarm,
        RunEventKind::Fault,
        RunEventKind::LeaderLost,
        RunEventKind::LeaderReacquired,
    ];

    /// What people call it, as figures label it.
    pub fn name(self) -> &'static str {
        match self {
            RunEventKind::Stop => "stop",
            RunEventKind::Alarm => "alarm",
            RunEventKind::Fault => "fault",
            RunEventKind::LeaderLost => "leader lost",
            RunEventKind::LeaderReacquired => "leader re-acquired",
        }
    }
}

/// Something the pipeline did at a moment of the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunEvent {
    /// When (simulated time, s).
    pub t_s: f64,
    /// What.
    pub kind: RunEventKind,
}

/// Turns the follower's events into the [`RunEvent`]s figures mark, with the same tests
/// as the report's counts. Remembers whether the leader is lost, so that only a track
/// that follows a loss counts as a re-acquisition (not the first one at the bootstrap).
#[derive(Debug, Default)]
struct EventMarks {
    leader_lost: bool,
}

impl EventMarks {
    fn mark(&mut self, event: &FollowerEvent) -> Option<RunEvent> {
        let kind = if entered(event, MotionState::Blocked) {
            RunEventKind::Stop
        } else if alarm_on(event) {
            RunEventKind::Alarm
        } else if pipeline_entered(event, FollowerState::Fault) {
            RunEventKind::Fault
        } else if let FollowerEvent::Fusion { to, .. } = event {
            if *to == FusionState::Lost && !self.leader_lost {
                self.leader_lost = true;
                RunEventKind::LeaderLost
            } else if to.is_tracking() && self.leader_lost {
                self.leader_lost = false;
                RunEventKind::LeaderReacquired
            } else {
                return None;
            }
        } else {
            return None;
        };
        Some(RunEvent {
            t_s: event_stamp(event).as_secs_f64(),
            kind,
        })
    }
}

/// When a follower event happened.
fn event_stamp(event: &FollowerEvent) -> footsteps_core::Timestamp {
    match event {
        FollowerEvent::State { stamp, .. } | FollowerEvent::Fusion { stamp, .. } => *stamp,
        FollowerEvent::Control(e) => e.stamp,
    }
}

/// A finished run: the report and the traces.
#[derive(Debug, Clone)]
pub struct PipelineRun {
    /// Scores.
    pub report: RunReport,
    /// Time series (empty unless `keep_traces`).
    pub traces: Traces,
}

/// Watches a pipeline run as it goes (e.g. to record it): called for every simulator
/// step and for every message the follower handled. Every method defaults to nothing.
pub trait PipelineObserver {
    /// The follower handled `message` and answered `output`.
    fn follower(&mut self, _message: &Message, _follower: &Follower, _output: &FollowerOutput) {}
    /// A simulator step finished (its messages were all handed to the follower).
    fn step(&mut self, _step: &StepOutput) {}
}

/// The observer that watches nothing.
impl PipelineObserver for () {}

/// Runs `scenario` with the full pipeline in the loop. `identifier` is the CNN
/// recogniser (`None`: geometric recognition); `progress` is called with the fraction done.
pub fn run_pipeline(
    scenario: &Scenario,
    options: &RunOptions,
    identifier: Option<LeaderIdentifier>,
    progress: impl FnMut(f64),
) -> Result<PipelineRun, RunError> {
    run_pipeline_observed(scenario, options, identifier, progress, &mut ())
}

/// [`run_pipeline`] with an observer that sees every step and every follower answer.
pub fn run_pipeline_observed(
    scenario: &Scenario,
    options: &RunOptions,
    identifier: Option<LeaderIdentifier>,
    mut progress: impl FnMut(f64),
    observer: &mut dyn PipelineObserver,
) -> Result<PipelineRun, RunError> {
    let wall = std::time::Instant::now();
    let mut sim = Simulator::new(scenario, options.seed)?;
    let mut params = options.params.clone();
    let mounts = *sim.mounts();
    params.mounting = SensorMounting {
        robot_from_lidar: mounts.robot_from_lidar,
        lidar_from_camera: mounts.lidar_from_camera,
        body_centre_above_lidar_m: params.mounting.body_centre_above_lidar_m,
    };
    if identifier.is_none() {
        params.recognition = Recognition::Geometric;
    }
    let start = sim.truth();
    let grid = if options.use_map {
        Some(sim.map().to_occupancy_grid(options.map_resolution_m, 1.0)?)
    } else {
        None
    };
    let mut follower = Follower::new(params, start.robot, grid.as_ref(), identifier)?;

    let mut score = score::Scorer::new(start.robot.position(), sim.expected_events().to_vec());
    let mut vision = vision_score::VisionScorer::default();
    let mut rendered = false;
    score.set_footprint_radius(scenario.robot.params.footprint.bounding_radius());
    let mut traces = Traces::default();
    let mut marks = EventMarks::default();
    let mut command = Twist::ZERO;
    let duration = sim.duration_s().max(1e-9);
    let mut last_progress = 0.0;
    while !sim.is_finished() {
        let out = sim.step(command);
        for event in &out.events {
            if let SimEvent::Collision {
                stamp,
                target,
                robot_speed_m_s,
                closing_speed_m_s,
                ..
            } = event
            {
                score.collision(
                    *stamp,
                    target_name(target, scenario),
                    *robot_speed_m_s,
                    *closing_speed_m_s,
                );
            }
        }
        let mut camera_truth = out.camera_truth.iter();
        for message in &out.messages {
            let truth = match message {
                Message::People(_) | Message::Camera(_) => camera_truth.next(),
                _ => None,
            };
            let started = std::time::Instant::now();
            let cpu_started = cpu_clock::thread_cpu_s();
            let result = follower.handle(message);
            let cpu_s = cpu_clock::thread_cpu_s()
                .zip(cpu_started)
                .map(|(b, a)| b - a);
            let wall_s = started.elapsed().as_secs_f64();
            score.timing(message, wall_s, cpu_s);
            if let (Message::Camera(_), Some(truth), Some(counts)) =
                (message, truth, follower.identifier_counts())
            {
                rendered = true;
                vision.frame(
                    follower.last_vision().filter(|_| result.is_ok()),
                    counts,
                    truth,
                    wall_s * 1e3,
                    cpu_s.map(|s| s * 1e3),
                );
            }
            match result {
                Ok(output) => {
                    observer.follower(message, &follower, &output);
                    if let Some(twist) = output.command {
                        command = twist;
                    }
                    for event in &output.events {
                        score.event(event);
                        if options.keep_traces
                            && let Some(mark) = marks.mark(event)
                        {
                            traces.events.push(mark);
                        }
                        if let FollowerEvent::Control(e) = event {
                            match e.kind {
                                EventKind::AlarmOn => sim.set_alarm(true),
                                EventKind::AlarmOff => sim.set_alarm(false),
                                _ => {}
                            }
                        }
                    }
                    if let (Message::Scan(_), Some(update)) = (message, follower.last_update()) {
                        if let Some(estimate) = &update.estimate {
                            // While the fusion has lost the leader the world filter only
                            // predicts, through wherever its motion model leads: nobody is
                            // taken for the leader then, so there is no identity to score.
                            if update.fusion.state.is_tracking() {
                                score.identity(estimate.position, &out.truth);
                            }
                            if options.keep_traces {
                                traces.leader_filtered.push(estimate.position);
                            }
                        }
                        if options.keep_traces
                            && let Some(m) = update.measurement_in_world
                        {
                            traces.leader_measured.push(m);
                        }
                    }
                }
                Err(error) => score.skipped(message, &error),
            }
        }
        observer.step(&out);
        let t = out.stamp.as_secs_f64();
        let robot = out.truth.robot.position();
        score.step(
            t,
            robot,
            out.truth.leader.pose.position(),
            out.truth.robot_twist,
            &out.truth,
            sim.map(),
        );
        if options.keep_traces {
            traces.robot.push(robot);
            traces.leader.push(out.truth.leader.pose.position());
            for p in &out.truth.pedestrians {
                traces
                    .pedestrians
                    .entry(p.id)
                    .or_default()
                    .push(p.pose.position());
            }
        }
        let fraction = (t / duration).min(1.0);
        if fraction - last_progress >= 0.01 {
            progress(fraction);
            last_progress = fraction;
        }
    }
    progress(1.0);
    // The leader's true footsteps, extended back to where the robot started: the robot
    // first drives up to the spot where the leader stood at the bootstrap.
    let mut footsteps = vec![start.robot.position()];
    footsteps.extend(sim.leader_trajectory().iter().map(|p| p.pose.position()));
    score.progress(&footsteps, options.params.control.speed.follow_distance_m);
    let errors = score.following_errors(
        &footsteps,
        options.keep_traces.then_some(&mut traces.error_over_time),
    );
    if options.keep_traces
        && let Some(path) = follower.path()
    {
        traces.path = path
            .sample(0.05)
            .map(|s| s.into_iter().map(|p| Point2::new(p.x, p.y)).collect())
            .unwrap_or_default();
    }
    let stats = follower.tracker().fusion_stats();
    let fusion_seconds = [
        FusionState::Confirming,
        FusionState::Fused,
        FusionState::LidarOnly,
        FusionState::CameraOnly,
        FusionState::Coasting,
        FusionState::Lost,
    ]
    .into_iter()
    .map(|s| (s.name().to_string(), stats.seconds_in(s)))
    .collect();
    let walked_m = footsteps[1..]
        .windows(2)
        .map(|w| w[0].distance(w[1]))
        .sum::<f64>();
    let mut report = score.finish(
        scenario.name.clone(),
        options.seed,
        sim.time().as_secs_f64(),
        wall.elapsed().as_secs_f64(),
        ErrorStats::from_errors(&errors),
        fusion_seconds,
        follower.path().map_or(0.0, |p| p.length()),
        walked_m,
    );
    report.vision = rendered.then(|| vision.finish());
    Ok(PipelineRun { report, traces })
}

/// A person's name as the scenario gives it (`leader` for the leader).
pub fn person_name(id: PersonId, scenario: &Scenario) -> String {
    if id.is_leader() {
        return scenario.leader.name.clone();
    }
    scenario
        .pedestrians
        .get(id.0 as usize - 1)
        .map_or_else(|| format!("person {}", id.0), |p| p.name.clone())
}

/// What the robot ran into, as people call it: `wall`, the obstacle's or the person's
/// scenario name.
pub fn target_name(target: &CollisionTarget, scenario: &Scenario) -> String {
    match target {
        CollisionTarget::Wall => "wall".into(),
        CollisionTarget::Obstacle(name) => name.clone(),
        CollisionTarget::Person(id) => person_name(*id, scenario),
    }
}

/// Whether an event is the supervisor entering `state`.
fn entered(event: &FollowerEvent, state: MotionState) -> bool {
    matches!(event, FollowerEvent::Control(e) if matches!(e.kind, EventKind::State { to, .. } if to == state))
}

/// Whether an event is the alarm switching on.
fn alarm_on(event: &FollowerEvent) -> bool {
    matches!(event, FollowerEvent::Control(e) if e.kind == EventKind::AlarmOn)
}

/// Whether an event is the pipeline entering `state`.
fn pipeline_entered(event: &FollowerEvent, state: FollowerState) -> bool {
    matches!(event, FollowerEvent::State { to, .. } if *to == state)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use footsteps_core::Timestamp;

    fn fusion(t_s: f64, from: FusionState, to: FusionState) -> FollowerEvent {
        FollowerEvent::Fusion {
            stamp: Timestamp::from_secs_f64(t_s),
            from,
            to,
        }
    }

    #[test]
    fn only_a_track_after_a_loss_is_a_reacquisition() {
        use FusionState::{Coasting, Confirming, Fused, LidarOnly, Lost};
        let mut marks = EventMarks::default();
        let events = [
            fusion(5.0, Confirming, Fused),
            fusion(9.0, Fused, Coasting),
            fusion(10.0, Coasting, Lost),
            fusion(11.0, Lost, Confirming),
            fusion(12.5, Confirming, LidarOnly),
            fusion(13.0, LidarOnly, Fused),
        ];
        let marked: Vec<(f64, RunEventKind)> = events
            .iter()
            .filter_map(|e| marks.mark(e))
            .map(|m| (m.t_s, m.kind))
            .collect();
        assert_eq!(
            marked,
            [
                (10.0, RunEventKind::LeaderLost),
                (12.5, RunEventKind::LeaderReacquired)
            ]
        );
    }

    #[test]
    fn the_traces_mark_the_reports_stops_alarms_and_faults() {
        let scenario = Scenario::load(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../scenarios/d_obstacle.toml"),
        )
        .unwrap();
        let options = RunOptions {
            seed: 1,
            ..RunOptions::default()
        };
        let run = run_pipeline(&scenario, &options, None, |_| {}).unwrap();
        let count = |kind| run.traces.events.iter().filter(|e| e.kind == kind).count();
        let r = &run.report;
        assert!(r.stops > 0, "{r:#?}");
        assert_eq!(count(RunEventKind::Stop), r.stops);
        assert_eq!(count(RunEventKind::Alarm), r.alarms);
        assert_eq!(count(RunEventKind::Fault), r.faults);
        let door = r
            .expected
            .iter()
            .find(|e| e.kind == "obstacle_blocks_path")
            .unwrap();
        assert!(
            run.traces
                .events
                .iter()
                .any(|e| e.kind == RunEventKind::Stop
                    && e.t_s >= door.from_s - 1.0
                    && e.t_s <= door.to_s + 1.0)
        );
        assert!(
            run.traces
                .events
                .iter()
                .all(|e| (0.0..=r.simulated_s).contains(&e.t_s))
        );
        // The closed door hides the leader until it opens: lost, then found again.
        let losses: Vec<RunEventKind> = run
            .traces
            .events
            .iter()
            .map(|e| e.kind)
            .filter(|k| matches!(k, RunEventKind::LeaderLost | RunEventKind::LeaderReacquired))
            .collect();
        assert!(!losses.is_empty(), "{:?}", run.traces.events);
        for pair in losses.chunks(2) {
            assert_eq!(
                pair,
                [RunEventKind::LeaderLost, RunEventKind::LeaderReacquired],
                "{:?}",
                run.traces.events
            );
        }
    }
}
