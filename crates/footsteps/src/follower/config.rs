//! The robot config file: every tunable of the pipeline in one TOML file with the paper's
//! robot as the default (RPLidar A3, RealSense D435, a small differential-drive base).
//!
//! Unknown keys, wrong types and out-of-range values are errors naming the key. Every key
//! is optional; `config/robot.toml` lists them all with their defaults and units.

use super::params::{FollowerParams, Recognition};
use footsteps_core::{Isometry3, Pose2};
use footsteps_estimation::cluster::ClusterError;
use footsteps_estimation::filter::FilterMethod;
use serde::Deserialize;
use std::path::Path;
use thiserror::Error;

/// Why a config file was refused.
#[derive(Debug, Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Read {
        /// The file.
        file: String,
        /// Why.
        source: std::io::Error,
    },
    /// The TOML is malformed, has an unknown key or a wrong type (the message names it).
    #[error("{file}: {message}")]
    Parse {
        /// The file.
        file: String,
        /// The parser's message, with the key and position.
        message: String,
    },
    /// A value is outside its domain.
    #[error("{file}: {} = {value}: {reason}", as_written(key))]
    Value {
        /// The file.
        file: String,
        /// The dotted key (`path.loess_neighbours`).
        key: String,
        /// The value.
        value: String,
        /// The rule it breaks.
        reason: &'static str,
    },
}

/// A dotted key as the config file writes it: `path.loess_neighbours` is the key
/// `loess_neighbours` under `[path]`.
fn as_written(key: &str) -> String {
    match key.split_once('.') {
        Some((section, rest)) => format!("[{section}] {rest}"),
        None => key.to_string(),
    }
}

/// Fastest a config may let the robot drive (m/s): faster than anyone jogs beside a
/// person-following robot.
pub const MAX_SPEED_M_S: f64 = 5.0;
/// Fastest a config may let the robot turn (rad/s): a full turn in a second.
pub const MAX_TURN_RATE_RAD_S: f64 = std::f64::consts::TAU;
/// Hardest a config may let the robot accelerate or brake (m/s²): 1 g.
pub const MAX_ACCEL_M_S2: f64 = 9.81;
/// Most camera frames between two detections: 10 s at 30 fps.
pub const MAX_DETECT_EVERY: usize = 300;
/// Most neighbours of a live LOESS fit: the follower's refitted window of 60 samples
/// (3 m of walk at the recorder's 5 cm), which every fit must lie in.
pub const MAX_LOESS_NEIGHBOURS: usize = 60;
/// Finest and coarsest waypoint spacing of the path (m): below the leader's step noise
/// a spline chases noise (and the scan cost grows as 1/spacing), above it misses turns.
pub const WAYPOINT_SPACING_RANGE_M: (f64, f64) = (0.05, 2.0);

/// The config file's contents.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotConfig {
    /// Sensor mounting.
    pub mounting: MountingConfig,
    /// What the LIDAR sees of people.
    pub lidar: LidarConfig,
    /// Motion limits.
    pub limits: LimitsConfig,
    /// Following behaviour.
    pub following: FollowingConfig,
    /// Recognition of the leader.
    pub recognition: RecognitionConfig,
    /// Path reconstruction.
    pub path: PathConfig,
    /// Leader filter.
    pub filter: FilterConfig,
    /// Safety around people: separation, time to collision, bad tracks, the alarm.
    pub safety: footsteps_control::PeopleSafetyParams,
}

impl RobotConfig {
    /// The file's sections, one per field above, in the order the shipped
    /// `config/robot.toml` writes them.
    pub const SECTIONS: [&'static str; 8] = [
        "mounting",
        "lidar",
        "limits",
        "following",
        "recognition",
        "path",
        "filter",
        "safety",
    ];
}

/// `[mounting]`: where the sensors are.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MountingConfig {
    /// LIDAR pose on the robot `[x_m, y_m, yaw_rad]`.
    pub robot_from_lidar: [f64; 3],
    /// Camera optical centre in the LIDAR frame `[x_m, y_m, z_m]`.
    pub camera_in_lidar_m: [f64; 3],
    /// Downward pitch of the camera (rad).
    pub camera_pitch_down_rad: f64,
    /// Height of a person's body centre above the scan plane (m).
    pub body_centre_above_lidar_m: f64,
}

