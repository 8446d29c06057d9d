//! The rendered camera: colour and aligned depth frames of the simulated world, for the
//! real detector, image trackers and re-identification network to run on.
//!
//! One 2D ray per image column is cast into the map (walls, active obstacles). Walls and
//! obstacles stand from the floor to `wall_height_m` (the ceiling), so each row of the
//! column sees the floor, the surface the ray hit or the ceiling, found from the row's 3D
//! ray. Surfaces carry real photographs (`textures/`), tiled in metres, and darken with
//! distance. Every person in view is then painted from far to near as their pinhole box
//! (the same box [`super::camera`]'s ideal detections use) filled with one of their real
//! appearance crops, masked to a body outline, column by column only where nothing of the
//! map is nearer. A person keeps the same crop for about `appearance_hold_s` (a pose
//! holds for a moment, and image trackers rely on it). Each frame gets an exposure
//! jitter and per-pixel sensor noise; the depth image holds each pixel's distance along
//! the optical axis with the camera's z²-growing noise, and 0 outside its range.
//!
//! Columns are cast as vertical planes through the camera's horizontal viewing
//! direction: exact for a level camera (every shipped scenario), an approximation for a
//! camera pitched down by `sensors.mounts.camera_pitch_down_rad`, whose columns lean.
//! Everything random comes from the camera's own seeded stream.

mod texture;

use crate::person::PersonId;
use crate::sensors::camera::{
    CameraModel, CameraScene, CameraTruth, ObservationLabel, ObservationSource,
};
use footsteps_core::{CameraFrame, DepthImage, Point2, RgbImage, Timestamp};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::Arc;
pub(crate) use texture::Textures;

/// What the simulated camera publishes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CameraOutput {
    /// The boxes an ideal person detector would report (`Message::People`).
    #[default]
    Boxes,
    /// Rendered colour and depth frames (`Message::Camera`), for the real detector.
    Images,
}

impl std::str::FromStr for CameraOutput {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "boxes" => Ok(Self::Boxes),
            "images" => Ok(Self::Images),
            other => Err(format!(
                "unknown camera output `{other}`: expected `boxes` or `images`"
            )),
        }
    }
}

/// Parameters of the rendered frames.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RenderParams {
    /// Height of walls and obstacles, which is also the ceiling's (m). Default 2.6.
    pub wall_height_m: f64,
    /// Standard deviation of the sensor noise on every colour channel (grey levels of
    /// 255). Default 3.
    pub pixel_noise: f64,
    /// Frame-to-frame exposure change: the frame's brightness is scaled by a factor
    /// uniform in 1 ± this. Default 0.05.
    pub exposure_jitter: f64,
    /// Mean time a person keeps the same appearance crop (s); each hold lasts between
    /// half and one and a half times this. Default 1.
    pub appearance_hold_s: f64,
    /// Farthest surface drawn (m); beyond it the ray sees a dark distance. Default 30.
    pub max_range_m: f64,
    /// Contrast of the surface photographs about their mean, 0 (flat) to 1 (the bare
    /// photograph). Default 0.4: the look of painted brick and a worn floor indoors; 1
    /// gives raw brick and gravel, a cluttered background for the detector
    /// (docs/EVALUATION.md measures both).
    pub texture_contrast: f64,
}

impl Default for RenderParams {
    fn default() -> Self {
        Self {
            wall_height_m: 2.6,
            pixel_noise: 3.0,
            exposure_jitter: 0.05,
            appearance_hold_s: 1.0,
            max_range_m: 30.0,
            texture_contrast: 0.4,
        }
    }
}

