//! An RPLidar-A3-like 2D scanner: 360°, 20 Hz, ≈0.3° steps, 0.15–40 m, centimetre noise,
//! occlusion by everything (walls, obstacles, legs), random dropouts.
//!
//! The scan is taken instantaneously at its stamp (the ≈50 ms sweep's motion blur is not
//! modelled). A beam with no return within `range_max_m` reads +∞; a dropout, or a return
//! closer than `range_min_m`, reads NaN (no measurement).

use crate::geometry::{Circle, Segment};
use crate::raycast::BeamFan;
use crate::sensors::gaussian;
use footsteps_core::{LaserScan, Pose2, Timestamp};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The LIDAR model's parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LidarParams {
    /// Whether the LIDAR publishes at all. Default true.
    pub enabled: bool,
    /// Scans per second (Hz). Default 20 (RPLidar A3 in its 20 Hz mode).
    pub rate_hz: f64,
    /// Beams per revolution. Default 1200 (0.3°); fewer is faster and coarser.
    pub beam_count: usize,
    /// Angle of the first beam in ⟨L⟩ (rad). Default −π (beams sweep counter-clockwise).
    pub angle_min_rad: f64,
    /// Closest valid range (m). Default 0.15.
    pub range_min_m: f64,
    /// Farthest valid range (m). Default 40.
    pub range_max_m: f64,
    /// Constant part of the range noise's standard deviation (m). Default 0.01.
    pub range_noise_m: f64,
    /// Range-proportional part of the noise's standard deviation (fraction). Default 0.002.
    pub range_noise_fraction: f64,
    /// Probability that a beam returns nothing (NaN). Default 0.005.
    pub dropout_probability: f64,
    /// Time of the first scan after the start (s). Default 0.05 (one period).
    pub first_scan_s: f64,
}

impl Default for LidarParams {
    fn default() -> Self {
        Self {
            enabled: true,
            rate_hz: 20.0,
            beam_count: 1200,
            angle_min_rad: -std::f64::consts::PI,
            range_min_m: 0.15,
            range_max_m: 40.0,
            range_noise_m: 0.01,
            range_noise_fraction: 0.002,
            dropout_probability: 0.005,
            first_scan_s: 0.05,
        }
    }
}

impl LidarParams {
    /// Angle between beams (rad): a full revolution over `beam_count`.
    pub fn angle_increment(&self) -> f64 {
        std::f64::consts::TAU / self.beam_count.max(1) as f64
    }

    /// The noise's standard deviation at range `r` (m).
    pub fn noise_sigma(&self, r: f64) -> f64 {
        self.range_noise_m + self.range_noise_fraction * r
    }
}

/// The LIDAR model: a beam fan, a seeded noise stream and a scratch buffer.
#[derive(Debug, Clone)]
pub(crate) struct LidarModel {
    pub(crate) params: LidarParams,
    fan: BeamFan,
    rng: ChaCha8Rng,
    scratch: Vec<f64>,
}

impl LidarModel {
    pub(crate) fn new(params: LidarParams, rng: ChaCha8Rng) -> Self {
        let fan = BeamFan::new(
            params.angle_min_rad,
            params.angle_increment(),
            params.beam_count,
        );
        Self {
            params,
            fan,
            rng,
            scratch: Vec::new(),
        }
    }

    /// The exact (noise-free) ranges from `world_from_lidar`.
    pub(crate) fn true_ranges(
        &mut self,
        world_from_lidar: Pose2,
        segments: &[&[Segment]],
        circles: &[Circle],
    ) -> &[f64] {
        self.fan.cast(
            world_from_lidar,
            segments,
            circles,
            self.params.range_max_m,
            &mut self.scratch,
        );
        &self.scratch
    }

    /// A noisy scan from `world_from_lidar`.
    pub(crate) fn scan(
        &mut self,
        stamp: Timestamp,
        world_from_lidar: Pose2,
        segments: &[&[Segment]],
        circles: &[Circle],
    ) -> LaserScan {
        self.fan.cast(
            world_from_lidar,
            segments,
            circles,
            self.params.range_max_m,
            &mut self.scratch,
        );
        let p = &self.params;
        let rng = &mut super::noise::BeamNoise::from_rng(&mut self.rng);
        // Dropouts are a Bernoulli process along the beams: drawing the gap to the next one
        // (geometric) costs one random number per dropout instead of one per beam.
        let next_gap = |rng: &mut super::noise::BeamNoise| -> usize {
            if p.dropout_probability <= 0.0 {
                return usize::MAX;
            }
            if p.dropout_probability >= 1.0 {
                return 0;
            }
            let u: f64 = rng.random::<f64>();
            ((1.0 - u).ln() / (1.0 - p.dropout_probability).ln())
                .floor()
                .min(1e9) as usize
        };
        let mut gap = next_gap(rng);
        let ranges = self
            .scratch
            .iter()
            .map(|&r| {
                if gap == 0 {
                    gap = next_gap(rng);
                    return f32::NAN;
                }
                gap -= 1;
                if !r.is_finite() {
                    return f32::INFINITY;
                }
                let noisy = r + gaussian(rng, p.noise_sigma(r));
                if noisy < p.range_min_m {
                    f32::NAN
                } else if noisy > p.range_max_m {
                    f32::INFINITY
                } else {
                    noisy as f32
                }
            })
            .collect();
        LaserScan {
            stamp,
            angle_min: p.angle_min_rad,
            angle_increment: p.angle_increment(),
            range_min: p.range_min_m,
            range_max: p.range_max_m,
            ranges,
        }
    }
}
