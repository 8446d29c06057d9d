//! Parameter sources (the TOML robot config, YAML parameter files, `-p` values) as one
//! tree of tables, layered and checked.

use footsteps::follower::{ConfigError, FollowerParams, RobotConfig};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use thiserror::Error;
use toml::{Table, Value};
use yaml_rust2::{Yaml, YamlLoader};

/// The robot config's sections: a parameter whose first name part is one of these is a
/// robot config key (`limits.max_speed_m_s`); any other is a node key ([`NodeKeys`]).
pub const ROBOT_SECTIONS: [&str; 8] = RobotConfig::SECTIONS;

/// Why the parameters were refused.
#[derive(Debug, Error)]
pub enum ParamsError {
    /// A file could not be read.
    #[error("{file}: cannot read: {source}")]
    Read {
        /// The file.
        file: String,
        /// Why.
        source: std::io::Error,
    },
    /// A file is not YAML (or not TOML), with the parser's position.
    #[error("{file}: {message}")]
    Syntax {
        /// The file.
        file: String,
        /// The parser's message.
        message: String,
    },
    /// A parameters file does not have the `node: ros__parameters:` layout, or a value
    /// cannot be a parameter (null, a map key that is not a string).
    #[error("{source_name}: {message}")]
    Layout {
        /// The file or `-p`.
        source_name: String,
        /// What is wrong.
        message: String,
    },
    /// An unknown key or a wrong type (the message names it).
    #[error("{source_name}: {message}")]
    Key {
        /// The file or `-p`.
        source_name: String,
        /// The deserialiser's message.
        message: String,
    },
    /// A robot config value out of its domain.
    #[error("{}", config_error_as_written(.0))]
    Config(#[from] ConfigError),
    /// A malformed `--ros-args` section.
    #[error("--ros-args: {0}")]
    RosArgs(String),
}

/// The node's own parameters (top-level keys of `ros__parameters`); each overrides the
/// flag's default and is overridden by the flag.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NodeKeys {
    /// Take time from `/clock`.
    pub use_sim_time: Option<bool>,
    /// Zero `/cmd_vel` after this long without scan or odometry (s).
    pub stale_after_s: Option<f64>,
    /// `/cmd_vel` as TwistStamped (true) or Twist (false).
    pub cmd_vel_stamped: Option<bool>,
    /// How long to wait for TF at start-up before the config's mounting is used (s).
    pub tf_wait_s: Option<f64>,
    /// A `map_server` map (YAML) to localise against.
    pub map: Option<String>,
    /// The start pose in the map, `[x_m, y_m, yaw_rad]`.
    pub initial_pose: Option<[f64; 3]>,
    /// The map frame.
    pub map_frame: Option<String>,
    /// The odometry frame.
    pub odom_frame: Option<String>,
    /// The robot base frame.
    pub base_frame: Option<String>,
    /// The leader frame.
    pub leader_frame: Option<String>,
    /// The scan's frame (default: the scans' own `frame_id`).
    pub lidar_frame: Option<String>,
    /// The camera optical frame (default: the CameraInfo's own `frame_id`).
    pub camera_frame: Option<String>,
    /// Network interfaces DDS may use (default: loopback only).
    pub network_interfaces: Option<Vec<String>>,
    /// The image tracker with the CNN: `csrt`, `kcf`, `mosse` or `none`.
    pub tracker: Option<String>,
}

/// One layer of parameters, with the name errors give it.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSource {
    /// The file, or `-p name:=value`.
    pub name: String,
    /// The values, nested by name part.
    pub table: Table,
}

fn read(path: &Path) -> Result<String, ParamsError> {
    std::fs::read_to_string(path).map_err(|source| ParamsError::Read {
        file: path.display().to_string(),
        source,
    })
}

/// Inserts `value` at the dotted `name` (`a.b.c`), merging into the tables there.
fn insert_dotted(
    table: &mut Table,
    name: &str,
    value: Value,
    source: &str,
) -> Result<(), ParamsError> {
    let parts: Vec<&str> = name.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(ParamsError::Layout {
            source_name: source.into(),
            message: format!("parameter name {name:?} has an empty part"),
        });
    }
    let (first, rest) = parts
        .split_first()
        .map_or((name, &[][..]), |(f, r)| (*f, r));
    let nested = rest.iter().rev().fold(value, |inner, part| {
        let mut t = Table::new();
        t.insert((*part).to_string(), inner);
        Value::Table(t)
    });
    merge_value(table, first, nested);
    Ok(())
}

