//! ROS map_server maps: a YAML description next to a PGM image.
//!
//! The YAML holds `image`, `resolution`, `origin: [x, y, yaw]`, `negate`,
//! `occupied_thresh`, `free_thresh` and optionally `mode` (only `trinary`, the default).
//! A pixel's occupancy probability is `(255 − value) / 255` (inverted when `negate: 1`);
//! above `occupied_thresh` it is occupied (100), below `free_thresh` free (0), otherwise
//! unknown (−1). The image's top row is the grid's last row.

use crate::error::{SimError, check_finite, check_positive};
use footsteps_core::{OccupancyGrid, Pose2};
use std::collections::BTreeMap;
use std::path::Path;

const KNOWN_KEYS: [&str; 7] = [
    "image",
    "resolution",
    "origin",
    "negate",
    "occupied_thresh",
    "free_thresh",
    "mode",
];

/// What a map_server map is, for errors about a file that is not one.
const EXPECTED: &str = "a ROS map_server map is a YAML file of `key: value` lines \
     (image, resolution, origin, negate, occupied_thresh, free_thresh) beside its PGM image";

/// Loads a ROS map_server map from its YAML file (the image path is relative to it).
pub fn load_ros_map(yaml_path: &Path) -> Result<OccupancyGrid, SimError> {
    let is_toml = yaml_path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    if is_toml {
        // footsteps' own wall-polygon maps are TOML; people reach for them first.
        let yaml = yaml_path.with_extension("yaml");
        let hint = if yaml.is_file() {
            format!("; {} is one", yaml.display())
        } else {
            String::new()
        };
        return Err(SimError::Parse {
            file: yaml_path.into(),
            message: format!(
                "is TOML (a footsteps wall map?), not a ROS map_server map; {EXPECTED}{hint}"
            ),
        });
    }
    let text = std::fs::read_to_string(yaml_path).map_err(|e| SimError::io(yaml_path, e))?;
    let keys = parse_flat_yaml(&text, yaml_path)?;
    let get = |key: &str| {
        keys.get(key).ok_or_else(|| {
            SimError::invalid(yaml_path, key, "<missing>", "required by map_server maps")
        })
    };
    let number = |key: &str| -> Result<f64, SimError> {
        let raw = get(key)?;
        let v: f64 = raw
            .parse()
            .map_err(|_| SimError::invalid(yaml_path, key, raw, "expected a number"))?;
        check_finite(yaml_path, key, v)
    };
    let image = get("image")?
        .trim_matches(|c| c == '"' || c == '\'')
        .to_string();
    let resolution = check_positive(yaml_path, "resolution", number("resolution")?)?;
    let (finest, coarsest) = super::MAP_RESOLUTION_RANGE_M;
    if !(finest..=coarsest).contains(&resolution) {
        return Err(SimError::invalid(
            yaml_path,
            "resolution",
            resolution,
            "must be from 0.001 to 1 m per cell (MAP_RESOLUTION_RANGE_M)",
        ));
    }
    let origin_raw = get("origin")?;
    let origin: Vec<f64> = origin_raw
        .trim()
        .strip_prefix('[')
        .and_then(|s| s.strip_suffix(']'))
        .map(|s| {
            s.split(',')
                .map(|v| v.trim().parse::<f64>())
                .collect::<Result<Vec<_>, _>>()
        })
        .and_then(Result::ok)
        .filter(|v| v.len() == 3 && v.iter().all(|x| x.is_finite()))
        .ok_or_else(|| {
            SimError::invalid(
                yaml_path,
                "origin",
                origin_raw,
                "expected [x, y, yaw] with finite numbers",
            )
        })?;
    if origin[0].abs().max(origin[1].abs()) > super::MAX_MAP_COORDINATE_M {
        return Err(SimError::invalid(
            yaml_path,
            "origin",
            origin_raw,
            "must lie within ±10 km (MAX_MAP_COORDINATE_M)",
        ));
    }
    let negate = match keys.get("negate").map(String::as_str) {
        None | Some("0") | Some("false") => false,
        Some("1") | Some("true") => true,
        Some(other) => {
            return Err(SimError::invalid(
                yaml_path,
                "negate",
                other,
                "expected 0 or 1",
            ));
        }
    };
    let occupied = number("occupied_thresh")?;
    let free = number("free_thresh")?;
    if !(0.0..=1.0).contains(&free) || !(0.0..=1.0).contains(&occupied) || free > occupied {
        return Err(SimError::invalid(
            yaml_path,
            "free_thresh",
            free,
            "thresholds must lie in [0, 1] with free_thresh <= occupied_thresh",
        ));
    }
    if let Some(mode) = keys.get("mode")
        && mode != "trinary"
    {
        return Err(SimError::invalid(
            yaml_path,
            "mode",
            mode,
            "only the trinary mode is supported",
        ));
    }
    let image_path = yaml_path.parent().unwrap_or(Path::new(".")).join(&image);
    let bytes = std::fs::read(&image_path).map_err(|e| SimError::io(&image_path, e))?;
    let img = footsteps_core::image_decode::decode_bounded(&bytes)
        .map_err(|e| SimError::Parse {
            file: image_path.clone(),
            message: e.to_string(),
        })?
        .to_luma8();
    let (width, height) = img.dimensions();
    if width == 0 || height == 0 {
        return Err(SimError::invalid(
            &image_path,
            "image",
            format!("{width}x{height}"),
            "the map image is empty",
        ));
    }
    let span_m = width.max(height) as f64 * resolution;
    if span_m > 2.0 * super::MAX_MAP_COORDINATE_M {
        return Err(SimError::invalid(
            yaml_path,
            "resolution",
            resolution,
            "the map would span more than 20 km (2 × MAX_MAP_COORDINATE_M) at this resolution",
        ));
    }
    let mut cells = vec![-1i8; width as usize * height as usize];
    for (u, v, pixel) in img.enumerate_pixels() {
        let value = pixel.0[0] as f64;
        let p = if negate {
            value / 255.0
        } else {
            (255.0 - value) / 255.0
        };
        let cell = if p > occupied {
            100
        } else if p < free {
            0
        } else {
            -1
        };
        let iy = height - 1 - v;
        cells[iy as usize * width as usize + u as usize] = cell;
    }
    OccupancyGrid::new(
        resolution,
        Pose2::new(origin[0], origin[1], origin[2]),
        width,
        height,
        cells,
    )
    .map_err(|e| SimError::invalid(yaml_path, "image", e, "inconsistent grid"))
}

