//! A RealSense-D435-like RGB-D camera with a person detector on top: it emits the
//! [`PersonObservations`] a detector would, computed from geometry instead of pixels.
//!
//! Each person is a vertical cylinder (`body_radius_m`, `height_m`). Its ideal box is the
//! pinhole projection of the cylinder's silhouette, taken as a billboard of width
//! 2·radius facing the camera at the body centre: left/right edges from the billboard's
//! ends at the centre depth, top/bottom from the head and the feet. Occlusion is tested
//! on `occlusion_samples` columns across the billboard with 2D rays against walls,
//! obstacles and other people's bodies (all taller than the camera); the box shrinks to
//! the visible columns and the person is dropped when less than `min_visible_fraction`
//! of it shows. Boxes get Gaussian pixel noise on every edge; detections are missed and
//! false positives appear at set rates.
//!
//! The depth is that of the body's front surface at the box centre (body centre depth
//! minus the radius), with noise `depth_noise_base_m + depth_noise_per_m2·z²` (the D435's
//! error grows with z²), and `None` outside `[depth_min_m, depth_max_m]`.
//!
//! Ground truth (which person each observation came from) is returned separately as a
//! [`CameraTruth`], never inside the observation.

use crate::geometry::{Circle, Segment};
use crate::map::SimMap;
use crate::person::{PersonId, PersonTruth};
use crate::sensors::render::{CameraOutput, FrameRenderer, RenderParams, Textures};
use crate::sensors::{SensorMounts, gaussian};
use footsteps_core::{
    BoxPx, CameraIntrinsics, PersonObservation, PersonObservations, Point2, Pose2, RgbImage,
    Timestamp,
};
use rand::Rng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Poisson};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::Arc;

/// The camera and detector model's parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraParams {
    /// Whether the camera publishes at all. Default true.
    pub enabled: bool,
    /// Frames per second (Hz). Default 15 (the D435 runs at 15 or 30; detection is slower).
    pub rate_hz: f64,
    /// Image width (px). Default 640.
    pub width_px: u32,
    /// Image height (px). Default 480.
    pub height_px: u32,
    /// Horizontal field of view of the colour camera (degrees). Default 69.
    pub hfov_deg: f64,
    /// Standard deviation of the noise on each box edge (px). Default 3.
    pub box_noise_px: f64,
    /// Closest valid depth (m). Default 0.3.
    pub depth_min_m: f64,
    /// Farthest valid depth (m). Default 10.
    pub depth_max_m: f64,
    /// Constant part of the depth noise's standard deviation (m). Default 0.005.
    pub depth_noise_base_m: f64,
    /// Quadratic part of the depth noise (m per m²): σ = base + k·z². Default 0.004
    /// (≈2 cm at 2 m, 10 cm at 5 m).
    pub depth_noise_per_m2: f64,
    /// Probability that a visible person is not detected in a frame. Default 0.05.
    pub miss_probability: f64,
    /// Mean number of false-positive boxes per frame (Poisson). Default 0.05.
    pub false_positives_per_frame: f64,
    /// Fraction of the body that must show for a detection. Default 0.3.
    pub min_visible_fraction: f64,
    /// People farther than this are never detected (m). Default 12.
    pub max_detection_range_m: f64,
    /// Boxes shorter than this are never detected (px). Default 24.
    pub min_box_height_px: f64,
    /// Columns tested for occlusion across a body. Default 16.
    pub occlusion_samples: usize,
    /// Crop scale jitter: scale uniform in 1 ± this. Default 0.1.
    pub crop_scale_jitter: f64,
    /// Crop brightness jitter: factor uniform in 1 ± this. Default 0.15.
    pub crop_brightness_jitter: f64,
    /// Jittered copies made of each real crop at start-up. Default 3.
    pub crop_variants: usize,
    /// Time of the first frame after the start (s). Default one period.
    pub first_frame_s: Option<f64>,
    /// What the camera publishes: `boxes` (an ideal detector's, the default) or
    /// `images` (rendered colour and depth frames for the real detector).
    pub output: CameraOutput,
    /// How rendered frames are drawn (used with `output = "images"`).
    pub render: RenderParams,
}

impl Default for CameraParams {
    fn default() -> Self {
        Self {
            enabled: true,
            rate_hz: 15.0,
            width_px: 640,
            height_px: 480,
            hfov_deg: 69.0,
            box_noise_px: 3.0,
            depth_min_m: 0.3,
            depth_max_m: 10.0,
            depth_noise_base_m: 0.005,
            depth_noise_per_m2: 0.004,
            miss_probability: 0.05,
            false_positives_per_frame: 0.05,
            min_visible_fraction: 0.3,
            max_detection_range_m: 12.0,
            min_box_height_px: 24.0,
            occlusion_samples: 16,
            crop_scale_jitter: 0.1,
            crop_brightness_jitter: 0.15,
            crop_variants: 3,
            first_frame_s: None,
            output: CameraOutput::Boxes,
            render: RenderParams::default(),
        }
    }
}