impl Default for MountingConfig {
    fn default() -> Self {
        Self {
            robot_from_lidar: [0.15, 0.0, 0.0],
            camera_in_lidar_m: [0.05, 0.0, 0.7],
            camera_pitch_down_rad: 0.0,
            body_centre_above_lidar_m: 0.575,
        }
    }
}

/// `[lidar]`: how people look in a scan.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LidarConfig {
    /// Radius of a leg at the scan height (m); 0 takes the mean of a leg's returns as its
    /// centre.
    pub leg_radius_m: f64,
    /// The fewest returns a cluster must have to be kept.
    pub min_points: usize,
    /// Beyond this range (m) a cluster needs only `far_min_points` returns.
    pub far_range_m: f64,
    /// The fewest returns kept from a cluster beyond `far_range_m`.
    pub far_min_points: usize,
}

impl Default for LidarConfig {
    fn default() -> Self {
        let c = FollowerParams::default().tracker.cluster;
        Self {
            leg_radius_m: c.leg_radius_m,
            min_points: c.min_points,
            far_range_m: c.far_range_m,
            far_min_points: c.far_min_points,
        }
    }
}

/// `[limits]`: what the base can do.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LimitsConfig {
    /// Top speed (m/s).
    pub max_speed_m_s: f64,
    /// Top turn rate (rad/s).
    pub max_turn_rate_rad_s: f64,
    /// Largest acceleration (m/s²).
    pub max_accel_m_s2: f64,
    /// Largest braking deceleration (m/s²).
    pub max_decel_m_s2: f64,
    /// Largest angular acceleration (rad/s²).
    pub max_turn_accel_rad_s2: f64,
}

impl Default for LimitsConfig {
    fn default() -> Self {
        let l = footsteps_control::MotionLimits::default();
        Self {
            max_speed_m_s: l.v_max,
            max_turn_rate_rad_s: l.omega_max,
            max_accel_m_s2: l.accel_max,
            max_decel_m_s2: l.decel_max,
            max_turn_accel_rad_s2: l.alpha_max,
        }
    }
}

/// `[following]`: distance keeping and safety.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FollowingConfig {
    /// Arc-length distance kept behind the leader (m).
    pub follow_distance_m: f64,
    /// Distance along the path beyond which the alarm calls the leader back (m).
    pub alarm_distance_m: f64,
    /// Time out of sight after which the alarm asks the leader to wait (s).
    pub alarm_hidden_s: f64,
    /// Largest turn on the spot (rad, off the path's heading) to face a lost leader's
    /// last position; 0 disables it (a footprint that cannot turn on the spot).
    pub search_turn_max_rad: f64,
    /// Gap kept in front of an obstacle on the path (m).
    pub stop_clearance_m: f64,
}

impl Default for FollowingConfig {
    fn default() -> Self {
        let s = footsteps_control::SupervisorParams::default();
        Self {
            follow_distance_m: s.speed.follow_distance_m,
            alarm_distance_m: s.alarm_distance_m,
            alarm_hidden_s: s.alarm_hidden_s,
            search_turn_max_rad: s.search_turn_max_rad,
            stop_clearance_m: s.stop_clearance_m,
        }
    }
}

/// `[recognition]`: telling the leader from other people.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RecognitionConfig {
    /// `"cnn"` (the paper's CNN + KNN) or `"geometric"`.
    pub mode: String,
    /// Bootstrap length Δt (s).
    pub bootstrap_s: f64,
    /// A detection (CNN) step every this many frames.
    pub detect_every: usize,
    /// The embedder's network input `[width, height]` in pixels, multiples of 32.
    pub embedder_input_px: [u32; 2],
    /// `"onnxruntime"` (falls back to tract when its library is missing) or `"tract"`.
    pub engine: String,
    /// The folder of other people's crops whose embeddings are the KNN's negatives
    /// (relative to the config file); empty: the shipped `testdata/vision/gallery`.
    pub gallery_dir: String,
    /// The image tracker between detection steps on camera frames: `"csrt"` (the
    /// paper's choice), `"kcf"` or `"mosse"`.
    pub image_tracker: String,
}

