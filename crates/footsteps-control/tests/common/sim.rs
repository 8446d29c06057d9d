//! The supervisor in the loop of the simulator, with a perfect leader path: a G2 clothoid
//! spline (footsteps-path) through the leader's true walking poses, resampled every
//! `WAYPOINT_SPACING_M` metres, and the robot's true pose.

use footsteps_control::{
    ControlInput, DriveMode, Event, MotionState, Supervisor, SupervisorParams,
};
use footsteps_core::{Message, Point2, Pose2, Timestamp, Twist};
use footsteps_path::{ClothoidPath, SplineEnds, SplineParams, fit_spline};
use footsteps_sim::{Scenario, SimEvent, Simulator};
use std::path::PathBuf;

/// Spacing of the waypoints taken from the leader's true trajectory (m).
pub const WAYPOINT_SPACING_M: f64 = 0.2;
/// Control runs every this many physics ticks (2 × 10 ms: 50 Hz).
pub const TICKS_PER_CONTROL: usize = 2;

/// A scenario file of the repository (`scenarios/NAME`, or `testdata/control/NAME` for
/// names starting with `control/`).
pub fn scenario(name: &str) -> Scenario {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let path = match name.strip_prefix("control/") {
        Some(rest) => root.join("testdata/control").join(rest),
        None => root.join("scenarios").join(name),
    };
    let mut scenario = Scenario::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    // The controller needs neither the camera nor the crops: skip their cost.
    scenario.sensors.camera.enabled = false;
    scenario
}

/// Builds the leader's path from its true poses as they come.
pub struct TruePath {
    waypoints: Vec<Point2>,
    pub path: Option<ClothoidPath>,
}

impl TruePath {
    pub fn new() -> Self {
        Self {
            waypoints: Vec::new(),
            path: None,
        }
    }

    /// Adds the leader's pose; refits the spline when a waypoint is added.
    pub fn push(&mut self, leader: Pose2) {
        match self.waypoints.last() {
            None => self.waypoints.push(leader.position()),
            Some(last) if last.distance(leader.position()) >= WAYPOINT_SPACING_M => {
                self.waypoints.push(leader.position());
                // The start heading is the first chord's: the leader may face the robot while
                // it stands for the bootstrap.
                let ends = SplineEnds::Clamped {
                    theta_start: None,
                    theta_end: Some(leader.theta),
                };
                let fit = fit_spline(&self.waypoints, ends, &SplineParams::default())
                    .expect("spline fit");
                self.path = Some(fit.path);
            }
            Some(_) => {}
        }
    }
}

/// What a run in the simulator gives.
pub struct SimRun {
    /// The robot's true pose at every control step.
    pub robot: Vec<(Timestamp, Pose2)>,
    /// Commands, one per control step.
    pub twists: Vec<Twist>,
    /// The supervisor's state and alarm at every control step.
    pub states: Vec<(Timestamp, MotionState, bool)>,
    /// The supervisor's events.
    pub events: Vec<Event>,
    /// Collisions reported by the simulator.
    pub collisions: Vec<SimEvent>,
    /// The leader's true walking poses (every physics tick).
    pub leader: Vec<Pose2>,
    /// The path the robot was given at the end of the run.
    pub final_path: Option<ClothoidPath>,
    /// The distance along the path from the robot to the path's end at every step.
    pub gaps: Vec<(Timestamp, f64)>,
}