impl RenderParams {
    /// The first parameter outside its domain, with its value.
    pub fn validate(&self) -> Result<(), (&'static str, f64)> {
        let positive = [
            ("wall_height_m", self.wall_height_m),
            ("appearance_hold_s", self.appearance_hold_s),
            ("max_range_m", self.max_range_m),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err((name, v));
            }
        }
        if !(self.pixel_noise.is_finite() && (0.0..=64.0).contains(&self.pixel_noise)) {
            return Err(("pixel_noise", self.pixel_noise));
        }
        if !(self.exposure_jitter.is_finite() && (0.0..0.9).contains(&self.exposure_jitter)) {
            return Err(("exposure_jitter", self.exposure_jitter));
        }
        if !(self.texture_contrast.is_finite() && (0.0..=1.0).contains(&self.texture_contrast)) {
            return Err(("texture_contrast", self.texture_contrast));
        }
        Ok(())
    }
}

/// Size of the table of standard normal samples the sensor noise reads from.
const NOISE_TABLE_LEN: usize = 1 << 17;

/// Tile sizes (m): how much of a surface one photograph covers.
const WALL_TILE_M: f64 = 1.5;
const FLOOR_TILE_M: f64 = 1.2;
const OBSTACLE_TILE_M: f64 = 0.8;

/// Colour tints of the grey photographs (linear factors per channel).
const WALL_TINT: [f64; 3] = [1.0, 0.66, 0.52];
const FLOOR_TINT: [f64; 3] = [0.62, 0.6, 0.56];
const OBSTACLE_TINT: [f64; 3] = [0.55, 0.66, 0.78];
const CEILING_RGB: [f64; 3] = [212.0, 210.0, 200.0];
const FAR_RGB: [f64; 3] = [28.0, 28.0, 32.0];

/// What one column's ray met first.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Surface {
    /// Nothing within `max_range_m`.
    Nothing,
    /// A wall, with the texture's horizontal coordinate (m).
    Wall { along_m: f64 },
    /// An obstacle, with the texture's horizontal coordinate (m).
    Obstacle { along_m: f64 },
}

/// One column's ray: its horizontal direction in ⟨W⟩ and what it met.
#[derive(Debug, Clone, Copy)]
struct ColumnHit {
    /// Horizontal distance to the surface (m); infinite for [`Surface::Nothing`].
    distance_m: f64,
    surface: Surface,
}

/// A person's crop held for a while.
#[derive(Debug, Clone)]
struct HeldCrop {
    index: usize,
    until_ns: i64,
}

/// Draws rendered frames; owned by the camera model, which holds the crops and the RNG.
#[derive(Debug, Clone)]
pub(crate) struct FrameRenderer {
    params: RenderParams,
    textures: Textures,
    noise: Vec<f32>,
    held: BTreeMap<PersonId, HeldCrop>,
    /// Two-tone figures for people without crops, made on first sight.
    plain: BTreeMap<PersonId, Arc<RgbImage>>,
    columns: Vec<ColumnHit>,
}

impl FrameRenderer {
    pub(crate) fn new(params: RenderParams, textures: Textures, rng: &mut ChaCha8Rng) -> Self {
        use rand_distr::Distribution;
        let noise = (0..NOISE_TABLE_LEN)
            .map(|_| {
                let z: f64 = rand_distr::StandardNormal.sample(rng);
                z as f32
            })
            .collect();
        Self {
            textures: textures.with_contrast(params.texture_contrast),
            params,
            noise,
            held: BTreeMap::new(),
            plain: BTreeMap::new(),
            columns: Vec::new(),
        }
    }

    /// Casts one column's ray against the map and the active obstacles.
    fn cast_column(&self, scene: &CameraScene<'_>, origin: Point2, dir: Point2) -> ColumnHit {
        let max = self.params.max_range_m;
        let mut best = ColumnHit {
            distance_m: f64::INFINITY,
            surface: Surface::Nothing,
        };
        if let Some(t) = scene.map.cast_ray(origin, dir, max) {
            let hit = origin + dir * t;
            // x + y runs along every axis-aligned wall and is continuous round corners.
            best = ColumnHit {
                distance_m: t,
                surface: Surface::Wall {
                    along_m: hit.x + hit.y,
                },
            };
        }
        for s in scene.obstacle_segments {
            if let Some(t) = s.ray_hit(origin, dir).filter(|&t| t < best.distance_m) {
                best = ColumnHit {
                    distance_m: t,
                    surface: Surface::Obstacle {
                        along_m: (origin + dir * t).distance(s.a),
                    },
                };
            }
        }
        for c in scene.obstacle_circles {
            if let Some(t) = c.ray_hit(origin, dir).filter(|&t| t < best.distance_m) {
                let p = origin + dir * t - c.centre;
                best = ColumnHit {
                    distance_m: t,
                    surface: Surface::Obstacle {
                        along_m: p.y.atan2(p.x) * c.radius_m,
                    },
                };
            }
        }
        best
    }

