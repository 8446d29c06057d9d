//! The scenario TOML format and its validation. Unknown fields are rejected everywhere;
//! every error names the file, the field path (as written in TOML) and the value.

use super::{
    ExpectedEvent, ObstacleShape, ObstacleSpec, PersonSpec, RobotSpec, Scenario, ScenarioKind,
};
use crate::appearance::AppearanceBank;
use crate::error::{SimError, check_finite, check_non_negative, check_positive, check_probability};
use crate::geometry::{Circle, Segment};
use crate::map::SimMap;
use crate::person::{Behaviour, WalkerParams, Waypoint};
use crate::robot::{Footprint, RobotParams};
use crate::sensors::{CameraParams, LidarParams, OdometryParams, SensorMounts, SensorParams};
use crate::social_force::SocialForceParams;
use footsteps_core::{Isometry3, Point2, Pose2};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A scenario file as written: what [`parse`] reads and the random-world generator writes.
/// Plain values come before tables so that it serialises to TOML as people write it.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ScenarioFile {
    pub(crate) name: String,
    #[serde(default)]
    pub(crate) description: String,
    #[serde(default)]
    pub(crate) kind: ScenarioKind,
    pub(crate) map: String,
    pub(crate) duration_s: f64,
    #[serde(default)]
    pub(crate) seed: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) physics_dt_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) appearance_dir: Option<String>,
    #[serde(default)]
    pub(crate) robot: RobotFile,
    pub(crate) leader: LeaderFile,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(crate) pedestrian: Vec<PedestrianFile>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(crate) obstacle: Vec<ObstacleFile>,
    #[serde(default)]
    pub(crate) sensors: SensorsFile,
    #[serde(default)]
    pub(crate) social_force: SocialForceParams,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(crate) expect: Vec<ExpectedEvent>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RobotFile {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) start: Option<Vec<f64>>,
    #[serde(default)]
    pub(crate) params: RobotParams,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct WaypointFile {
    pub(crate) to: [f64; 2],
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) speed_m_s: Option<f64>,
    #[serde(default)]
    pub(crate) stop_s: f64,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LeaderFile {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) appearance: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) start: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) bootstrap_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) speed_m_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) heeds_alarm: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) alarm_reaction_s: Option<f64>,
    pub(crate) route: Vec<WaypointFile>,
    #[serde(default)]
    pub(crate) walker: WalkerParams,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PedestrianFile {
    pub(crate) name: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) appearance: Option<String>,
    pub(crate) start: Vec<f64>,
    #[serde(default)]
    pub(crate) start_time_s: f64,
    #[serde(default)]
    pub(crate) hidden_before_start: bool,
    #[serde(default)]
    pub(crate) vanish_at_end: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) speed_m_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) alongside_leader: Option<[f64; 2]>,
    #[serde(default = "yes")]
    pub(crate) avoids_robot: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) group: Option<String>,
    #[serde(default)]
    pub(crate) route: Vec<WaypointFile>,
    #[serde(default)]
    pub(crate) walker: WalkerParams,
}