/// Runs `scenario` following the leader's true path with `params`; `hook` may edit the
/// input of each step (e.g. to inject an estimator fault).
pub fn follow(
    scenario: &Scenario,
    params: SupervisorParams,
    mut hook: impl FnMut(f64, &mut ControlInput<'_, ClothoidPath>),
) -> SimRun {
    let mut sim = Simulator::new(scenario, scenario.seed).expect("simulator");
    let robot_from_lidar = sim.mounts().robot_from_lidar;
    let mut sup = Supervisor::new(params, DriveMode::Follow).expect("parameters");
    let mut true_path = TruePath::new();
    let mut command = Twist::ZERO;
    let mut scan: Option<Vec<Point2>> = None;
    let mut run = SimRun {
        robot: Vec::new(),
        twists: Vec::new(),
        states: Vec::new(),
        events: Vec::new(),
        collisions: Vec::new(),
        leader: Vec::new(),
        final_path: None,
        gaps: Vec::new(),
    };
    let mut tick = 0usize;
    while !sim.is_finished() {
        let out = sim.step(command);
        tick += 1;
        for message in &out.messages {
            if let Message::Scan(s) = message {
                scan = Some(
                    s.valid_points()
                        .map(|(_, p)| robot_from_lidar * p)
                        .collect(),
                );
            }
        }
        run.collisions.extend(
            out.events
                .iter()
                .filter(|e| matches!(e, SimEvent::Collision { .. }))
                .cloned(),
        );
        run.leader.push(out.truth.leader.pose);
        true_path.push(out.truth.leader.pose);
        if tick % TICKS_PER_CONTROL != 0 {
            continue;
        }
        let t = out.stamp.as_secs_f64();
        let new_scan = scan.take();
        let mut input = ControlInput::new(out.stamp, out.truth.robot, true_path.path.as_ref());
        input.scan_in_robot = new_scan.as_deref();
        hook(t, &mut input);
        let (twist, events) = sup.step(&input);
        command = twist;
        run.events.extend(events);
        run.twists.push(twist);
        run.robot.push((out.stamp, out.truth.robot));
        run.states.push((out.stamp, sup.state(), sup.alarm()));
        if let (Some(path), Some(f)) = (true_path.path.as_ref(), sup.report().frenet) {
            run.gaps.push((out.stamp, path.length() - f.s));
        }
    }
    run.final_path = true_path.path;
    run
}

/// RMS and max distance from the robot's positions to the leader's true walking curve,
/// over the robot poses that lie along it (past its start).
pub fn deviation_from_footsteps(leader: &[Pose2], robot: &[(Timestamp, Pose2)]) -> (f64, f64) {
    // The leader's curve without its standing still (1 cm spacing).
    let mut curve: Vec<Point2> = Vec::new();
    for p in leader {
        if curve
            .last()
            .is_none_or(|q| q.distance(p.position()) >= 0.01)
        {
            curve.push(p.position());
        }
    }
    let start = curve[0];
    let heading = leader[0].heading();
    let (mut sum2, mut max, mut n) = (0.0, 0.0_f64, 0usize);
    let mut j = 0usize;
    for &(_, pose) in robot {
        let p = pose.position();
        // Only once the robot has reached the leader's start.
        if (p - start).dot(heading) < 0.0 && j == 0 {
            continue;
        }
        let lo = j.saturating_sub(50);
        let hi = (j + 300).min(curve.len() - 1);
        let mut best = (f64::INFINITY, j);
        for k in lo..hi {
            let (a, b) = (curve[k], curve[k + 1]);
            let ab = b - a;
            let t = ((p - a).dot(ab) / ab.norm_squared()).clamp(0.0, 1.0);
            let d = (a + ab * t).distance(p);
            if d < best.0 {
                best = (d, k);
            }
        }
        j = best.1;
        sum2 += best.0 * best.0;
        max = max.max(best.0);
        n += 1;
    }
    ((sum2 / n.max(1) as f64).sqrt(), max)
}

/// Drives `path` in the simulator from the robot's start without a leader (repeat mode).
pub fn repeat(scenario: &Scenario, params: SupervisorParams, path: &ClothoidPath) -> SimRun {
    let mut sim = Simulator::new(scenario, scenario.seed).expect("simulator");
    let robot_from_lidar = sim.mounts().robot_from_lidar;
    let mut sup = Supervisor::new(params, DriveMode::Repeat).expect("parameters");
    let mut command = Twist::ZERO;
    let mut scan: Option<Vec<Point2>> = None;
    let mut run = SimRun {
        robot: Vec::new(),
        twists: Vec::new(),
        states: Vec::new(),
        events: Vec::new(),
        collisions: Vec::new(),
        leader: Vec::new(),
        final_path: None,
        gaps: Vec::new(),
    };
    let mut tick = 0usize;
    while !sim.is_finished() {
        let out = sim.step(command);
        tick += 1;
        for message in &out.messages {
            if let Message::Scan(s) = message {
                scan = Some(
                    s.valid_points()
                        .map(|(_, p)| robot_from_lidar * p)
                        .collect(),
                );
            }
        }
        run.collisions.extend(
            out.events
                .iter()
                .filter(|e| matches!(e, SimEvent::Collision { .. }))
                .cloned(),
        );
        if tick % TICKS_PER_CONTROL != 0 {
            continue;
        }
        let new_scan = scan.take();
        let mut input = ControlInput::new(out.stamp, out.truth.robot, Some(path));
        input.scan_in_robot = new_scan.as_deref();
        let (twist, events) = sup.step(&input);
        command = twist;
        run.events.extend(events);
        run.twists.push(twist);
        run.robot.push((out.stamp, out.truth.robot));
        run.states.push((out.stamp, sup.state(), sup.alarm()));
        if sup.state() == MotionState::Arrived {
            break;
        }
    }
    run
}