impl CameraParams {
    /// The pinhole intrinsics these parameters describe.
    pub fn intrinsics(&self) -> CameraIntrinsics {
        CameraIntrinsics::from_hfov(self.width_px, self.height_px, self.hfov_deg.to_radians())
    }

    /// The depth noise's standard deviation at depth `z` (m).
    pub fn depth_sigma(&self, z: f64) -> f64 {
        self.depth_noise_base_m + self.depth_noise_per_m2 * z * z
    }
}

/// Where an observation came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObservationSource {
    /// A real person.
    Person(PersonId),
    /// A false positive of the detector.
    FalsePositive,
}

/// The truth behind one observation (same index as in the observations).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ObservationLabel {
    /// Who the box shows.
    pub source: ObservationSource,
    /// The noise-free box (after occlusion shrinking and clipping to the image).
    pub true_box: BoxPx,
    /// Fraction of the body visible in the image (columns × rows), in [0, 1].
    pub visible_fraction: f64,
    /// The noise-free depth of the body's front surface (m).
    pub true_depth_m: f64,
}

/// The truth behind one [`PersonObservations`] frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CameraTruth {
    /// The frame's stamp.
    pub stamp: Timestamp,
    /// One label per observation, in the observations' order.
    pub labels: Vec<ObservationLabel>,
    /// People at least partly inside the image who were not reported (occluded, too
    /// small or far, cut by the image border, or randomly missed), sorted.
    pub missed: Vec<PersonId>,
}

/// What the camera looks at, with the frame's transforms computed once.
pub(crate) struct CameraScene<'a> {
    pub(crate) people: &'a [PersonTruth],
    pub(crate) map: &'a SimMap,
    pub(crate) obstacle_segments: &'a [Segment],
    pub(crate) obstacle_circles: &'a [Circle],
    pub(crate) lidar_from_world: Pose2,
    pub(crate) lidar_from_camera: footsteps_core::Isometry3,
    camera_from_lidar: footsteps_core::Isometry3,
    pub(crate) lidar_height_m: f64,
    pub(crate) camera_in_world: Point2,
}

impl<'a> CameraScene<'a> {
    pub(crate) fn new(
        world_from_robot: Pose2,
        mounts: &SensorMounts,
        people: &'a [PersonTruth],
        map: &'a SimMap,
        obstacle_segments: &'a [Segment],
        obstacle_circles: &'a [Circle],
    ) -> Self {
        Self {
            people,
            map,
            obstacle_segments,
            obstacle_circles,
            lidar_from_world: (world_from_robot * mounts.robot_from_lidar).inverse(),
            lidar_from_camera: mounts.lidar_from_camera,
            camera_from_lidar: mounts.lidar_from_camera.inverse(),
            lidar_height_m: mounts.lidar_height_m,
            camera_in_world: mounts.camera_in_world(world_from_robot),
        }
    }

    /// A world point at height `z_m` in the camera's optical frame.
    pub(crate) fn to_camera(&self, point_in_world: Point2, z_m: f64) -> footsteps_core::Point3 {
        let p = self.lidar_from_world * point_in_world;
        self.camera_from_lidar
            .transform_point(footsteps_core::Point3::new(
                p.x,
                p.y,
                z_m - self.lidar_height_m,
            ))
    }
}

/// A person's projection before noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Projection {
    /// The box, shrunk to the visible columns and clipped to the image.
    pub(crate) bbox: BoxPx,
    /// Fraction visible.
    pub(crate) visible_fraction: f64,
    /// Front-surface depth (m).
    pub(crate) depth_m: f64,
    /// Whether any part falls in the image.
    pub(crate) in_image: bool,
}

/// A person's whole pinhole box, before occlusion and clipping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Silhouette {
    /// Left and right edges (px): the body's width at its centre depth.
    pub(crate) u0: f64,
    pub(crate) u1: f64,
    /// Head and feet rows (px).
    pub(crate) v_top: f64,
    pub(crate) v_bottom: f64,
    /// Front-surface depth along the optical axis (m).
    pub(crate) depth_m: f64,
}

/// The camera model.
#[derive(Debug, Clone)]
pub(crate) struct CameraModel {
    pub(crate) params: CameraParams,
    pub(crate) intrinsics: CameraIntrinsics,
    pub(crate) rng: ChaCha8Rng,
    pub(crate) crops: BTreeMap<PersonId, Vec<Arc<RgbImage>>>,
    clutter: Vec<Arc<RgbImage>>,
    /// Draws frames when the camera publishes images.
    pub(crate) renderer: Option<FrameRenderer>,
}