    /// The crop person `id` shows in this frame.
    fn crop_for(
        &mut self,
        id: PersonId,
        crops: Option<&Vec<Arc<RgbImage>>>,
        now_ns: i64,
        rng: &mut ChaCha8Rng,
    ) -> Arc<RgbImage> {
        match crops.filter(|c| !c.is_empty()) {
            Some(crops) => {
                let hold_ns = (self.params.appearance_hold_s * 1e9) as i64;
                let held = self.held.entry(id).or_insert(HeldCrop {
                    index: 0,
                    until_ns: i64::MIN,
                });
                if now_ns >= held.until_ns {
                    held.index = rng.random_range(0..crops.len());
                    held.until_ns = now_ns + (hold_ns as f64 * rng.random_range(0.5..1.5)) as i64;
                }
                crops[held.index.min(crops.len() - 1)].clone()
            }
            None => self
                .plain
                .entry(id)
                .or_insert_with(|| Arc::new(plain_figure(id)))
                .clone(),
        }
    }
}

/// A person without crops: a shirt and trousers in colours drawn from their id.
fn plain_figure(id: PersonId) -> RgbImage {
    let mut h = u64::from(id.0).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03;
    let mut next = || {
        h ^= h >> 29;
        h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
        (h >> 56) as u8
    };
    let shirt = [next(), next(), next()];
    let trousers = [next() / 2, next() / 2, next() / 2];
    let skin = [200, 160, 130];
    RgbImage::from_fn(32, 96, |_, y| {
        image::Rgb(if y < 14 {
            skin
        } else if y < 50 {
            shirt
        } else {
            trousers
        })
    })
}

/// A standing body's half width across its box (0..1 of the box width) at the height
/// `y` (0 at the head's top, 1 at the feet): head, neck, shoulders, hips, legs, feet.
const BODY_PROFILE: [(f64, f64); 8] = [
    (0.0, 0.12),
    (0.06, 0.2),
    (0.13, 0.18),
    (0.18, 0.46),
    (0.5, 0.44),
    (0.58, 0.38),
    (0.95, 0.34),
    (1.0, 0.36),
];

/// How much of the crop covers the normalised point (`x`, `y`) of a person's box (0..1
/// across and down): 1 inside the body's outline, 0 outside, blending over `feather`
/// (in box widths) so that the outline is not a staircase of pixels.
#[inline]
fn body_alpha(x: f64, y: f64, feather: f64) -> f64 {
    let i = BODY_PROFILE
        .iter()
        .position(|&(py, _)| py >= y)
        .unwrap_or(BODY_PROFILE.len() - 1)
        .max(1);
    let ((y0, w0), (y1, w1)) = (BODY_PROFILE[i - 1], BODY_PROFILE[i]);
    let f = ((y - y0) / (y1 - y0).max(1e-9)).clamp(0.0, 1.0);
    let half_width = w0 + f * (w1 - w0);
    ((half_width - (x - 0.5).abs()) / feather.max(1e-9) + 0.5).clamp(0.0, 1.0)
}

