//! A one-dimensional scale filter (DSST: Danelljan et al., BMVC 2014).
//!
//! The target box is sampled at `S` scales `stepⁱ` around the current size, each sample
//! resized to a small fixed model size and described by HOG; the features of all scales
//! form, per feature dimension, a signal over the scale index. A MOSSE-like filter over
//! that index (numerator per dimension, shared denominator, Gaussian target peaked at
//! the current scale) then says which scale fits best. It costs `S` small samplings and
//! one length-`S` FFT per dimension, far less than a full translation filter per scale.

use std::sync::Arc;

use footsteps_core::RgbImage;
use rustfft::num_complex::Complex32;
use rustfft::{Fft, FftPlanner};

use super::hog::{HOG_BINS, HogScratch, hog};
use super::patch::{Region, Sampler};

/// Scale-filter parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleParams {
    /// Number of scales searched (default 33, odd; 1 disables scale estimation).
    pub n_scales: usize,
    /// Ratio between neighbouring scales (default 1.02).
    pub step: f64,
    /// Target Gaussian σ as a fraction of √`n_scales` (default 0.25).
    pub sigma_factor: f64,
    /// Largest area of the resized scale sample (px², default 512): speed vs accuracy.
    pub max_model_area: f64,
    /// Learning rate of the running filter (0–1, default 0.025).
    pub learning_rate: f32,
    /// Regulariser added to the denominator (default 0.01).
    pub lambda: f32,
}

impl Default for ScaleParams {
    fn default() -> Self {
        Self {
            n_scales: 33,
            step: 1.02,
            sigma_factor: 0.25,
            max_model_area: 512.0,
            learning_rate: 0.025,
            lambda: 0.01,
        }
    }
}

/// The running scale filter for one target.
pub struct ScaleFilter {
    params: ScaleParams,
    factors: Vec<f64>,
    window: Vec<f32>,
    gf: Vec<Complex32>,
    fwd: Arc<dyn Fft<f32>>,
    inv: Arc<dyn Fft<f32>>,
    scratch: Vec<Complex32>,
    mw: usize,
    mh: usize,
    dims: usize,
    buf: Vec<Complex32>,
    num: Vec<Complex32>,
    den: Vec<f32>,
    sampler: Sampler,
    grey: Vec<f32>,
    hog: HogScratch,
    feat: Vec<f32>,
    trained: bool,
}

const CELL: usize = 4;

impl ScaleFilter {
    /// A filter for a target of `bw × bh` px (the model size follows its aspect ratio).
    pub fn new(params: ScaleParams, bw: f64, bh: f64) -> Self {
        let n = params.n_scales.max(1);
        let centre = (n - 1) as f64 / 2.0;
        let factors: Vec<f64> = (0..n)
            .map(|i| params.step.powf(centre - i as f64))
            .collect();
        let window = super::windows::hann(n, 1);
        let sigma = params.sigma_factor * (n as f64).sqrt();
        let g: Vec<Complex32> = (0..n)
            .map(|i| {
                let d = (i as f64 - centre) / sigma;
                Complex32::new((-0.5 * d * d).exp() as f32, 0.0)
            })
            .collect();
        let mut planner = FftPlanner::<f32>::new();
        let fwd = planner.plan_fft_forward(n);
        let inv = planner.plan_fft_inverse(n);
        let mut scratch = vec![
            Complex32::new(0.0, 0.0);
            fwd.get_inplace_scratch_len()
                .max(inv.get_inplace_scratch_len())
        ];
        let mut gf = g;
        fwd.process_with_scratch(&mut gf, &mut scratch);
        let shrink = (params.max_model_area / (bw * bh)).sqrt().min(1.0);
        let round_cells = |v: f64| ((v * shrink / CELL as f64).round() as usize).max(2) * CELL;
        let (mw, mh) = (round_cells(bw), round_cells(bh));
        let dims = HOG_BINS * (mw / CELL) * (mh / CELL);
        Self {
            params,
            factors,
            window,
            gf,
            fwd,
            inv,
            scratch,
            mw,
            mh,
            dims,
            buf: vec![Complex32::new(0.0, 0.0); dims * n],
            num: vec![Complex32::new(0.0, 0.0); dims * n],
            den: vec![0.0; n],
            sampler: Sampler::default(),
            grey: Vec::new(),
            hog: HogScratch::default(),
            feat: vec![0.0; dims],
            trained: false,
        }
    }

    /// Samples all scales of the box (centre, size in px) and transforms them into `buf`.
    fn fill(&mut self, frame: &RgbImage, cx: f64, cy: f64, bw: f64, bh: f64) {
        let n = self.factors.len();
        for (i, &f) in self.factors.iter().enumerate() {
            let region = Region {
                cx,
                cy,
                w: bw * f,
                h: bh * f,
            };
            self.sampler
                .grey(frame, region, self.mw, self.mh, &mut self.grey);
            hog(
                &self.grey,
                self.mw,
                self.mh,
                CELL,
                &mut self.hog,
                &mut self.feat,
            );
            let w = self.window[i];
            for (d, &v) in self.feat.iter().enumerate() {
                self.buf[d * n + i] = Complex32::new(v * w, 0.0);
            }
        }
        // One transform per feature dimension (rows of length n).
        self.fwd
            .process_with_scratch(&mut self.buf, &mut self.scratch);
    }

    /// Learns the scale appearance at the current box (`rate` 1 replaces the model).
    pub fn learn(
        &mut self,
        frame: &RgbImage,
        cx: f64,
        cy: f64,
        bw: f64,
        bh: f64,
        rate: Option<f32>,
    ) {
        if self.factors.len() < 2 {
            return;
        }
        self.fill(frame, cx, cy, bw, bh);
        let n = self.factors.len();
        let rate = if self.trained {
            rate.unwrap_or(self.params.learning_rate)
        } else {
            1.0
        };
        let mut den = vec![0.0f32; n];
        for d in 0..self.dims {
            let row = &self.buf[d * n..(d + 1) * n];
            let num = &mut self.num[d * n..(d + 1) * n];
            for k in 0..n {
                num[k] = num[k] * (1.0 - rate) + self.gf[k] * row[k].conj() * rate;
                den[k] += row[k].norm_sqr();
            }
        }
        for (a, b) in self.den.iter_mut().zip(den) {
            *a = *a * (1.0 - rate) + b * rate;
        }
        self.trained = true;
    }

    /// The best scale factor for the box now (1.0 before training or with one scale).
    pub fn estimate(&mut self, frame: &RgbImage, cx: f64, cy: f64, bw: f64, bh: f64) -> f64 {
        if !self.trained || self.factors.len() < 2 {
            return 1.0;
        }
        self.fill(frame, cx, cy, bw, bh);
        let n = self.factors.len();
        let mut acc = vec![Complex32::new(0.0, 0.0); n];
        for (num, z) in self.num.chunks_exact(n).zip(self.buf.chunks_exact(n)) {
            for ((a, h), v) in acc.iter_mut().zip(num).zip(z) {
                *a += h * v;
            }
        }
        for (a, b) in acc.iter_mut().zip(&self.den) {
            *a /= b + self.params.lambda;
        }
        self.inv.process_with_scratch(&mut acc, &mut self.scratch);
        let mut best = (0, f32::NEG_INFINITY);
        for (i, v) in acc.iter().enumerate() {
            if v.re > best.1 {
                best = (i, v.re);
            }
        }
        self.factors[best.0]
    }
}