impl CameraModel {
    pub(crate) fn new(
        params: CameraParams,
        rng: ChaCha8Rng,
        crops: BTreeMap<PersonId, Vec<Arc<RgbImage>>>,
        clutter: Vec<Arc<RgbImage>>,
    ) -> Self {
        let intrinsics = params.intrinsics();
        Self {
            params,
            intrinsics,
            rng,
            crops,
            clutter,
            renderer: None,
        }
    }

    /// Makes the camera publish rendered frames with `textures`.
    pub(crate) fn render_with(mut self, textures: Textures) -> Self {
        let renderer = FrameRenderer::new(self.params.render.clone(), textures, &mut self.rng);
        self.renderer = Some(renderer);
        self
    }

    /// The whole box of `person` (index `i` in `scene.people`), or `None` when it is
    /// behind the camera or beyond the detection range.
    pub(crate) fn silhouette(&self, scene: &CameraScene<'_>, i: usize) -> Option<Silhouette> {
        let person = &scene.people[i];
        let k = &self.intrinsics;
        let to_body = person.body - scene.camera_in_world;
        let dist = to_body.norm();
        if dist < 1e-6 || dist > self.params.max_detection_range_m {
            return None;
        }
        let view = to_body * (1.0 / dist);
        let left = Point2::new(-view.y, view.x);
        let r = person.body_radius_m;
        let centre_mid = scene.to_camera(person.body, 0.5 * person.height_m);
        if centre_mid.z < 0.2 {
            return None;
        }
        let px = |p: Point2, z: f64| k.project(scene.to_camera(p, z));
        let (ua, _) = px(person.body + left * r, 0.5 * person.height_m)?;
        let (ub, _) = px(person.body - left * r, 0.5 * person.height_m)?;
        let (_, v_top) = px(person.body, person.height_m)?;
        let (_, v_bottom) = px(person.body, 0.0)?;
        Some(Silhouette {
            u0: ua.min(ub),
            u1: ua.max(ub),
            v_top,
            v_bottom,
            depth_m: centre_mid.z - r,
        })
    }

    /// The noise-free projection of `person` (index `i` in `scene.people`), or `None` when
    /// it is behind the camera or beyond the detection range.
    pub(crate) fn project(&self, scene: &CameraScene<'_>, i: usize) -> Option<Projection> {
        let Silhouette {
            u0,
            u1,
            v_top,
            v_bottom,
            depth_m,
        } = self.silhouette(scene, i)?;
        let person = &scene.people[i];
        let k = &self.intrinsics;
        let cam = scene.camera_in_world;
        let view = (person.body - cam) * (1.0 / (person.body - cam).norm());
        let left = Point2::new(-view.y, view.x);
        let r = person.body_radius_m;
        let px = |p: Point2, z: f64| k.project(scene.to_camera(p, z));
        let (w_img, h_img) = (k.width_px as f64, k.height_px as f64);
        // Columns across the billboard, each either seen or hidden.
        let n = self.params.occlusion_samples.max(1);
        let half_col = 0.5 * (u1 - u0) / n as f64;
        let mut seen_lo = f64::INFINITY;
        let mut seen_hi = f64::NEG_INFINITY;
        let mut seen = 0usize;
        let mut in_image = false;
        for c in 0..n {
            let f = 1.0 - 2.0 * (c as f64 + 0.5) / n as f64;
            let q = person.body + left * (r * f);
            let Some((u, _)) = px(q, 0.5 * person.height_m) else {
                continue;
            };
            if u < 0.0 || u > w_img {
                continue;
            }
            in_image = true;
            if self.occluded(scene, i, cam, q) {
                continue;
            }
            seen += 1;
            seen_lo = seen_lo.min(u - half_col);
            seen_hi = seen_hi.max(u + half_col);
        }
        let full_h = v_bottom - v_top;
        let (vt, vb) = (v_top.clamp(0.0, h_img), v_bottom.clamp(0.0, h_img));
        in_image &= vb > vt;
        let row_fraction = if full_h > 0.0 {
            (vb - vt) / full_h
        } else {
            0.0
        };
        let visible_fraction = seen as f64 / n as f64 * row_fraction;
        let bbox = if seen > 0 {
            let x0 = seen_lo.max(u0).clamp(0.0, w_img);
            let x1 = seen_hi.min(u1).clamp(0.0, w_img);
            BoxPx::new(x0, vt, (x1 - x0).max(0.0), vb - vt)
        } else {
            BoxPx::default()
        };
        Some(Projection {
            bbox,
            visible_fraction,
            depth_m,
            in_image,
        })
    }