/// The crop's colour at continuous pixel coordinates (`x_px`, `y_px`), bilinearly
/// interpolated: a crop enlarged to a near person's box is smooth, as a camera sees them.
#[inline]
fn sample_bilinear(crop: &RgbImage, x_px: f64, y_px: f64) -> [f64; 3] {
    let (w, h) = (crop.width() as f64, crop.height() as f64);
    let x = (x_px - 0.5).clamp(0.0, w - 1.0);
    let y = (y_px - 0.5).clamp(0.0, h - 1.0);
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let (x0, y0) = (x0 as u32, y0 as u32);
    let x1 = (x0 + 1).min(crop.width() - 1);
    let y1 = (y0 + 1).min(crop.height() - 1);
    let (a, b) = (crop.get_pixel(x0, y0).0, crop.get_pixel(x1, y0).0);
    let (c, d) = (crop.get_pixel(x0, y1).0, crop.get_pixel(x1, y1).0);
    let mut out = [0.0; 3];
    for (k, o) in out.iter_mut().enumerate() {
        let top = a[k] as f64 * (1.0 - fx) + b[k] as f64 * fx;
        let bottom = c[k] as f64 * (1.0 - fx) + d[k] as f64 * fx;
        *o = top * (1.0 - fy) + bottom * fy;
    }
    out
}

/// A column's horizontal direction and, for each row, the 3D ray's parts: see
/// [`FrameRenderer`]'s module docs.
struct CameraRays {
    /// Camera centre on the floor plane (m, ⟨W⟩) and its height (m).
    centre: Point2,
    height_m: f64,
    /// World-frame images of the optical x, y and z axes.
    axis_x: [f64; 3],
    axis_y: [f64; 3],
    axis_z: [f64; 3],
}

impl CameraRays {
    /// The world-frame direction of the ray through optical-frame (a, b, 1).
    #[inline]
    fn ray(&self, a: f64, b: f64) -> [f64; 3] {
        [
            a * self.axis_x[0] + b * self.axis_y[0] + self.axis_z[0],
            a * self.axis_x[1] + b * self.axis_y[1] + self.axis_z[1],
            a * self.axis_x[2] + b * self.axis_y[2] + self.axis_z[2],
        ]
    }
}