impl Default for RecognitionConfig {
    fn default() -> Self {
        let i = footsteps_vision::identify::IdentifierParams::default();
        Self {
            mode: "cnn".into(),
            bootstrap_s: i.bootstrap_s,
            detect_every: i.detect_every,
            embedder_input_px: [224, 224],
            engine: footsteps_vision::engine::InferenceEngine::default()
                .name()
                .into(),
            gallery_dir: String::new(),
            image_tracker: footsteps_vision::track::TrackerKind::Csrt.name().into(),
        }
    }
}

/// `[path]`: footstep reconstruction.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PathConfig {
    /// A leader position is recorded only this far from the last one (m).
    pub recorder_min_distance_m: f64,
    /// LOESS neighbours (samples) per local fit.
    pub loess_neighbours: usize,
    /// Arc-length spacing of the spline's waypoints (m).
    pub waypoint_spacing_m: f64,
    /// Longest wait (s) for a leader seen again after a hidden stretch to show the heading
    /// they walk on with, before the bridge across the stretch is laid without it.
    pub bridge_heading_wait_s: f64,
}

impl Default for PathConfig {
    fn default() -> Self {
        let p = FollowerParams::default().path;
        Self {
            recorder_min_distance_m: p.recorder.min_distance,
            loess_neighbours: p.loess.neighbours,
            waypoint_spacing_m: p.resampler.spacing,
            bridge_heading_wait_s: FollowerParams::default().path_bridge_heading_wait_s,
        }
    }
}

/// `[filter]`: the leader's world filter.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FilterConfig {
    /// `"gpb1"` (the paper's), `"imm"`, `"cv"` or `"unicycle"`.
    pub method: String,
    /// Position uncertainty (1σ, m) above which the estimate is a fault…
    pub fault_sigma_m: f64,
    /// …when it lasts this long (s).
    pub fault_after_s: f64,
}

impl Default for FilterConfig {
    fn default() -> Self {
        let f = footsteps_estimation::filter::LeaderFilterParams::default();
        Self {
            method: "gpb1".into(),
            fault_sigma_m: f.fault.max_position_sigma_m,
            fault_after_s: f.fault.max_duration_s,
        }
    }
}