/// Puts `value` at `key`, merging tables key by key (later values win).
fn merge_value(table: &mut Table, key: &str, value: Value) {
    match (table.get_mut(key), value) {
        (Some(Value::Table(old)), Value::Table(new)) => {
            for (k, v) in new {
                merge_value(old, &k, v);
            }
        }
        (_, value) => {
            table.insert(key.to_string(), value);
        }
    }
}

fn scalar_f64(text: &str) -> Option<f64> {
    match text.trim_start_matches('+').to_ascii_lowercase().as_str() {
        ".inf" => Some(f64::INFINITY),
        "-.inf" => Some(f64::NEG_INFINITY),
        ".nan" => Some(f64::NAN),
        other => other.parse().ok(),
    }
}

/// A YAML value as a parameter value.
fn to_value(yaml: &Yaml, key: &str, source: &str) -> Result<Value, ParamsError> {
    let layout = |message: String| ParamsError::Layout {
        source_name: source.into(),
        message,
    };
    Ok(match yaml {
        Yaml::Integer(i) => Value::Integer(*i),
        Yaml::Real(text) => Value::Float(
            scalar_f64(text).ok_or_else(|| layout(format!("`{key}`: {text:?} is not a number")))?,
        ),
        Yaml::Boolean(b) => Value::Boolean(*b),
        Yaml::String(s) => Value::String(s.clone()),
        Yaml::Array(items) => Value::Array(
            items
                .iter()
                .map(|v| to_value(v, key, source))
                .collect::<Result<_, _>>()?,
        ),
        Yaml::Hash(map) => {
            let mut table = Table::new();
            for (k, v) in map {
                let Yaml::String(k) = k else {
                    return Err(layout(format!("`{key}`: map key {k:?} is not a name")));
                };
                let name = if key.is_empty() {
                    k.clone()
                } else {
                    format!("{key}.{k}")
                };
                insert_dotted(&mut table, k, to_value(v, &name, source)?, source)?;
            }
            Value::Table(table)
        }
        Yaml::Null => return Err(layout(format!("`{key}` has no value"))),
        Yaml::Alias(_) | Yaml::BadValue => {
            return Err(layout(format!("`{key}`: unsupported YAML value")));
        }
    })
}

/// The YAML section names that address node `node_name` in namespace `namespace`.
fn addresses(section: &str, namespace: &str, node_name: &str) -> bool {
    let ns = namespace.trim_end_matches('/');
    let full = format!("{ns}/{node_name}");
    section == "/**"
        || section == "**"
        || section == node_name
        || section == full
        || section == format!("/**/{node_name}")
        || (ns.is_empty() && section == format!("/{node_name}"))
}

impl ParamSource {
    /// The robot config file (TOML; robot config sections only).
    pub fn toml_file(path: &Path) -> Result<Self, ParamsError> {
        let name = path.display().to_string();
        let text = read(path)?;
        let table: Table = toml::from_str(&text).map_err(|e| ParamsError::Syntax {
            file: name.clone(),
            message: e.to_string(),
        })?;
        let mut source = Self { name, table };
        source.resolve_paths(path.parent());
        Ok(source)
    }

    /// A ROS 2 parameters file (YAML), the sections addressing `namespace`/`node_name`.
    pub fn yaml_file(path: &Path, namespace: &str, node_name: &str) -> Result<Self, ParamsError> {
        let text = read(path)?;
        let mut source = Self::yaml_str(&text, &path.display().to_string(), namespace, node_name)?;
        source.resolve_paths(path.parent());
        Ok(source)
    }

