//! Scenarios: everything a run needs (map, robot, leader route, pedestrians, obstacles
//! that come and go, sensors, seed, duration) and what the run is expected to show.
//!
//! [`Scenario::load`] reads a TOML file (format in the crate README), resolves the map and
//! appearance paths relative to it and validates every number; the resulting
//! [`Scenario`] is plain data that tests may also build or tweak in code.

pub(crate) mod file;

pub use file::MAX_DURATION_S;

use crate::appearance::AppearanceBank;
use crate::error::SimError;
use crate::geometry::{Circle, Segment, polyline_segments};
use crate::map::SimMap;
use crate::person::{Behaviour, WalkerParams};
use crate::robot::RobotParams;
use crate::sensors::SensorParams;
use crate::social_force::SocialForceParams;
use footsteps_core::{Point2, Pose2};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// What kind of run a scenario is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScenarioKind {
    /// Follow the leader (the default).
    #[default]
    Follow,
    /// Follow the leader once to record the path, then repeat it without the leader.
    TeachAndRepeat,
}

/// A situation a scenario is built to provoke, with the time window it should happen in,
/// so that tests of the whole system can check the right reaction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ExpectedKind {
    /// A pedestrian walks close to the leader and partly hides it (case a).
    PartialOcclusion,
    /// A pedestrian crosses between the robot and the leader (case b).
    Crossing,
    /// The leader leaves the camera's field of view in a sharp turn (case c).
    LeaderLeavesCameraView,
    /// An obstacle blocks the path: the robot must slow and stop, then go on (case d).
    ObstacleBlocksPath,
    /// The leader stands still for a long time: the robot must wait (case e).
    LeaderStopsLong,
    /// The leader walks away faster than the robot may follow: the alarm must sound (case f).
    LeaderTooFar,
    /// The path is to be recorded and repeated without the leader (case g).
    TeachAndRepeat,
}

impl ExpectedKind {
    /// The kind's name as scenario files write it (`obstacle_blocks_path`).
    pub fn name(self) -> &'static str {
        match self {
            ExpectedKind::PartialOcclusion => "partial_occlusion",
            ExpectedKind::Crossing => "crossing",
            ExpectedKind::LeaderLeavesCameraView => "leader_leaves_camera_view",
            ExpectedKind::ObstacleBlocksPath => "obstacle_blocks_path",
            ExpectedKind::LeaderStopsLong => "leader_stops_long",
            ExpectedKind::LeaderTooFar => "leader_too_far",
            ExpectedKind::TeachAndRepeat => "teach_and_repeat",
        }
    }
}

/// One expected situation of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExpectedEvent {
    /// What should happen.
    pub kind: ExpectedKind,
    /// Start of the window in which it happens (s since the start).
    pub from_s: f64,
    /// End of that window (s).
    pub to_s: f64,
    /// A sentence for humans.
    #[serde(default)]
    pub note: String,
}

/// The robot's start and limits.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotSpec {
    /// Initial `world_from_robot`.
    pub start: Pose2,
    /// Limits and footprint.
    pub params: RobotParams,
}

/// One scripted person (the leader or a pedestrian).
#[derive(Debug, Clone, PartialEq)]
pub struct PersonSpec {
    /// A name for logs and plots.
    pub name: String,
    /// The appearance identity (crop folder prefix, e.g. `p` or `n03`); `None` for no crops.
    pub appearance: Option<String>,
    /// Initial walking pose in ⟨W⟩.
    pub start: Pose2,
    /// The person stands still until this time (s): the leader's bootstrap.
    pub start_time_s: f64,
    /// Whether the person is absent (unseen, not collidable) before `start_time_s`.
    pub hidden_before_start: bool,
    /// Whether the person leaves the world at the end of the route.
    pub vanish_at_end: bool,
    /// How the person moves.
    pub behaviour: Behaviour,
    /// Body and walking dynamics.
    pub params: WalkerParams,
    /// Reaction time (s) of a person who stands still while the robot's alarm sounds
    /// (the paper's leader waits when it calls); `None`: the alarm is ignored. Only the
    /// leader hears it.
    pub alarm_reaction_s: Option<f64>,
    /// Whether the person sees the robot and steps round it (false: someone looking at
    /// their phone, who only stops on bumping into it). Pedestrians only; default true.
    pub avoids_robot: bool,
    /// The group the person walks with, by name: members stay together and do not keep
    /// their distance from each other as from strangers. A pedestrian walking alongside
    /// the leader is always in the leader's group.
    pub group: Option<String>,
}