impl CameraModel {
    /// One rendered frame with the truth of every person it shows.
    pub(crate) fn render(
        &mut self,
        stamp: Timestamp,
        scene: &CameraScene<'_>,
    ) -> (CameraFrame, CameraTruth) {
        let k = self.intrinsics;
        let (w, h) = (k.width_px as usize, k.height_px as usize);
        let Some(mut renderer) = self.renderer.take() else {
            // A camera built for boxes renders nothing; the simulator never asks it to.
            let frame = CameraFrame {
                stamp,
                rgb: RgbImage::new(k.width_px, k.height_px),
                depth: DepthImage {
                    width_px: k.width_px,
                    height_px: k.height_px,
                    depth_m: vec![0.0; w * h],
                },
                intrinsics: k,
            };
            let truth = self.truth(stamp, scene);
            return (frame, truth);
        };
        let rays = camera_rays(scene);
        let p = renderer.params.clone();
        let exposure = 1.0 + self.rng.random_range(-1.0..=1.0) * p.exposure_jitter;
        // Background: one ray per column, then every row of it.
        renderer.columns.clear();
        for u in 0..w {
            let a = (u as f64 + 0.5 - k.cx) / k.fx;
            let r = rays.ray(a, 0.0);
            let norm = r[0].hypot(r[1]).max(1e-12);
            let dir = Point2::new(r[0] / norm, r[1] / norm);
            let hit = renderer.cast_column(scene, rays.centre, dir);
            renderer.columns.push(hit);
        }
        let mut rgb = vec![0u8; w * h * 3];
        let mut depth = vec![0.0f32; w * h];
        let wall_h = p.wall_height_m;
        for v in 0..h {
            let b = (v as f64 + 0.5 - k.cy) / k.fy;
            for u in 0..w {
                let a = (u as f64 + 0.5 - k.cx) / k.fx;
                let r = rays.ray(a, b);
                let horizontal = r[0].hypot(r[1]).max(1e-12);
                let hit = renderer.columns[u];
                // λ: the ray's parameter where it reaches the surface; the optical
                // frame's z of r is 1, so λ is also the depth along the optical axis.
                let lambda_wall = hit.distance_m / horizontal;
                let z_at_wall = rays.height_m + lambda_wall * r[2];
                let (colour, lambda) =
                    if hit.distance_m.is_finite() && (0.0..=wall_h).contains(&z_at_wall) {
                        let (tex, tint, tile, along) = match hit.surface {
                            Surface::Wall { along_m } => {
                                (&renderer.textures.wall, WALL_TINT, WALL_TILE_M, along_m)
                            }
                            Surface::Obstacle { along_m } => (
                                &renderer.textures.obstacle,
                                OBSTACLE_TINT,
                                OBSTACLE_TILE_M,
                                along_m,
                            ),
                            // A finite distance always comes with a surface.
                            Surface::Nothing => (
                                &renderer.textures.obstacle,
                                OBSTACLE_TINT,
                                OBSTACLE_TILE_M,
                                0.0,
                            ),
                        };
                        // scikit-image's brick photograph is turned a quarter: its courses
                        // run down the image, so the wall reads it across.
                        let g = match hit.surface {
                            Surface::Wall { .. } => tex.at(z_at_wall, along, tile),
                            _ => tex.at(along, z_at_wall, tile),
                        } as f64;
                        (tint.map(|t| t * g), lambda_wall)
                    } else if r[2] < 0.0 && !(hit.distance_m.is_finite() && z_at_wall > wall_h) {
                        let lambda_floor = -rays.height_m / r[2];
                        if lambda_floor * horizontal > p.max_range_m {
                            (FAR_RGB, f64::INFINITY)
                        } else {
                            let x = rays.centre.x + lambda_floor * r[0];
                            let y = rays.centre.y + lambda_floor * r[1];
                            let g = renderer.textures.floor.at(x, y, FLOOR_TILE_M) as f64;
                            (FLOOR_TINT.map(|t| t * g), lambda_floor)
                        }
                    } else if r[2] > 0.0 {
                        let lambda_ceiling = (wall_h - rays.height_m) / r[2];
                        if lambda_ceiling * horizontal > p.max_range_m {
                            (FAR_RGB, f64::INFINITY)
                        } else {
                            (CEILING_RGB, lambda_ceiling)
                        }
                    } else {
                        (FAR_RGB, f64::INFINITY)
                    };
                let shade = if lambda.is_finite() {
                    0.35 + 0.65 * (-lambda / 12.0).exp()
                } else {
                    1.0
                };
                let i = v * w + u;
                for c in 0..3 {
                    rgb[3 * i + c] = (colour[c] * shade).clamp(0.0, 255.0) as u8;
                }
                depth[i] = if lambda.is_finite() {
                    lambda as f32
                } else {
                    0.0
                };
            }
        }
        self.paint_people(&mut renderer, scene, stamp, &mut rgb, &mut depth);
        self.add_noise(&renderer, exposure, &mut rgb, &mut depth);
        self.renderer = Some(renderer);
        let frame = CameraFrame {
            stamp,
            rgb: RgbImage::from_raw(k.width_px, k.height_px, rgb)
                .unwrap_or_else(|| RgbImage::new(k.width_px, k.height_px)),
            depth: DepthImage {
                width_px: k.width_px,
                height_px: k.height_px,
                depth_m: depth,
            },
            intrinsics: k,
        };
        let truth = self.truth(stamp, scene);
        (frame, truth)
    }