    /// A ROS 2 parameters document; `name` names it in errors.
    pub fn yaml_str(
        text: &str,
        name: &str,
        namespace: &str,
        node_name: &str,
    ) -> Result<Self, ParamsError> {
        let layout = |message: String| ParamsError::Layout {
            source_name: name.into(),
            message,
        };
        let docs = YamlLoader::load_from_str(text).map_err(|e| ParamsError::Syntax {
            file: name.into(),
            message: format!(
                "line {}, column {}: {}",
                e.marker().line(),
                e.marker().col() + 1,
                e.info()
            ),
        })?;
        let mut table = Table::new();
        let mut sections = Vec::new();
        let mut matched = false;
        for doc in &docs {
            let Yaml::Hash(top) = doc else {
                return Err(layout(
                    "expected `<node name>: ros__parameters: …` at the top".into(),
                ));
            };
            for (key, body) in top {
                let Yaml::String(section) = key else {
                    return Err(layout(format!("section name {key:?} is not a node name")));
                };
                sections.push(section.clone());
                if !addresses(section, namespace, node_name) {
                    continue;
                }
                matched = true;
                let Yaml::Hash(body) = body else {
                    return Err(layout(format!("`{section}` must hold `ros__parameters:`")));
                };
                for (k, v) in body {
                    match k {
                        Yaml::String(k) if k == "ros__parameters" => {
                            let Value::Table(values) = to_value(v, "", name)? else {
                                return Err(layout(format!(
                                    "`{section}.ros__parameters` must be a map of parameters"
                                )));
                            };
                            for (k, v) in values {
                                merge_value(&mut table, &k, v);
                            }
                        }
                        other => {
                            return Err(layout(format!(
                                "`{section}`: unexpected {other:?} (only `ros__parameters` belongs here)"
                            )));
                        }
                    }
                }
            }
        }
        if !matched && !sections.is_empty() {
            return Err(layout(format!(
                "no section for node {node_name} (sections: {}; use `{node_name}:` or `/**:`)",
                sections.join(", ")
            )));
        }
        Ok(Self {
            name: name.into(),
            table,
        })
    }

    /// `-p name:=value`, the value read as YAML (as ROS 2 does: `0.8`, `true`, `[1, 2]`).
    pub fn param(name: &str, value: &str) -> Result<Self, ParamsError> {
        let label = format!("-p {name}:={value}");
        let docs = YamlLoader::load_from_str(value).map_err(|e| ParamsError::Syntax {
            file: label.clone(),
            message: e.info().to_string(),
        })?;
        let yaml = docs
            .into_iter()
            .next()
            .unwrap_or(Yaml::String(String::new()));
        let value = to_value(&yaml, name, &label)?;
        let mut table = Table::new();
        insert_dotted(&mut table, name, value, &label)?;
        Ok(Self { name: label, table })
    }

    /// Relative file paths (`map`, `recognition.gallery_dir`) resolve against the
    /// directory of the file that names them.
    fn resolve_paths(&mut self, dir: Option<&Path>) {
        let Some(dir) = dir else {
            return;
        };
        let fix = |v: &mut Value| {
            if let Value::String(s) = v
                && !s.is_empty()
                && Path::new(s.as_str()).is_relative()
            {
                *s = dir.join(s.as_str()).display().to_string();
            }
        };
        if let Some(v) = self.table.get_mut("map") {
            fix(v);
        }
        if let Some(Value::Table(r)) = self.table.get_mut("recognition")
            && let Some(v) = r.get_mut("gallery_dir")
        {
            fix(v);
        }
    }

    /// The robot config part and the node part.
    fn split(&self) -> (Table, Table) {
        let mut robot = Table::new();
        let mut node = Table::new();
        for (k, v) in &self.table {
            if ROBOT_SECTIONS.contains(&k.as_str()) {
                robot.insert(k.clone(), v.clone());
            } else {
                node.insert(k.clone(), v.clone());
            }
        }
        (robot, node)
    }
}

fn robot_config(table: &Table, source: &str) -> Result<RobotConfig, ParamsError> {
    Value::Table(table.clone())
        .try_into::<RobotConfig>()
        .map_err(|e| ParamsError::Key {
            source_name: source.into(),
            message: e.to_string().trim().to_string(),
        })
}

/// A robot config error in the notation of the layer that set the value: the `--config`
/// TOML file's `[limits] max_speed_m_s` (a layer named `….toml`), a ROS parameter's
/// `limits.max_speed_m_s` (a YAML file, `-p`, or layers merged).
fn config_error_as_written(e: &ConfigError) -> String {
    match e {
        ConfigError::Value {
            file,
            key,
            value,
            reason,
        } if !file.ends_with(".toml") => format!("{file}: parameter `{key}` = {value}: {reason}"),
        other => other.to_string(),
    }
}