/// The shape of an obstacle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ObstacleShape {
    /// A closed polygon in ⟨W⟩.
    Polygon(Vec<Point2>),
    /// A round obstacle (a bin, a pole).
    Circle(Circle),
}

/// An obstacle that appears and may disappear again.
#[derive(Debug, Clone, PartialEq)]
pub struct ObstacleSpec {
    /// A name for events and plots.
    pub name: String,
    /// Its shape.
    pub shape: ObstacleShape,
    /// When it appears (s).
    pub appear_s: f64,
    /// When it goes away (s); `None` for never.
    pub vanish_s: Option<f64>,
}

impl ObstacleSpec {
    /// Whether the obstacle is present at `t_s`.
    pub fn active_at(&self, t_s: f64) -> bool {
        t_s >= self.appear_s && self.vanish_s.is_none_or(|v| t_s < v)
    }

    /// The obstacle's outline segments (empty for circles).
    pub fn segments(&self) -> Vec<Segment> {
        match &self.shape {
            ObstacleShape::Polygon(points) => polyline_segments(points, true),
            ObstacleShape::Circle(_) => Vec::new(),
        }
    }
}

/// A fully resolved, validated scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Short name (used for output folders).
    pub name: String,
    /// What the scenario shows.
    pub description: String,
    /// Follow or teach-and-repeat.
    pub kind: ScenarioKind,
    /// The file it came from (`<memory>` when built in code).
    pub source: PathBuf,
    /// Simulated duration (s).
    pub duration_s: f64,
    /// Default seed of the run.
    pub seed: u64,
    /// Physics step (s). Default 0.01.
    pub physics_dt_s: f64,
    /// The static world.
    pub map: SimMap,
    /// The robot.
    pub robot: RobotSpec,
    /// The leader.
    pub leader: PersonSpec,
    /// Everyone else.
    pub pedestrians: Vec<PersonSpec>,
    /// Obstacles that come and go.
    pub obstacles: Vec<ObstacleSpec>,
    /// Sensor mounts and models.
    pub sensors: SensorParams,
    /// How the pedestrians walk round each other, the robot and the walls.
    pub social_force: SocialForceParams,
    /// Real crops per identity (empty: observations carry no crops).
    pub appearance: AppearanceBank,
    /// What the run should provoke, for tests of the whole system.
    pub expected: Vec<ExpectedEvent>,
}

impl Scenario {
    /// Loads and validates a scenario file; map and appearance paths are resolved
    /// relative to the file's folder.
    pub fn load(path: &Path) -> Result<Self, SimError> {
        let text = std::fs::read_to_string(path).map_err(|e| SimError::io(path, e))?;
        Self::from_toml_str(&text, path)
    }

    /// Parses and validates scenario TOML; `path` labels errors and anchors relative paths.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, SimError> {
        file::parse(text, path)
    }

    /// A minimal scenario built in code: the given map, the robot at the origin facing +x,
    /// the leader 1.8 m ahead standing for the 5 s bootstrap and then walking `route` at
    /// 1.1 m/s, default sensors, no pedestrians and no crops.
    pub fn simple(map: SimMap, route: Vec<Point2>, duration_s: f64) -> Self {
        let waypoints = route
            .into_iter()
            .map(|position| crate::person::Waypoint {
                position,
                speed_m_s: 1.1,
                stop_s: 0.0,
            })
            .collect();
        Self {
            name: "simple".into(),
            description: String::new(),
            kind: ScenarioKind::Follow,
            source: PathBuf::from("<memory>"),
            duration_s,
            seed: 0,
            physics_dt_s: 0.01,
            map,
            robot: RobotSpec {
                start: Pose2::IDENTITY,
                params: RobotParams::default(),
            },
            leader: PersonSpec {
                name: "leader".into(),
                appearance: None,
                start: Pose2::new(1.8, 0.0, 0.0),
                start_time_s: 5.0,
                hidden_before_start: false,
                vanish_at_end: false,
                behaviour: Behaviour::Route(waypoints),
                params: WalkerParams::default(),
                alarm_reaction_s: None,
                avoids_robot: true,
                group: None,
            },
            pedestrians: Vec::new(),
            obstacles: Vec::new(),
            sensors: SensorParams::default(),
            social_force: SocialForceParams::default(),
            appearance: AppearanceBank::new(),
            expected: Vec::new(),
        }
    }

    /// Checks the invariants a hand-built scenario must keep (loaded ones already do).
    pub fn validate(&self) -> Result<(), SimError> {
        file::validate(self)
    }
}