impl RobotConfig {
    /// Reads and checks a config file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            file: file.clone(),
            source,
        })?;
        Self::from_toml_str(&text, &file)
    }

    /// Parses config text; `file` names it in errors.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, ConfigError> {
        toml::from_str(text).map_err(|e| ConfigError::Parse {
            file: file.to_string(),
            message: e.to_string(),
        })
    }

    /// The pipeline parameters this config describes.
    pub fn to_params(&self, file: &str) -> Result<FollowerParams, ConfigError> {
        let bad = |key: &str, value: String, reason| ConfigError::Value {
            file: file.to_string(),
            key: key.to_string(),
            value,
            reason,
        };
        let positive = |key: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(bad(key, v.to_string(), "must be finite and positive"))
            }
        };
        let at_most = |key: &str, v: f64, max: f64, reason| {
            if v <= max {
                Ok(v)
            } else {
                Err(bad(key, v.to_string(), reason))
            }
        };
        let finite = |key: &str, v: f64| {
            if v.is_finite() {
                Ok(v)
            } else {
                Err(bad(key, v.to_string(), "must be finite"))
            }
        };
        let m = &self.mounting;
        for (i, v) in m.robot_from_lidar.iter().enumerate() {
            finite(&format!("mounting.robot_from_lidar[{i}]"), *v)?;
        }
        for (i, v) in m.camera_in_lidar_m.iter().enumerate() {
            finite(&format!("mounting.camera_in_lidar_m[{i}]"), *v)?;
        }
        finite("mounting.camera_pitch_down_rad", m.camera_pitch_down_rad)?;
        finite(
            "mounting.body_centre_above_lidar_m",
            m.body_centre_above_lidar_m,
        )?;
        let mut params = FollowerParams::default();
        params.mounting.robot_from_lidar = Pose2::new(
            m.robot_from_lidar[0],
            m.robot_from_lidar[1],
            m.robot_from_lidar[2],
        );
        params.mounting.lidar_from_camera =
            Isometry3::forward_camera(m.camera_in_lidar_m, m.camera_pitch_down_rad);
        params.mounting.body_centre_above_lidar_m = m.body_centre_above_lidar_m;

        let cluster = &mut params.tracker.cluster;
        cluster.leg_radius_m = self.lidar.leg_radius_m;
        cluster.min_points = self.lidar.min_points;
        cluster.far_range_m = self.lidar.far_range_m;
        cluster.far_min_points = self.lidar.far_min_points;
        // The clustering checks its own parameters; only `[lidar]` sets any of them.
        match cluster.validate() {
            Ok(()) => {}
            Err(ClusterError::InvalidParameter {
                field,
                value,
                reason,
            }) => return Err(bad(&format!("lidar.{field}"), value.to_string(), reason)),
            Err(other) => {
                return Err(ConfigError::Parse {
                    file: file.to_string(),
                    message: format!("[lidar]: {other}"),
                });
            }
        }

        let l = &self.limits;
        let limits = &mut params.control.limits;
        limits.v_max = at_most(
            "limits.max_speed_m_s",
            positive("limits.max_speed_m_s", l.max_speed_m_s)?,
            MAX_SPEED_M_S,
            "must be at most 5 m/s (MAX_SPEED_M_S: faster than anyone jogs beside a person-following robot)",
        )?;
        limits.omega_max = at_most(
            "limits.max_turn_rate_rad_s",
            positive("limits.max_turn_rate_rad_s", l.max_turn_rate_rad_s)?,
            MAX_TURN_RATE_RAD_S,
            "must be at most 2π rad/s (MAX_TURN_RATE_RAD_S: a full turn in a second)",
        )?;
        limits.accel_max = at_most(
            "limits.max_accel_m_s2",
            positive("limits.max_accel_m_s2", l.max_accel_m_s2)?,
            MAX_ACCEL_M_S2,
            "must be at most 9.81 m/s² (MAX_ACCEL_M_S2: 1 g, more than wheels on a floor give)",
        )?;
        limits.decel_max = at_most(
            "limits.max_decel_m_s2",
            positive("limits.max_decel_m_s2", l.max_decel_m_s2)?,
            MAX_ACCEL_M_S2,
            "must be at most 9.81 m/s² (MAX_ACCEL_M_S2: 1 g, more than wheels on a floor give)",
        )?;
        limits.alpha_max = positive("limits.max_turn_accel_rad_s2", l.max_turn_accel_rad_s2)?;

        let f = &self.following;
        params.control.speed.follow_distance_m =
            positive("following.follow_distance_m", f.follow_distance_m)?;
        params.control.alarm_distance_m =
            positive("following.alarm_distance_m", f.alarm_distance_m)?;
        params.control.alarm_hidden_s = positive("following.alarm_hidden_s", f.alarm_hidden_s)?;
        params.control.search_turn_max_rad = match f.search_turn_max_rad {
            v if (0.0..=std::f64::consts::PI).contains(&v) => v,
            v => {
                return Err(bad(
                    "following.search_turn_max_rad",
                    v.to_string(),
                    "must be in [0, π] (0 disables the turn)",
                ));
            }
        };
        params.control.stop_clearance_m =
            positive("following.stop_clearance_m", f.stop_clearance_m)?;
        if f.alarm_distance_m <= f.follow_distance_m {
            return Err(bad(
                "following.alarm_distance_m",
                f.alarm_distance_m.to_string(),
                "must exceed following.follow_distance_m",
            ));
        }

        let r = &self.recognition;
        params.recognition = match r.mode.as_str() {
            "cnn" => Recognition::Cnn,
            "geometric" => Recognition::Geometric,
            other => {
                return Err(bad(
                    "recognition.mode",
                    format!("{other:?}"),
                    "must be \"cnn\" or \"geometric\"",
                ));
            }
        };
        params.identifier.bootstrap_s = positive("recognition.bootstrap_s", r.bootstrap_s)?;
        if !(1..=MAX_DETECT_EVERY).contains(&r.detect_every) {
            return Err(bad(
                "recognition.detect_every",
                r.detect_every.to_string(),
                "must be from 1 to 300 frames (MAX_DETECT_EVERY: 10 s at 30 fps, past which the tracker alone has drifted)",
            ));
        }
        params.identifier.detect_every = r.detect_every;
        for (axis, value) in ["width", "height"].iter().zip(r.embedder_input_px) {
            if !(32..=1024).contains(&value) || value % 32 != 0 {
                return Err(bad(
                    "recognition.embedder_input_px",
                    format!("{value} ({axis})"),
                    "must be a multiple of 32 from 32 to 1024",
                ));
            }
        }
        params.embedder_input_px = (r.embedder_input_px[0], r.embedder_input_px[1]);
        params.inference_engine = r.engine.parse().map_err(|_| {
            bad(
                "recognition.engine",
                format!("{:?}", r.engine),
                "must be \"onnxruntime\" or \"tract\"",
            )
        })?;
        params.gallery_dir = (!r.gallery_dir.is_empty()).then(|| {
            Path::new(file)
                .parent()
                .unwrap_or(Path::new(""))
                .join(&r.gallery_dir)
        });
        params.image_tracker = r.image_tracker.parse().map_err(|_| {
            bad(
                "recognition.image_tracker",
                format!("{:?}", r.image_tracker),
                "must be \"csrt\", \"kcf\" or \"mosse\"",
            )
        })?;

        let p = &self.path;
        params.path.recorder.min_distance =
            positive("path.recorder_min_distance_m", p.recorder_min_distance_m)?;
        if !(3..=MAX_LOESS_NEIGHBOURS).contains(&p.loess_neighbours) {
            return Err(bad(
                "path.loess_neighbours",
                p.loess_neighbours.to_string(),
                "must be from 3 to 60 (MAX_LOESS_NEIGHBOURS: each fit lies in the live LOESS window of 60 samples, 3 m of walk at the recorder's 5 cm)",
            ));
        }
        params.path.loess.neighbours = p.loess_neighbours;
        let (finest, coarsest) = WAYPOINT_SPACING_RANGE_M;
        params.path.resampler.spacing = match positive(
            "path.waypoint_spacing_m",
            p.waypoint_spacing_m,
        )? {
            v if (finest..=coarsest).contains(&v) => v,
            v => {
                return Err(bad(
                    "path.waypoint_spacing_m",
                    v.to_string(),
                    "must be from 0.05 to 2 m (WAYPOINT_SPACING_RANGE_M: finer than the leader's step noise, coarser than a turn)",
                ));
            }
        };
        params.path_bridge_heading_wait_s =
            positive("path.bridge_heading_wait_s", p.bridge_heading_wait_s)?;

        let fl = &self.filter;
        params.tracker.filter.method = match fl.method.as_str() {
            "gpb1" => FilterMethod::Gpb1,
            "imm" => FilterMethod::Imm,
            "cv" => FilterMethod::ConstantVelocity,
            "unicycle" => FilterMethod::Unicycle,
            other => {
                return Err(bad(
                    "filter.method",
                    format!("{other:?}"),
                    "must be \"gpb1\", \"imm\", \"cv\" or \"unicycle\"",
                ));
            }
        };
        params.tracker.filter.fault.max_position_sigma_m =
            positive("filter.fault_sigma_m", fl.fault_sigma_m)?;
        params.tracker.filter.fault.max_duration_s =
            positive("filter.fault_after_s", fl.fault_after_s)?;

        // The safety parameters check themselves; their fields are the `[safety]` keys.
        params.control.people = self.safety;
        if let Err(footsteps_control::ControlError::InvalidParameter {
            field,
            value,
            reason,
        }) = self.safety.validate()
        {
            let key = field.replace("PeopleSafetyParams.", "safety.");
            return Err(bad(&key, value.to_string(), reason));
        }
        Ok(params)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_empty_file_gives_the_defaults() {
        let params = RobotConfig::from_toml_str("", "robot.toml")
            .unwrap()
            .to_params("robot.toml")
            .unwrap();
        assert_eq!(params, FollowerParams::default());
    }

    #[test]
    fn the_sections_are_the_files_sections() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/robot.toml");
        let text = std::fs::read_to_string(&path).unwrap();
        let table: toml::Table = toml::from_str(&text).unwrap();
        let shipped: Vec<&str> = table.keys().map(String::as_str).collect();
        let mut listed = RobotConfig::SECTIONS.to_vec();
        listed.sort_unstable();
        let mut shipped_sorted = shipped.clone();
        shipped_sorted.sort_unstable();
        assert_eq!(shipped_sorted, listed, "config/robot.toml against SECTIONS");
        let every_section: String = RobotConfig::SECTIONS
            .iter()
            .map(|s| format!("[{s}]\n"))
            .collect();
        RobotConfig::from_toml_str(&every_section, "sections.toml").unwrap();
    }

    #[test]
    fn the_shipped_config_file_is_the_defaults() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/robot.toml");
        let params = RobotConfig::load(&path)
            .unwrap()
            .to_params("robot.toml")
            .unwrap();
        assert_eq!(params, FollowerParams::default());
    }

    #[test]
    fn a_gallery_named_by_the_config_is_found_next_to_it() {
        let cfg = RobotConfig::from_toml_str(
            "[recognition]\ngallery_dir = \"people\"\n",
            "/robots/r1/robot.toml",
        )
        .unwrap();
        assert_eq!(
            cfg.to_params("/robots/r1/robot.toml").unwrap().gallery_dir,
            Some(std::path::PathBuf::from("/robots/r1/people")),
            "a gallery is found next to the config that names it"
        );
        assert_eq!(
            RobotConfig::from_toml_str("", "robot.toml")
                .unwrap()
                .to_params("robot.toml")
                .unwrap()
                .gallery_dir,
            None
        );
    }

    #[test]
    fn unknown_keys_and_bad_values_name_the_key() {
        let err = RobotConfig::from_toml_str("[limits]\nmax_sped_m_s = 1.0\n", "robot.toml")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("robot.toml") && err.contains("max_sped_m_s"),
            "{err}"
        );
        let err = RobotConfig::from_toml_str("[limits]\nmax_speed_m_s = \"fast\"\n", "robot.toml")
            .unwrap_err()
            .to_string();
        assert!(err.contains("max_speed_m_s"), "{err}");
        let cfg =
            RobotConfig::from_toml_str("[limits]\nmax_speed_m_s = -1.0\n", "robot.toml").unwrap();
        let err = cfg.to_params("robot.toml").unwrap_err().to_string();
        assert!(
            err.contains("[limits] max_speed_m_s") && err.contains("-1"),
            "{err}"
        );
        let cfg =
            RobotConfig::from_toml_str("[following]\nsearch_turn_max_rad = 4\n", "robot.toml")
                .unwrap();
        let err = cfg.to_params("robot.toml").unwrap_err().to_string();
        assert!(err.contains("[following] search_turn_max_rad"), "{err}");
        let cfg = RobotConfig::from_toml_str("[following]\nalarm_hidden_s = inf\n", "robot.toml")
            .unwrap();
        let err = cfg.to_params("robot.toml").unwrap_err().to_string();
        assert!(
            err.contains("[following] alarm_hidden_s") && err.contains("inf"),
            "{err}"
        );
        let cfg = RobotConfig::from_toml_str("[safety]\nttc_stop_s = 3.0\n", "robot.toml").unwrap();
        let err = cfg.to_params("robot.toml").unwrap_err().to_string();
        assert!(
            err.contains("[safety] ttc_stop_s") && err.contains("ttc_slow_s"),
            "{err}"
        );
        let cfg =
            RobotConfig::from_toml_str("[safety]\nreaction_time_s = 0.3\n", "robot.toml").unwrap();
        assert_eq!(
            cfg.to_params("robot.toml")
                .unwrap()
                .control
                .people
                .reaction_time_s,
            0.3
        );
        let err = RobotConfig::from_toml_str("[safety]\nreaction_s = 0.1\n", "robot.toml")
            .unwrap_err()
            .to_string();
        assert!(err.contains("reaction_s"), "{err}");
        let cfg =
            RobotConfig::from_toml_str("[recognition]\nmode = \"magic\"\n", "robot.toml").unwrap();
        assert!(
            cfg.to_params("robot.toml")
                .unwrap_err()
                .to_string()
                .contains("[recognition] mode")
        );
        let cfg = RobotConfig::from_toml_str(
            "[recognition]\nembedder_input_px = [96, 150]\n",
            "robot.toml",
        )
        .unwrap();
        let err = cfg.to_params("robot.toml").unwrap_err().to_string();
        assert!(
            err.contains("[recognition] embedder_input_px") && err.contains("150 (height)"),
            "{err}"
        );
        let cfg = RobotConfig::from_toml_str(
            "[recognition]\nembedder_input_px = [96, 160]\n",
            "robot.toml",
        )
        .unwrap();
        assert_eq!(
            cfg.to_params("robot.toml").unwrap().embedder_input_px,
            (96, 160)
        );
        let cfg = RobotConfig::from_toml_str("[recognition]\nengine = \"tract\"\n", "robot.toml")
            .unwrap();
        assert_eq!(
            cfg.to_params("robot.toml").unwrap().inference_engine,
            footsteps_vision::engine::InferenceEngine::Tract
        );
        let cfg =
            RobotConfig::from_toml_str("[recognition]\nengine = \"cuda\"\n", "robot.toml").unwrap();
        let err = cfg.to_params("robot.toml").unwrap_err().to_string();
        assert!(
            err.contains("[recognition] engine") && err.contains("cuda"),
            "{err}"
        );
        let cfg =
            RobotConfig::from_toml_str("[lidar]\nleg_radius_m = 0.2\n", "robot.toml").unwrap();
        let err = cfg.to_params("robot.toml").unwrap_err().to_string();
        assert!(
            err.contains("[lidar] leg_radius_m") && err.contains("0.2"),
            "{err}"
        );
        let cfg =
            RobotConfig::from_toml_str("[lidar]\nleg_radius_m = 0.06\n", "robot.toml").unwrap();
        assert_eq!(
            cfg.to_params("robot.toml")
                .unwrap()
                .tracker
                .cluster
                .leg_radius_m,
            0.06
        );
        for bad_lidar in ["min_points = 0", "far_min_points = 0", "far_range_m = -1"] {
            let cfg = RobotConfig::from_toml_str(&format!("[lidar]\n{bad_lidar}\n"), "robot.toml")
                .unwrap();
            let err = cfg.to_params("robot.toml").unwrap_err().to_string();
            let key = bad_lidar.split(' ').next().unwrap();
            assert!(err.contains(&format!("[lidar] {key}")), "{err}");
        }
        let cfg = RobotConfig::from_toml_str("[path]\nbridge_heading_wait_s = 0\n", "robot.toml")
            .unwrap();
        let err = cfg.to_params("robot.toml").unwrap_err().to_string();
        assert!(err.contains("[path] bridge_heading_wait_s"), "{err}");
        let cfg =
            RobotConfig::from_toml_str("[mounting]\ncamera_pitch_down_rad = nan\n", "robot.toml")
                .unwrap();
        assert!(
            cfg.to_params("robot.toml")
                .unwrap_err()
                .to_string()
                .contains("camera_pitch_down_rad")
        );
    }

    #[test]
    fn loess_neighbours_up_to_the_window_build_a_path_reconstructor() {
        let window = FollowerParams::default().path.loess.window;
        assert_eq!(MAX_LOESS_NEIGHBOURS, window);
        let cfg = RobotConfig::from_toml_str(
            &format!("[path]\nloess_neighbours = {window}\n"),
            "robot.toml",
        )
        .unwrap();
        let params = cfg.to_params("robot.toml").unwrap();
        footsteps_path::PathReconstructor::new(params.path).unwrap();
        let cfg = RobotConfig::from_toml_str(
            &format!("[path]\nloess_neighbours = {}\n", window + 1),
            "robot.toml",
        )
        .unwrap();
        let err = cfg.to_params("robot.toml").unwrap_err().to_string();
        assert!(
            err.contains("robot.toml: [path] loess_neighbours = 61: must be from 3 to 60"),
            "{err}"
        );
    }
}