fn yes() -> bool {
    true
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CircleFile {
    pub(crate) centre: [f64; 2],
    pub(crate) radius_m: f64,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ObstacleFile {
    pub(crate) name: String,
    #[serde(default)]
    pub(crate) appear_s: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) vanish_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) polygon: Option<Vec<[f64; 2]>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) circle: Option<CircleFile>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SensorsFile {
    #[serde(default)]
    pub(crate) mounts: MountsFile,
    #[serde(default)]
    pub(crate) lidar: LidarParams,
    #[serde(default)]
    pub(crate) camera: CameraParams,
    #[serde(default)]
    pub(crate) odometry: OdometryParams,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub(crate) struct MountsFile {
    robot_from_lidar: [f64; 3],
    lidar_height_m: f64,
    camera_in_lidar: [f64; 3],
    camera_pitch_down_rad: f64,
}

impl Default for MountsFile {
    fn default() -> Self {
        let m = SensorMounts::default();
        let t = m.lidar_from_camera.translation;
        Self {
            robot_from_lidar: [
                m.robot_from_lidar.x,
                m.robot_from_lidar.y,
                m.robot_from_lidar.theta,
            ],
            lidar_height_m: m.lidar_height_m,
            camera_in_lidar: t,
            camera_pitch_down_rad: 0.0,
        }
    }
}

/// The default leader speed (m/s) when neither the waypoint nor the leader gives one.
const DEFAULT_LEADER_SPEED: f64 = 1.1;
/// How long (s) the leader takes to stop for the robot's alarm, by default: a simple
/// auditory reaction time.
const DEFAULT_ALARM_REACTION_S: f64 = 0.3;
/// The default pedestrian speed (m/s).
const DEFAULT_PEDESTRIAN_SPEED: f64 = 1.2;

fn point(file: &Path, field: &str, p: [f64; 2]) -> Result<Point2, SimError> {
    Ok(Point2::new(
        check_finite(file, &format!("{field}[0]"), p[0])?,
        check_finite(file, &format!("{field}[1]"), p[1])?,
    ))
}

/// A pose from `[x, y]` or `[x, y, theta]`; without theta the person faces `facing`.
fn pose(file: &Path, field: &str, v: &[f64], facing: Option<Point2>) -> Result<Pose2, SimError> {
    if v.len() != 2 && v.len() != 3 {
        return Err(SimError::invalid(
            file,
            field,
            format!("{v:?}"),
            "expected [x, y] or [x, y, theta]",
        ));
    }
    for (i, &x) in v.iter().enumerate() {
        check_finite(file, &format!("{field}[{i}]"), x)?;
    }
    let p = Point2::new(v[0], v[1]);
    let theta = match (v.get(2), facing) {
        (Some(&t), _) => t,
        (None, Some(f)) if f.distance(p) > 1e-9 => (f - p).angle(),
        _ => 0.0,
    };
    Ok(Pose2::new(p.x, p.y, theta))
}

fn route(
    file: &Path,
    field: &str,
    route: &[WaypointFile],
    default_speed: f64,
) -> Result<Vec<Waypoint>, SimError> {
    route
        .iter()
        .enumerate()
        .map(|(i, w)| {
            Ok(Waypoint {
                position: point(file, &format!("{field}[{i}].to"), w.to)?,
                speed_m_s: w.speed_m_s.unwrap_or(default_speed),
                stop_s: w.stop_s,
            })
        })
        .collect()
}

fn resolve(base: &Path, relative: &str) -> PathBuf {
    base.parent().unwrap_or(Path::new(".")).join(relative)
}

/// The map and crops of a scenario, when the caller already has them (the random-world
/// generator) rather than the files the scenario names.
pub(crate) struct Preloaded {
    pub(crate) map: SimMap,
    pub(crate) appearance: AppearanceBank,
}

pub(super) fn parse(text: &str, path: &Path) -> Result<Scenario, SimError> {
    let f: ScenarioFile = toml::from_str(text).map_err(|e| SimError::Parse {
        file: path.into(),
        message: e.to_string(),
    })?;
    build(f, path, None)
}

/// Loads the map and the crops a scenario file names, relative to the file.
fn load_resources(f: &ScenarioFile, path: &Path) -> Result<(SimMap, AppearanceBank), SimError> {
    let map_path = resolve(path, &f.map);
    let map = SimMap::load(&map_path).map_err(|e| match e {
        SimError::Io { source, .. } => SimError::invalid(
            path,
            "map",
            map_path.display(),
            format!("cannot read the map: {source}"),
        ),
        other => other,
    })?;
    let appearance = match &f.appearance_dir {
        Some(dir) => {
            let dir_path = resolve(path, dir);
            AppearanceBank::load_dir(&dir_path).map_err(|e| match e {
                SimError::Io { source, .. } => SimError::invalid(
                    path,
                    "appearance_dir",
                    dir_path.display(),
                    format!("cannot read the crops folder: {source}"),
                ),
                other => other,
            })?
        }
        None => AppearanceBank::new(),
    };
    Ok((map, appearance))
}

/// Builds and validates a scenario from its parsed file; with `preloaded` the map and
/// crops are taken as given instead of loaded from the paths the file names.
pub(crate) fn build(
    f: ScenarioFile,
    path: &Path,
    preloaded: Option<Preloaded>,
) -> Result<Scenario, SimError> {
    let (map, appearance) = match preloaded {
        Some(p) => (p.map, p.appearance),
        None => load_resources(&f, path)?,
    };

    let robot_start = match &f.robot.start {
        Some(v) => pose(path, "robot.start", v, None)?,
        None => Pose2::IDENTITY,
    };
    if f.leader.route.is_empty() {
        return Err(SimError::invalid(
            path,
            "leader.route",
            "[]",
            "the leader needs at least one waypoint",
        ));
    }
    let leader_speed = f.leader.speed_m_s.unwrap_or(DEFAULT_LEADER_SPEED);
    let leader_route = route(path, "leader.route", &f.leader.route, leader_speed)?;
    // By default the leader stands 1.8 m in front of the robot, as in the paper's bootstrap.
    let leader_start = match &f.leader.start {
        Some(v) => pose(path, "leader.start", v, Some(leader_route[0].position))?,
        None => {
            let p = robot_start * Point2::new(1.8, 0.0);
            Pose2::new(p.x, p.y, robot_start.theta)
        }
    };
    // The paper's leader answers the robot's sound signal, so heeding it is the default.
    let alarm_reaction_s = match (f.leader.heeds_alarm, f.leader.alarm_reaction_s) {
        (Some(false), Some(r)) => {
            return Err(SimError::invalid(
                path,
                "leader.alarm_reaction_s",
                r,
                "a leader with heeds_alarm = false has no reaction to the alarm",
            ));
        }
        (Some(false), None) => None,
        (_, r) => Some(r.unwrap_or(DEFAULT_ALARM_REACTION_S)),
    };
    let has_crops = !appearance.is_empty();
    let leader = PersonSpec {
        name: "leader".into(),
        appearance: f
            .leader
            .appearance
            .clone()
            .or_else(|| has_crops.then(|| "p".to_string())),
        start: leader_start,
        start_time_s: f.leader.bootstrap_s.unwrap_or(5.0),
        hidden_before_start: false,
        vanish_at_end: false,
        behaviour: Behaviour::Route(leader_route),
        params: f.leader.walker.clone(),
        alarm_reaction_s,
        avoids_robot: true,
        group: None,
    };
    let mut pedestrians = Vec::new();
    for (i, p) in f.pedestrian.iter().enumerate() {
        let field = format!("pedestrian[{i}]");
        let speed = p.speed_m_s.unwrap_or(DEFAULT_PEDESTRIAN_SPEED);
        let waypoints = route(path, &format!("{field}.route"), &p.route, speed)?;
        let behaviour = match p.alongside_leader {
            Some(offset) => {
                if !p.route.is_empty() {
                    return Err(SimError::invalid(
                        path,
                        format!("{field}.alongside_leader"),
                        format!("{offset:?}"),
                        "give either a route or alongside_leader, not both",
                    ));
                }
                Behaviour::Alongside {
                    offset_in_leader: point(path, &format!("{field}.alongside_leader"), offset)?,
                }
            }
            None => Behaviour::Route(waypoints.clone()),
        };
        let facing = waypoints.first().map(|w| w.position);
        let appearance = p.appearance.clone().or_else(|| {
            let default = format!("n{:02}", i + 1);
            appearance.crops(&default).is_some().then_some(default)
        });
        pedestrians.push(PersonSpec {
            name: p.name.clone(),
            appearance,
            start: pose(path, &format!("{field}.start"), &p.start, facing)?,
            start_time_s: p.start_time_s,
            hidden_before_start: p.hidden_before_start,
            vanish_at_end: p.vanish_at_end,
            behaviour,
            params: p.walker.clone(),
            alarm_reaction_s: None,
            avoids_robot: p.avoids_robot,
            group: p.group.clone(),
        });
    }
    let mut obstacles = Vec::new();
    for (i, o) in f.obstacle.iter().enumerate() {
        let field = format!("obstacle[{i}]");
        let shape = match (&o.polygon, &o.circle) {
            (Some(poly), None) => {
                if poly.len() < 3 {
                    return Err(SimError::invalid(
                        path,
                        format!("{field}.polygon"),
                        format!("{poly:?}"),
                        "needs at least 3 points",
                    ));
                }
                let points = poly
                    .iter()
                    .enumerate()
                    .map(|(j, &p)| point(path, &format!("{field}.polygon[{j}]"), p))
                    .collect::<Result<Vec<_>, _>>()?;
                ObstacleShape::Polygon(points)
            }
            (None, Some(c)) => ObstacleShape::Circle(Circle::new(
                point(path, &format!("{field}.circle.centre"), c.centre)?,
                check_positive(path, &format!("{field}.circle.radius_m"), c.radius_m)?,
            )),
            _ => {
                return Err(SimError::invalid(
                    path,
                    &field,
                    &o.name,
                    "give exactly one of `polygon` or `circle`",
                ));
            }
        };
        obstacles.push(ObstacleSpec {
            name: o.name.clone(),
            shape,
            appear_s: o.appear_s,
            vanish_s: o.vanish_s,
        });
    }
    let m = &f.sensors.mounts;
    for (i, &v) in m
        .robot_from_lidar
        .iter()
        .chain(m.camera_in_lidar.iter())
        .enumerate()
    {
        let field = if i < 3 {
            format!("sensors.mounts.robot_from_lidar[{i}]")
        } else {
            format!("sensors.mounts.camera_in_lidar[{}]", i - 3)
        };
        check_finite(path, &field, v)?;
    }
    check_finite(
        path,
        "sensors.mounts.camera_pitch_down_rad",
        m.camera_pitch_down_rad,
    )?;
    let mounts = SensorMounts {
        robot_from_lidar: Pose2::new(
            m.robot_from_lidar[0],
            m.robot_from_lidar[1],
            m.robot_from_lidar[2],
        ),
        lidar_height_m: m.lidar_height_m,
        lidar_from_camera: Isometry3::forward_camera(m.camera_in_lidar, m.camera_pitch_down_rad),
    };
    let scenario = Scenario {
        name: f.name,
        description: f.description,
        kind: f.kind,
        source: path.to_path_buf(),
        duration_s: f.duration_s,
        seed: f.seed,
        physics_dt_s: f.physics_dt_s.unwrap_or(0.01),
        map,
        robot: RobotSpec {
            start: robot_start,
            params: f.robot.params,
        },
        leader,
        pedestrians,
        obstacles,
        sensors: SensorParams {
            mounts,
            lidar: f.sensors.lidar,
            camera: f.sensors.camera,
            odometry: f.sensors.odometry,
        },
        social_force: f.social_force,
        appearance,
        expected: f.expect,
    };
    validate(&scenario)?;
    Ok(scenario)
}

fn check_rate(file: &Path, field: &str, v: f64) -> Result<(), SimError> {
    if !(v.is_finite() && v > 0.0 && v <= 1000.0) {
        return Err(SimError::invalid(
            file,
            field,
            v,
            "must be a rate in (0, 1000] Hz",
        ));
    }
    Ok(())
}

fn validate_walker(file: &Path, field: &str, w: &WalkerParams) -> Result<(), SimError> {
    for (name, v) in [
        ("max_turn_rate_rad_s", w.max_turn_rate_rad_s),
        ("heading_gain", w.heading_gain),
        ("accel_m_s2", w.accel_m_s2),
        ("decel_m_s2", w.decel_m_s2),
        ("arrive_radius_m", w.arrive_radius_m),
        ("stride_length_m", w.stride_length_m),
        ("leg_spacing_m", w.leg_spacing_m),
        ("leg_radius_m", w.leg_radius_m),
        ("body_radius_m", w.body_radius_m),
        ("height_m", w.height_m),
    ] {
        check_positive(file, &format!("{field}.{name}"), v)?;
    }
    check_non_negative(
        file,
        &format!("{field}.sway_amplitude_m"),
        w.sway_amplitude_m,
    )?;
    check_non_negative(file, &format!("{field}.leg_swing_m"), w.leg_swing_m)?;
    Ok(())
}

/// The least distance (m) between two segments.
fn segment_distance(a: &Segment, b: &Segment) -> f64 {
    if a.intersects(b) {
        return 0.0;
    }
    a.distance_to_point(b.a)
        .min(a.distance_to_point(b.b))
        .min(b.distance_to_point(a.a))
        .min(b.distance_to_point(a.b))
}

/// A route leg must leave room for the walker's body beside every wall: the simulated
/// people do not collide with walls, so a leg drawn through a pillar would be walked
/// through it, and the leader's footsteps would lead the robot into it.
fn check_route_clearance(
    file: &Path,
    field: &str,
    p: &PersonSpec,
    route: &[Waypoint],
    map: &SimMap,
) -> Result<(), SimError> {
    let clearance = p.params.body_radius_m;
    let mut from = p.start.position();
    for (i, w) in route.iter().enumerate() {
        let leg = Segment::new(from, w.position);
        if let Some((wall, gap)) = map
            .segments()
            .iter()
            .map(|wall| (wall, segment_distance(&leg, wall)))
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .filter(|&(_, gap)| gap < clearance)
        {
            return Err(SimError::invalid(
                file,
                format!("{field}.route[{i}].to"),
                format!("[{}, {}]", w.position.x, w.position.y),
                format!(
                    "the leg from ({:.2}, {:.2}) passes {gap:.2} m from the wall \
                     ({:.2}, {:.2})–({:.2}, {:.2}), less than the body radius {clearance} m: \
                     add a waypoint to walk around it",
                    from.x, from.y, wall.a.x, wall.a.y, wall.b.x, wall.b.y
                ),
            ));
        }
        from = w.position;
    }
    Ok(())
}

/// Checks a person; `start_key` is the key the file sets `start_time_s` with (the
/// leader's is `leader.bootstrap_s`: they start walking when the bootstrap ends).
fn validate_person(
    file: &Path,
    field: &str,
    start_key: &str,
    p: &PersonSpec,
    bank: &AppearanceBank,
    map: &SimMap,
) -> Result<(), SimError> {
    check_non_negative(file, start_key, p.start_time_s)?;
    if let Some(reaction_s) = p.alarm_reaction_s {
        check_non_negative(file, &format!("{field}.alarm_reaction_s"), reaction_s)?;
    }
    if !p.start.is_finite() {
        return Err(SimError::invalid(
            file,
            format!("{field}.start"),
            format!("{:?}", p.start),
            "must be finite",
        ));
    }
    if let Behaviour::Route(route) = &p.behaviour {
        for (i, w) in route.iter().enumerate() {
            let wf = format!("{field}.route[{i}]");
            if !w.position.is_finite() {
                return Err(SimError::invalid(
                    file,
                    format!("{wf}.to"),
                    format!("{:?}", w.position),
                    "must be finite",
                ));
            }
            let v = w.speed_m_s;
            if !(v.is_finite() && v > 0.0 && v <= 3.0) {
                return Err(SimError::invalid(
                    file,
                    format!("{wf}.speed_m_s"),
                    v,
                    "must be a walking speed in (0, 3] m/s",
                ));
            }
            check_non_negative(file, &format!("{wf}.stop_s"), w.stop_s)?;
        }
        check_route_clearance(file, field, p, route, map)?;
    }
    if let Behaviour::Alongside { offset_in_leader } = &p.behaviour
        && !offset_in_leader.is_finite()
    {
        return Err(SimError::invalid(
            file,
            format!("{field}.alongside_leader"),
            format!("{offset_in_leader:?}"),
            "must be finite",
        ));
    }
    if let Some(id) = &p.appearance
        && !bank.is_empty()
        && bank.crops(id).is_none()
    {
        let known: Vec<&str> = bank.identities().collect();
        return Err(SimError::invalid(
            file,
            format!("{field}.appearance"),
            id,
            format!("no crops of this identity; known: {}", known.join(", ")),
        ));
    }
    validate_walker(file, &format!("{field}.walker"), &p.params)
}

/// Longest a run may last (s): a day.
pub const MAX_DURATION_S: f64 = 24.0 * 3600.0;
/// Shortest physics tick a scenario may ask for (s): 10 kHz.
pub const MIN_PHYSICS_DT_S: f64 = 1e-4;
/// Most physics steps one run may take (24 h at the 10 ms default is 8.6 million).
pub const MAX_PHYSICS_STEPS: f64 = 1e7;
/// Fastest the simulated robot may be allowed to drive (m/s): faster than anyone jogs
/// beside a person-following robot.
pub const MAX_ROBOT_SPEED_M_S: f64 = 5.0;

/// A scenario's name names its output folder (`out/<name>/`): one plain path component.
fn check_scenario_name(file: &std::path::Path, name: &str) -> Result<(), SimError> {
    let plain = !name.is_empty()
        && name.len() <= 100
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'));
    if plain {
        return Ok(());
    }
    Err(SimError::invalid(
        file,
        "name",
        format!("{name:?}"),
        "must be 1 to 100 letters, digits, `_`, `-` or `.`, not starting with `.` (it names the folder under out/)",
    ))
}

pub(super) fn validate(s: &Scenario) -> Result<(), SimError> {
    let file = s.source.as_path();
    let d = s.duration_s;
    if !(d.is_finite() && d > 0.0 && d <= MAX_DURATION_S) {
        return Err(SimError::invalid(
            file,
            "duration_s",
            d,
            "must be positive and at most a day (MAX_DURATION_S = 86400 s)",
        ));
    }
    let dt = s.physics_dt_s;
    if !(dt.is_finite() && (MIN_PHYSICS_DT_S..=0.1).contains(&dt)) {
        return Err(SimError::invalid(
            file,
            "physics_dt_s",
            dt,
            "must be in [0.0001, 0.1] s (MIN_PHYSICS_DT_S: a 10 kHz tick)",
        ));
    }
    if d / dt > MAX_PHYSICS_STEPS {
        return Err(SimError::invalid(
            file,
            "physics_dt_s",
            dt,
            format!(
                "duration_s / physics_dt_s = {:.0} steps, more than MAX_PHYSICS_STEPS = {MAX_PHYSICS_STEPS:.0}",
                d / dt
            ),
        ));
    }
    check_scenario_name(file, &s.name)?;
    if s.map.segments().is_empty() {
        return Err(SimError::invalid(
            file,
            "map",
            s.map.name(),
            "the map has no walls",
        ));
    }
    if !s.robot.start.is_finite() {
        return Err(SimError::invalid(
            file,
            "robot.start",
            format!("{:?}", s.robot.start),
            "must be finite",
        ));
    }
    let r = &s.robot.params;
    for (name, v) in [
        ("max_speed_m_s", r.max_speed_m_s),
        ("max_turn_rate_rad_s", r.max_turn_rate_rad_s),
        ("max_accel_m_s2", r.max_accel_m_s2),
        ("max_turn_accel_rad_s2", r.max_turn_accel_rad_s2),
    ] {
        check_positive(file, &format!("robot.params.{name}"), v)?;
    }
    for (name, v, bound) in [
        ("max_speed_m_s", r.max_speed_m_s, MAX_ROBOT_SPEED_M_S),
        ("max_reverse_m_s", r.max_reverse_m_s, MAX_ROBOT_SPEED_M_S),
    ] {
        if v > bound {
            return Err(SimError::invalid(
                file,
                format!("robot.params.{name}"),
                v,
                "must be at most 5 m/s (MAX_ROBOT_SPEED_M_S)",
            ));
        }
    }
    check_non_negative(file, "robot.params.max_reverse_m_s", r.max_reverse_m_s)?;
    match r.footprint {
        Footprint::Circle { radius_m } => {
            check_positive(file, "robot.params.footprint.circle.radius_m", radius_m)?;
        }
        Footprint::Rectangle { length_m, width_m } => {
            check_positive(file, "robot.params.footprint.rectangle.length_m", length_m)?;
            check_positive(file, "robot.params.footprint.rectangle.width_m", width_m)?;
        }
    }
    if let Behaviour::Route(route) = &s.leader.behaviour
        && route.is_empty()
    {
        return Err(SimError::invalid(
            file,
            "leader.route",
            "[]",
            "the leader needs at least one waypoint",
        ));
    }
    validate_person(
        file,
        "leader",
        "leader.bootstrap_s",
        &s.leader,
        &s.appearance,
        &s.map,
    )?;
    for (i, p) in s.pedestrians.iter().enumerate() {
        let field = format!("pedestrian[{i}]");
        let start_key = format!("{field}.start_time_s");
        validate_person(file, &field, &start_key, p, &s.appearance, &s.map)?;
    }
    for (i, o) in s.obstacles.iter().enumerate() {
        let field = format!("obstacle[{i}]");
        check_non_negative(file, &format!("{field}.appear_s"), o.appear_s)?;
        if let Some(v) = o.vanish_s
            && !(v.is_finite() && v > o.appear_s)
        {
            return Err(SimError::invalid(
                file,
                format!("{field}.vanish_s"),
                v,
                "must be finite and after appear_s",
            ));
        }
    }
    for (i, e) in s.expected.iter().enumerate() {
        let field = format!("expect[{i}]");
        check_non_negative(file, &format!("{field}.from_s"), e.from_s)?;
        if !(e.to_s.is_finite() && e.to_s >= e.from_s) {
            return Err(SimError::invalid(
                file,
                format!("{field}.to_s"),
                e.to_s,
                "must be finite and not before from_s",
            ));
        }
    }
    let m = &s.sensors.mounts;
    check_non_negative(file, "sensors.mounts.lidar_height_m", m.lidar_height_m)?;
    let l = &s.sensors.lidar;
    check_rate(file, "sensors.lidar.rate_hz", l.rate_hz)?;
    if !(1..=100_000).contains(&l.beam_count) {
        return Err(SimError::invalid(
            file,
            "sensors.lidar.beam_count",
            l.beam_count,
            "must be in 1..=100000",
        ));
    }
    check_finite(file, "sensors.lidar.angle_min_rad", l.angle_min_rad)?;
    check_non_negative(file, "sensors.lidar.range_min_m", l.range_min_m)?;
    if !(l.range_max_m.is_finite() && l.range_max_m > l.range_min_m) {
        return Err(SimError::invalid(
            file,
            "sensors.lidar.range_max_m",
            l.range_max_m,
            "must be finite and above range_min_m",
        ));
    }
    check_non_negative(file, "sensors.lidar.range_noise_m", l.range_noise_m)?;
    check_non_negative(
        file,
        "sensors.lidar.range_noise_fraction",
        l.range_noise_fraction,
    )?;
    check_probability(
        file,
        "sensors.lidar.dropout_probability",
        l.dropout_probability,
    )?;
    check_non_negative(file, "sensors.lidar.first_scan_s", l.first_scan_s)?;
    let c = &s.sensors.camera;
    check_rate(file, "sensors.camera.rate_hz", c.rate_hz)?;
    if c.width_px == 0 || c.height_px == 0 || c.width_px > 10_000 || c.height_px > 10_000 {
        return Err(SimError::invalid(
            file,
            "sensors.camera.width_px",
            format!("{}x{}", c.width_px, c.height_px),
            "image size must be 1..=10000 px",
        ));
    }
    if !(c.hfov_deg.is_finite() && c.hfov_deg > 1.0 && c.hfov_deg < 179.0) {
        return Err(SimError::invalid(
            file,
            "sensors.camera.hfov_deg",
            c.hfov_deg,
            "must be in (1, 179) degrees",
        ));
    }
    for (name, v) in [
        ("box_noise_px", c.box_noise_px),
        ("depth_min_m", c.depth_min_m),
        ("depth_noise_base_m", c.depth_noise_base_m),
        ("depth_noise_per_m2", c.depth_noise_per_m2),
        ("false_positives_per_frame", c.false_positives_per_frame),
        ("min_box_height_px", c.min_box_height_px),
        ("crop_scale_jitter", c.crop_scale_jitter),
        ("crop_brightness_jitter", c.crop_brightness_jitter),
    ] {
        check_non_negative(file, &format!("sensors.camera.{name}"), v)?;
    }
    if !(c.depth_max_m.is_finite() && c.depth_max_m > c.depth_min_m) {
        return Err(SimError::invalid(
            file,
            "sensors.camera.depth_max_m",
            c.depth_max_m,
            "must be finite and above depth_min_m",
        ));
    }
    check_positive(
        file,
        "sensors.camera.max_detection_range_m",
        c.max_detection_range_m,
    )?;
    check_probability(file, "sensors.camera.miss_probability", c.miss_probability)?;
    check_probability(
        file,
        "sensors.camera.min_visible_fraction",
        c.min_visible_fraction,
    )?;
    if c.crop_scale_jitter >= 0.9 {
        return Err(SimError::invalid(
            file,
            "sensors.camera.crop_scale_jitter",
            c.crop_scale_jitter,
            "must be below 0.9",
        ));
    }
    if !(1..=256).contains(&c.occlusion_samples) {
        return Err(SimError::invalid(
            file,
            "sensors.camera.occlusion_samples",
            c.occlusion_samples,
            "must be in 1..=256",
        ));
    }
    if c.crop_variants > 32 {
        return Err(SimError::invalid(
            file,
            "sensors.camera.crop_variants",
            c.crop_variants,
            "must be at most 32",
        ));
    }
    if let Some(t) = c.first_frame_s {
        check_non_negative(file, "sensors.camera.first_frame_s", t)?;
    }
    if let Err((name, value)) = c.render.validate() {
        return Err(SimError::invalid(
            file,
            format!("sensors.camera.render.{name}"),
            value,
            "outside its domain (see RenderParams)",
        ));
    }
    if let Err((name, value)) = s.social_force.validate() {
        return Err(SimError::invalid(
            file,
            format!("social_force.{name}"),
            value,
            "outside its domain (see SocialForceParams)",
        ));
    }
    if !s.social_force.stable_at(s.physics_dt_s) {
        return Err(SimError::invalid(
            file,
            "social_force.contact_stiffness_per_kg",
            s.social_force.contact_stiffness_per_kg,
            format!(
                "too stiff for physics_dt_s = {}: needs sqrt(k/m)·dt < 1",
                s.physics_dt_s
            ),
        ));
    }
    for (i, p) in s.pedestrians.iter().enumerate() {
        if p.group.as_deref().is_some_and(|g| g.trim().is_empty()) {
            return Err(SimError::invalid(
                file,
                format!("pedestrian[{i}].group"),
                "\"\"",
                "a group needs a name",
            ));
        }
    }
    let o = &s.sensors.odometry;
    check_rate(file, "sensors.odometry.rate_hz", o.rate_hz)?;
    check_finite(
        file,
        "sensors.odometry.speed_scale_error",
        o.speed_scale_error,
    )?;
    check_finite(
        file,
        "sensors.odometry.yaw_rate_bias_rad_s",
        o.yaw_rate_bias_rad_s,
    )?;
    check_non_negative(file, "sensors.odometry.speed_noise_m_s", o.speed_noise_m_s)?;
    check_non_negative(
        file,
        "sensors.odometry.yaw_rate_noise_rad_s",
        o.yaw_rate_noise_rad_s,
    )?;
    check_non_negative(file, "sensors.odometry.slip_fraction", o.slip_fraction)?;
    Ok(())
}