    /// Paints every person in view from far to near where no wall or obstacle is nearer.
    fn paint_people(
        &mut self,
        renderer: &mut FrameRenderer,
        scene: &CameraScene<'_>,
        stamp: Timestamp,
        rgb: &mut [u8],
        depth: &mut [f32],
    ) {
        let k = self.intrinsics;
        let (w, h) = (k.width_px as usize, k.height_px as usize);
        let cam = scene.camera_in_world;
        let rays = camera_rays(scene);
        let mut order: Vec<(usize, f64)> = scene
            .people
            .iter()
            .enumerate()
            .map(|(i, p)| (i, p.body.distance(cam)))
            .collect();
        order.sort_by(|a, b| b.1.total_cmp(&a.1));
        for (i, _) in order {
            let Some(s) = self.silhouette(scene, i) else {
                continue;
            };
            let person = &scene.people[i];
            let crop = renderer.crop_for(
                person.id,
                self.crops.get(&person.id),
                stamp.nanos(),
                &mut self.rng,
            );
            let (cw, ch) = (crop.width() as f64, crop.height() as f64);
            let box_h = (s.v_bottom - s.v_top).max(1e-9);
            // The crop keeps its own proportions, centred on the body: a re-id crop frames
            // the person with a margin, so squeezing it to the body's width would make
            // them thin.
            let box_w = (s.u1 - s.u0).max(box_h * cw / ch).max(1e-9);
            let painted_u0 = 0.5 * (s.u0 + s.u1) - 0.5 * box_w;
            let u_first = painted_u0.max(0.0).floor() as usize;
            let u_last = ((painted_u0 + box_w).ceil().max(0.0) as usize).min(w);
            let v_first = s.v_top.max(0.0).floor() as usize;
            let v_last = (s.v_bottom.ceil().max(0.0) as usize).min(h);
            if u_first >= u_last || v_first >= v_last {
                continue;
            }
            let shade = 0.55 + 0.45 * (-s.depth_m / 12.0).exp();
            let to_body = person.body - cam;
            for u in u_first..u_last {
                let a = (u as f64 + 0.5 - k.cx) / k.fx;
                let r = rays.ray(a, 0.0);
                let norm = r[0].hypot(r[1]).max(1e-12);
                let along = (to_body.x * r[0] + to_body.y * r[1]) / norm - person.body_radius_m;
                if along >= renderer.columns[u].distance_m {
                    continue;
                }
                let x = (u as f64 + 0.5 - painted_u0) / box_w;
                if !(0.0..1.0).contains(&x) {
                    continue;
                }
                let feather = 1.5 / box_w;
                for v in v_first..v_last {
                    let y = (v as f64 + 0.5 - s.v_top) / box_h;
                    if !(0.0..1.0).contains(&y) {
                        continue;
                    }
                    let alpha = body_alpha(x, y, feather);
                    if alpha <= 0.0 {
                        continue;
                    }
                    let px = sample_bilinear(&crop, x * cw, y * ch);
                    let i = v * w + u;
                    for c in 0..3 {
                        let under = rgb[3 * i + c] as f64;
                        let over = px[c] * shade;
                        rgb[3 * i + c] = (under + alpha * (over - under)).clamp(0.0, 255.0) as u8;
                    }
                    if alpha < 0.5 {
                        continue;
                    }
                    depth[i] = s.depth_m as f32;
                }
            }
        }
    }

    /// Exposure, sensor noise and the depth camera's noise and range.
    fn add_noise(
        &mut self,
        renderer: &FrameRenderer,
        exposure: f64,
        rgb: &mut [u8],
        depth: &mut [f32],
    ) {
        let p = &self.params;
        let noise = &renderer.noise;
        let mask = NOISE_TABLE_LEN - 1;
        let sigma = renderer.params.pixel_noise as f32;
        let gain = exposure as f32;
        let mut at = self.rng.random_range(0..NOISE_TABLE_LEN);
        // A stride coprime with the table's length walks all of it before repeating.
        let stride = 2 * self.rng.random_range(0..NOISE_TABLE_LEN / 2) + 1;
        for c in rgb.iter_mut() {
            let n = noise[at & mask];
            at = at.wrapping_add(stride);
            *c = (*c as f32 * gain + sigma * n).clamp(0.0, 255.0) as u8;
        }
        let (lo, hi) = (p.depth_min_m as f32, p.depth_max_m as f32);
        let (base, quad) = (p.depth_noise_base_m as f32, p.depth_noise_per_m2 as f32);
        for d in depth.iter_mut() {
            let n = noise[at & mask];
            at = at.wrapping_add(stride);
            let z = *d;
            let noisy = z + (base + quad * z * z) * n;
            *d = if z > 0.0 && (lo..=hi).contains(&noisy) {
                noisy
            } else {
                0.0
            };
        }
    }