    /// Whether the 2D ray from the camera to the body point `q` of person `i` is blocked.
    fn occluded(&self, scene: &CameraScene<'_>, i: usize, cam: Point2, q: Point2) -> bool {
        let d = cam.distance(q);
        if d < 1e-9 {
            return false;
        }
        let dir = (q - cam) * (1.0 / d);
        let limit = d - 1e-6;
        if scene.map.cast_ray(cam, dir, limit).is_some() {
            return true;
        }
        if scene
            .obstacle_segments
            .iter()
            .any(|s| s.ray_hit(cam, dir).is_some_and(|t| t < limit))
        {
            return true;
        }
        if scene
            .obstacle_circles
            .iter()
            .any(|c| c.ray_hit(cam, dir).is_some_and(|t| t < limit))
        {
            return true;
        }
        scene.people.iter().enumerate().any(|(j, other)| {
            j != i
                && Circle::new(other.body, other.body_radius_m)
                    .ray_hit(cam, dir)
                    .is_some_and(|t| t < limit)
        })
    }

    /// One frame of detections with its truth.
    pub(crate) fn observe(
        &mut self,
        stamp: Timestamp,
        scene: &CameraScene<'_>,
    ) -> (PersonObservations, CameraTruth) {
        let mut detections: Vec<(PersonObservation, ObservationLabel)> = Vec::new();
        let mut missed = Vec::new();
        let p = self.params.clone();
        for (i, person) in scene.people.iter().enumerate() {
            let Some(proj) = self.project(scene, i) else {
                continue;
            };
            if !proj.in_image {
                continue;
            }
            let detectable = proj.visible_fraction >= p.min_visible_fraction
                && proj.bbox.h >= p.min_box_height_px;
            if !detectable || self.rng.random::<f64>() < p.miss_probability {
                missed.push(person.id);
                continue;
            }
            let b = proj.bbox;
            let x0 = b.x + gaussian(&mut self.rng, p.box_noise_px);
            let x1 = b.x + b.w + gaussian(&mut self.rng, p.box_noise_px);
            let y0 = b.y + gaussian(&mut self.rng, p.box_noise_px);
            let y1 = b.y + b.h + gaussian(&mut self.rng, p.box_noise_px);
            let bbox = BoxPx::new(
                x0.min(x1),
                y0.min(y1),
                (x1 - x0).abs().max(1.0),
                (y1 - y0).abs().max(1.0),
            );
            let z = proj.depth_m + gaussian(&mut self.rng, p.depth_sigma(proj.depth_m));
            let depth_m = (z >= p.depth_min_m && z <= p.depth_max_m).then_some(z);
            let score = (0.55 + 0.4 * proj.visible_fraction + gaussian(&mut self.rng, 0.03))
                .clamp(0.05, 0.99);
            let crop = self
                .crops
                .get(&person.id)
                .filter(|c| !c.is_empty())
                .map(|c| c[self.rng.random_range(0..c.len())].clone());
            detections.push((
                PersonObservation {
                    bbox,
                    depth_m,
                    score,
                    crop,
                },
                ObservationLabel {
                    source: ObservationSource::Person(person.id),
                    true_box: b,
                    visible_fraction: proj.visible_fraction,
                    true_depth_m: proj.depth_m,
                },
            ));
        }
        let false_positives = if p.false_positives_per_frame > 0.0 {
            Poisson::new(p.false_positives_per_frame)
                .map(|d| d.sample(&mut self.rng) as usize)
                .unwrap_or(0)
        } else {
            0
        };
        for _ in 0..false_positives {
            detections.push(self.false_positive());
        }
        // Detectors report in no particular order; shuffling keeps consumers honest.
        detections.shuffle(&mut self.rng);
        missed.sort();
        let (observations, labels) = detections.into_iter().unzip();
        (
            PersonObservations {
                stamp,
                intrinsics: self.intrinsics,
                observations,
            },
            CameraTruth {
                stamp,
                labels,
                missed,
            },
        )
    }

    /// A spurious person-shaped box somewhere in the image.
    fn false_positive(&mut self) -> (PersonObservation, ObservationLabel) {
        let k = self.intrinsics;
        let z = self.rng.random_range(1.0..8.0);
        let h = (k.fy * 1.75 / z * self.rng.random_range(0.4..1.0)).min(k.height_px as f64);
        let w = h * self.rng.random_range(0.25..0.5);
        let x = self.rng.random_range(0.0..(k.width_px as f64 - w).max(1.0));
        let y = self
            .rng
            .random_range(0.0..(k.height_px as f64 - h).max(1.0));
        let bbox = BoxPx::new(x, y, w, h);
        let score = self.rng.random_range(0.3..0.7);
        let crop = (!self.clutter.is_empty())
            .then(|| self.clutter[self.rng.random_range(0..self.clutter.len())].clone());
        (
            PersonObservation {
                bbox,
                depth_m: Some(z),
                score,
                crop,
            },
            ObservationLabel {
                source: ObservationSource::FalsePositive,
                true_box: bbox,
                visible_fraction: 0.0,
                true_depth_m: z,
            },
        )
    }
}