/// Writes a grid as a map_server map: `<stem>.yaml` and `<stem>.pgm` in `dir`.
/// Occupied cells become black (0), free ones near-white (254), unknown grey (205).
pub fn write_ros_map(grid: &OccupancyGrid, dir: &Path, stem: &str) -> Result<(), SimError> {
    let pgm_name = format!("{stem}.pgm");
    let pgm_path = dir.join(&pgm_name);
    let mut bytes = format!("P5\n{} {}\n255\n", grid.width, grid.height).into_bytes();
    for row in (0..grid.height).rev() {
        for ix in 0..grid.width {
            let v = grid.value(ix, row);
            bytes.push(if v < 0 {
                205
            } else if v >= footsteps_core::OCCUPIED_THRESHOLD {
                0
            } else {
                254
            });
        }
    }
    std::fs::write(&pgm_path, bytes).map_err(|e| SimError::io(&pgm_path, e))?;
    let o = grid.world_from_grid;
    let yaml = format!(
        "image: {pgm_name}\nresolution: {}\norigin: [{}, {}, {}]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
        grid.resolution_m, o.x, o.y, o.theta
    );
    let yaml_path = dir.join(format!("{stem}.yaml"));
    std::fs::write(&yaml_path, yaml).map_err(|e| SimError::io(&yaml_path, e))
}

/// Parses the flat `key: value` YAML that map_server writes; rejects unknown keys.
fn parse_flat_yaml(text: &str, file: &Path) -> Result<BTreeMap<String, String>, SimError> {
    let mut keys = BTreeMap::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let Some((key, value)) = line.split_once(':') else {
            return Err(SimError::Parse {
                file: file.into(),
                message: format!(
                    "line {} is `{line}`, not `key: value`: not a map_server map; {EXPECTED}",
                    n + 1
                ),
            });
        };
        let key = key.trim();
        if !KNOWN_KEYS.contains(&key) {
            return Err(SimError::invalid(
                file,
                key,
                value.trim(),
                format!("unknown map_server key (known: {})", KNOWN_KEYS.join(", ")),
            ));
        }
        keys.insert(key.to_string(), value.trim().to_string());
    }
    Ok(keys)
}