fn node_keys(table: &Table, source: &str) -> Result<NodeKeys, ParamsError> {
    Value::Table(table.clone())
        .try_into::<NodeKeys>()
        .map_err(|e| ParamsError::Key {
            source_name: source.into(),
            message: e.to_string().trim().to_string(),
        })
}

/// Every layer so far, merged; see the module docs.
#[derive(Debug, Clone, Default)]
pub struct Parameters {
    sources: Vec<ParamSource>,
    robot: Table,
    node: Table,
}

impl Parameters {
    /// No parameters: every value is its default.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a layer on top; its keys and types are checked on their own first.
    pub fn add(&mut self, source: ParamSource) -> Result<(), ParamsError> {
        let (robot, node) = source.split();
        robot_config(&robot, &source.name)?;
        node_keys(&node, &source.name)?;
        for (k, v) in robot {
            merge_value(&mut self.robot, &k, v);
        }
        for (k, v) in node {
            merge_value(&mut self.node, &k, v);
        }
        self.sources.push(source);
        Ok(())
    }

    /// The names of the layers, in order.
    pub fn source_names(&self) -> Vec<&str> {
        self.sources.iter().map(|s| s.name.as_str()).collect()
    }

    /// The node's own keys.
    pub fn node_keys(&self) -> Result<NodeKeys, ParamsError> {
        node_keys(&self.node, &self.label())
    }

    /// The merged robot config.
    pub fn robot_config(&self) -> Result<RobotConfig, ParamsError> {
        robot_config(&self.robot, &self.label())
    }

    /// The pipeline parameters of the merged robot config. A value out of its domain is
    /// reported against the layer that set it.
    pub fn follower_params(&self) -> Result<FollowerParams, ParamsError> {
        let label = self.label();
        match self.robot_config()?.to_params(&label) {
            Ok(p) => Ok(p),
            Err(merged) => {
                // Name the layer whose own value breaks the rule, when one does alone.
                for source in self.sources.iter().rev() {
                    let (robot, _) = source.split();
                    if let Ok(cfg) = robot_config(&robot, &source.name)
                        && let Err(e) = cfg.to_params(&source.name)
                    {
                        return Err(e.into());
                    }
                }
                Err(merged.into())
            }
        }
    }

    /// The gallery folder set by `recognition.gallery_dir`, if any.
    pub fn gallery_dir(&self) -> Option<PathBuf> {
        match self.robot.get("recognition")?.get("gallery_dir")? {
            Value::String(s) if !s.is_empty() => Some(PathBuf::from(s)),
            _ => None,
        }
    }