    /// The truth of a rendered frame: every person whose box shows, with how much of them.
    fn truth(&self, stamp: Timestamp, scene: &CameraScene<'_>) -> CameraTruth {
        let mut labels = Vec::new();
        let mut missed = Vec::new();
        for (i, person) in scene.people.iter().enumerate() {
            let Some(proj) = self.project(scene, i) else {
                continue;
            };
            if !proj.in_image {
                continue;
            }
            if proj.visible_fraction > 0.0 && proj.bbox.is_valid() {
                labels.push(ObservationLabel {
                    source: ObservationSource::Person(person.id),
                    true_box: proj.bbox,
                    visible_fraction: proj.visible_fraction,
                    true_depth_m: proj.depth_m,
                });
            } else {
                missed.push(person.id);
            }
        }
        missed.sort();
        CameraTruth {
            stamp,
            labels,
            missed,
        }
    }
}

/// The camera's centre, height and axes in ⟨W⟩.
fn camera_rays(scene: &CameraScene<'_>) -> CameraRays {
    let world_from_lidar = scene.lidar_from_world.inverse();
    let (sin, cos) = world_from_lidar.theta.sin_cos();
    let r = scene.lidar_from_camera.rotation;
    let column = |j: usize| {
        let (x, y, z) = (r[0][j], r[1][j], r[2][j]);
        [cos * x - sin * y, sin * x + cos * y, z]
    };
    CameraRays {
        centre: scene.camera_in_world,
        height_m: scene.lidar_height_m + scene.lidar_from_camera.translation[2],
        axis_x: column(0),
        axis_y: column(1),
        axis_z: column(2),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::geometry::Segment;
    use crate::map::SimMap;
    use crate::person::PersonTruth;
    use crate::sensors::SensorMounts;
    use crate::sensors::camera::CameraParams;
    use footsteps_core::Pose2;
    use rand::SeedableRng;

    /// A noise-free camera whose leader wears a plain red crop.
    fn camera() -> CameraModel {
        let params = CameraParams {
            output: CameraOutput::Images,
            depth_noise_base_m: 0.0,
            depth_noise_per_m2: 0.0,
            render: RenderParams {
                pixel_noise: 0.0,
                exposure_jitter: 0.0,
                ..RenderParams::default()
            },
            ..CameraParams::default()
        };
        let red = Arc::new(RgbImage::from_pixel(40, 120, image::Rgb([250, 10, 10])));
        let crops = BTreeMap::from([(PersonId::LEADER, vec![red])]);
        CameraModel::new(params, ChaCha8Rng::seed_from_u64(1), crops, Vec::new())
            .render_with(Textures::builtin().unwrap())
    }

    fn person_at(x: f64, y: f64) -> PersonTruth {
        PersonTruth {
            id: PersonId::LEADER,
            pose: Pose2::new(x, y, 0.0),
            speed_m_s: 0.0,
            velocity: Point2::new(0.0, 0.0),
            body: Point2::new(x, y),
            legs: [Point2::new(x, y + 0.1), Point2::new(x, y - 0.1)],
            body_radius_m: 0.2,
            leg_radius_m: 0.06,
            height_m: 1.75,
        }
    }

    /// The robot at the origin facing +x (the camera 0.2 m ahead of it, 1 m up) before a
    /// wall across the view at x = 6, plus `walls`.
    fn render(people: &[PersonTruth], walls: &[Segment]) -> (CameraFrame, CameraTruth) {
        let mut segments = vec![Segment::new(Point2::new(6.0, -8.0), Point2::new(6.0, 8.0))];
        segments.extend_from_slice(walls);
        let map = SimMap::from_segments("test", segments);
        let mounts = SensorMounts::default();
        let scene = CameraScene::new(Pose2::new(0.0, 0.0, 0.0), &mounts, people, &map, &[], &[]);
        camera().render(Timestamp::ZERO, &scene)
    }

    fn depth_at(frame: &CameraFrame, u: u32, v: u32) -> f64 {
        frame.depth.depth_m[(v * frame.depth.width_px + u) as usize] as f64
    }

    #[test]
    fn walls_floor_and_ceiling_sit_at_their_distances_along_the_optical_axis() {
        let (frame, _) = render(&[], &[]);
        let k = frame.intrinsics;
        // The wall straight ahead: 6 m from the robot, 5.8 m from the camera.
        assert!((depth_at(&frame, 320, 240) - 5.8).abs() < 1e-3);
        // A floor row: the camera 1 m up sees the floor at depth h·fy / (v − cy).
        let b = (400.5 - k.cy) / k.fy;
        assert!((depth_at(&frame, 320, 400) - 1.0 / b).abs() < 1e-3);
        // A ceiling row: 1.6 m above the camera.
        let b = (10.5 - k.cy) / k.fy;
        assert!((depth_at(&frame, 320, 10) - 1.6 / -b).abs() < 1e-3);
    }

    #[test]
    fn a_person_shows_their_crop_at_their_depth_in_their_true_box() {
        let (frame, truth) = render(&[person_at(3.2, 0.0)], &[]);
        let label = truth.labels[0];
        assert!(label.visible_fraction > 0.99);
        let b = label.true_box;
        let (u, v) = ((b.x + 0.5 * b.w) as u32, (b.y + 0.4 * b.h) as u32);
        let px = frame.rgb.get_pixel(u, v).0;
        assert!(px[0] > 180 && px[1] < 40 && px[2] < 40, "{px:?}");
        assert!((depth_at(&frame, u, v) - 2.8).abs() < 1e-3);
        assert!((depth_at(&frame, (b.x + b.w + 20.0) as u32, v) - 5.8).abs() < 0.1);
    }

    #[test]
    fn a_nearer_wall_hides_the_part_of_a_person_behind_it() {
        // A wall stub at x = 2 covering y ∈ [0, 1]: the person's left half (image left).
        let stub = Segment::new(Point2::new(2.0, 0.0), Point2::new(2.0, 1.0));
        let (frame, truth) = render(&[person_at(3.2, 0.0)], &[stub]);
        let label = truth.labels[0];
        assert!((0.35..0.65).contains(&label.visible_fraction), "{label:?}");
        let b = label.true_box;
        let v = (b.y + 0.4 * b.h) as u32;
        // The visible box is the right half; the left of the whole body shows the stub.
        let hidden_u = (b.x - 0.3 * b.w) as u32;
        assert!((depth_at(&frame, hidden_u, v) - 1.8).abs() < 0.05);
        let seen_u = (b.x + 0.5 * b.w) as u32;
        assert!((depth_at(&frame, seen_u, v) - 2.8).abs() < 1e-3);
        assert!(frame.rgb.get_pixel(seen_u, v).0[0] > 180);
    }

    #[test]
    fn the_body_outline_is_narrow_at_the_head_and_full_at_the_shoulders() {
        assert_eq!(body_alpha(0.5, 0.05, 0.01), 1.0);
        assert_eq!(body_alpha(0.1, 0.05, 0.01), 0.0);
        assert_eq!(body_alpha(0.1, 0.3, 0.01), 1.0);
        let edge = body_alpha(0.5 + 0.44, 0.5, 0.02);
        assert!((0.0..1.0).contains(&edge) && edge > 0.0, "{edge}");
    }

    #[test]
    fn every_render_parameter_is_checked() {
        assert!(RenderParams::default().validate().is_ok());
        let bad = [
            RenderParams {
                wall_height_m: 0.0,
                ..RenderParams::default()
            },
            RenderParams {
                pixel_noise: -1.0,
                ..RenderParams::default()
            },
            RenderParams {
                exposure_jitter: 0.95,
                ..RenderParams::default()
            },
            RenderParams {
                appearance_hold_s: f64::INFINITY,
                ..RenderParams::default()
            },
            RenderParams {
                max_range_m: f64::NAN,
                ..RenderParams::default()
            },
            RenderParams {
                texture_contrast: -0.1,
                ..RenderParams::default()
            },
        ];
        for p in bad {
            assert!(p.validate().is_err(), "{p:?}");
        }
    }
}