    fn label(&self) -> String {
        if self.sources.is_empty() {
            "the defaults".into()
        } else {
            self.source_names().join(" + ")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use footsteps::follower::Recognition;

    const FILE: &str = "
footsteps:
  ros__parameters:
    use_sim_time: true
    stale_after_s: 0.3
    limits:
      max_speed_m_s: 0.8
    following.follow_distance_m: 1.2
    mounting:
      robot_from_lidar: [0.2, 0.0, 0.0]
other_node:
  ros__parameters:
    limits:
      max_speed_m_s: 5.0
";

    #[test]
    fn the_shipped_robot_config_is_accepted_as_the_node_config() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/robot.toml");
        let mut p = Parameters::new();
        p.add(ParamSource::toml_file(&path).unwrap()).unwrap();
        assert_eq!(p.follower_params().unwrap(), FollowerParams::default());
    }

    #[test]
    fn a_parameters_file_maps_onto_the_robot_config_and_the_node_keys() {
        let mut p = Parameters::new();
        p.add(ParamSource::yaml_str(FILE, "robot.yaml", "/", "footsteps").unwrap())
            .unwrap();
        let params = p.follower_params().unwrap();
        assert_eq!(params.control.limits.v_max, 0.8);
        assert_eq!(params.control.speed.follow_distance_m, 1.2);
        assert_eq!(params.mounting.robot_from_lidar.x, 0.2);
        let keys = p.node_keys().unwrap();
        assert_eq!(keys.use_sim_time, Some(true));
        assert_eq!(keys.stale_after_s, Some(0.3));
        // -p goes on top; integers are accepted where a float is expected.
        p.add(ParamSource::param("limits.max_speed_m_s", "1").unwrap())
            .unwrap();
        assert_eq!(p.follower_params().unwrap().control.limits.v_max, 1.0);
        assert_eq!(
            p.source_names(),
            ["robot.yaml", "-p limits.max_speed_m_s:=1"]
        );
    }

    #[test]
    fn unknown_keys_wrong_types_and_bad_values_name_the_source_and_key() {
        let mut p = Parameters::new();
        let bad = "footsteps:\n  ros__parameters:\n    limits:\n      max_sped_m_s: 1.0\n";
        let err = p
            .add(ParamSource::yaml_str(bad, "robot.yaml", "/", "footsteps").unwrap())
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("robot.yaml") && err.contains("max_sped_m_s"),
            "{err}"
        );
        let err = p
            .add(ParamSource::param("limits.max_speed_m_s", "fast").unwrap())
            .unwrap_err()
            .to_string();
        assert!(err.contains("-p limits.max_speed_m_s:=fast"), "{err}");
        let err = p
            .add(ParamSource::param("stale_after", "0.3").unwrap())
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("stale_after") && err.contains("stale_after_s"),
            "{err}"
        );
        let err = p
            .add(ParamSource::param("use_sim_time", "1.5").unwrap())
            .unwrap_err()
            .to_string();
        assert!(err.contains("use_sim_time"), "{err}");
        p.add(ParamSource::param("limits.max_speed_m_s", "-2").unwrap())
            .unwrap();
        let err = p.follower_params().unwrap_err().to_string();
        assert!(
            err.contains("-p limits.max_speed_m_s:=-2")
                && err.contains("parameter `limits.max_speed_m_s` = -2")
                && !err.contains("[limits]"),
            "{err}"
        );
    }

    #[test]
    fn malformed_files_are_refused_with_their_position() {
        let err = ParamSource::yaml_str(
            "footsteps:\n  ros__parameters: [1\n",
            "a.yaml",
            "/",
            "footsteps",
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains("a.yaml") && err.contains("line"), "{err}");
        let err = ParamSource::yaml_str(
            "footsteps:\n  parameters:\n    a: 1\n",
            "b.yaml",
            "/",
            "footsteps",
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains("ros__parameters"), "{err}");
        let err = ParamSource::yaml_str(
            "someone_else:\n  ros__parameters:\n    a: 1\n",
            "c.yaml",
            "/",
            "footsteps",
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains("no section for node footsteps"), "{err}");
        let ok = ParamSource::yaml_str(
            "/**:\n  ros__parameters:\n    use_sim_time: true\n",
            "d.yaml",
            "/",
            "footsteps",
        )
        .unwrap();
        assert_eq!(ok.table["use_sim_time"], Value::Boolean(true));
        let err = ParamSource::yaml_str(
            "footsteps:\n  ros__parameters:\n    map:\n",
            "e.yaml",
            "/",
            "footsteps",
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains("`map` has no value"), "{err}");
    }

    #[test]
    fn the_shipped_parameters_file_is_complete_and_valid() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/footsteps.params.yaml");
        let mut p = Parameters::new();
        p.add(ParamSource::yaml_file(&path, "/", "footsteps").unwrap())
            .unwrap();
        let params = p.follower_params().unwrap();
        assert_eq!(params.control.limits.v_max, 1.0);
        assert_eq!(params.recognition, Recognition::Cnn);
        let keys = p.node_keys().unwrap();
        assert_eq!(keys.cmd_vel_stamped, Some(true));
        assert_eq!(keys.base_frame.as_deref(), Some("base_link"));
        assert_eq!(p.gallery_dir(), None);
    }

    #[test]
    fn relative_paths_resolve_against_the_file_that_names_them() {
        let dir = std::env::temp_dir().join(format!("footsteps-params-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("p.yaml");
        std::fs::write(
            &file,
            "footsteps:\n  ros__parameters:\n    map: maps/floor.yaml\n    recognition:\n      gallery_dir: gallery\n",
        )
        .unwrap();
        let mut p = Parameters::new();
        p.add(ParamSource::yaml_file(&file, "/", "footsteps").unwrap())
            .unwrap();
        assert_eq!(
            p.node_keys().unwrap().map,
            Some(dir.join("maps/floor.yaml").display().to_string())
        );
        assert_eq!(p.gallery_dir(), Some(dir.join("gallery")));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
