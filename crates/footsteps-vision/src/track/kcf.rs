//! KCF: kernelised correlation filter (Henriques et al., TPAMI 2015).
//!
//! Kernel ridge regression over all cyclic shifts of a padded window around the target:
//! with a Gaussian kernel `k(x, z) = exp(−‖x − z‖² / (σ² N))`, whose correlation over
//! all shifts needs only FFTs, the dual coefficients are `α̂ = ŷ / (k̂ˣˣ + λ)` and the
//! response to a new window `z` is `F⁻¹(k̂ˣᶻ ⊙ α̂)`. Features are HOG + grey cells
//! ([`super::features`]; no colour names, see there). The model (`x̂`, `α̂`) is a running
//! average with the interpolation factor. Scale comes from a three-level pyramid: the
//! window is evaluated at `s/step`, `s`, `s·step` and the best (penalised) peak wins.
//! Confidence is the PSR of the response; see [`super::loss`] for the loss handling.

use footsteps_core::{BoxPx, RgbImage};
use rustfft::num_complex::Complex32;

use super::features::{FeatureExtractor, FeatureSet};
use super::fft2::{Fft2, fast_size};
use super::loss::{LossMonitor, LossParams, Verdict};
use super::patch::Region;
use super::response::{find_peak, psr};
use super::validate::{check_frame, check_init};
use super::windows::{gaussian_target, hann};
use super::{ImageTracker, TrackError, TrackOutcome};

/// KCF parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct KcfParams {
    /// Context around the box, as a fraction of its size (default 1.5, the paper's).
    pub padding: f64,
    /// HOG cell size (px of the resampled window, default 4).
    pub cell: usize,
    /// Largest resampled window area (px², default 10 000): bigger windows are
    /// downsampled, trading accuracy for speed.
    pub template_area: f64,
    /// Ridge regulariser λ (default 1e-4).
    pub lambda: f32,
    /// Gaussian kernel bandwidth σ (default 0.5).
    pub kernel_sigma: f32,
    /// Target Gaussian's σ as a fraction of √(target area in cells) (default 0.1).
    pub output_sigma_factor: f64,
    /// Model interpolation factor per frame (0–1, default 0.02).
    pub interp: f32,
    /// Ratio between pyramid levels (default 1.04; 1.0 disables scale search).
    pub scale_step: f64,
    /// Factor on the peaks of the non-unit levels, against jitter (default 0.97).
    pub scale_penalty: f32,
    /// Fraction (in log scale) of the winning level's scale change that is applied
    /// (0–1, default 0.5); smaller is smoother and slower.
    pub scale_rate: f64,
    /// Half-size of the window excluded around the peak for the PSR (cells, default 2).
    pub psr_exclusion: usize,
    /// Loss detection (PSR units).
    pub loss: LossParams,
}

impl Default for KcfParams {
    fn default() -> Self {
        Self {
            padding: 1.5,
            cell: 4,
            template_area: 10_000.0,
            lambda: 1e-4,
            kernel_sigma: 0.5,
            output_sigma_factor: 0.1,
            interp: 0.02,
            scale_step: 1.04,
            scale_penalty: 0.97,
            scale_rate: 0.5,
            psr_exclusion: 2,
            loss: LossParams {
                lost_ratio: 0.45,
                lost_min: 4.0,
                update_ratio: 0.75,
                reacquire_ratio: 0.3,
                reacquire_min: 9.0,
                reference_rate: 0.05,
                search_growth: 0.05,
                search_max: 0.5,
                lost_decay: 0.98,
                max_candidates: 6,
                predict_frames: 40,
            },
        }
    }
}

/// The KCF tracker; see the module docs.
pub struct Kcf {
    params: KcfParams,
    state: Option<State>,
}

struct State {
    frame_size: (u32, u32),
    cx: f64,
    cy: f64,
    /// Box size at scale 1 (px) and the current scale.
    bw0: f64,
    bh0: f64,
    scale: f64,
    /// Window size at scale 1 (px).
    ww0: f64,
    wh0: f64,
    /// Cells of the feature map.
    cw: usize,
    ch: usize,
    fft: Fft2,
    features: FeatureExtractor,
    window: Vec<f32>,
    yf: Vec<Complex32>,
    model_xf: Vec<Complex32>,
    model_alphaf: Vec<Complex32>,
    model_xx: f32,
    feat: Vec<f32>,
    zf: Vec<Complex32>,
    kf: Vec<Complex32>,
    acc: Vec<Complex32>,
    resp: Vec<f32>,
    monitor: LossMonitor,
}

/// One evaluated window: shift (px), confidence, peak value.
struct Detection {
    dx: f64,
    dy: f64,
    psr: f64,
    peak: f32,
}

impl State {
    fn n(&self) -> usize {
        self.cw * self.ch
    }

    fn region(&self, cx: f64, cy: f64, scale: f64) -> Region {
        Region {
            cx,
            cy,
            w: self.ww0 * scale,
            h: self.wh0 * scale,
        }
    }

    /// Windowed features at (cx, cy, scale) into `self.zf` (spectra); returns Σx².
    fn spectra_at(&mut self, frame: &RgbImage, cx: f64, cy: f64, scale: f64) -> f32 {
        let region = self.region(cx, cy, scale);
        let (cw, ch, n) = (self.cw, self.ch, self.n());
        self.features.extract(frame, region, cw, ch, &mut self.feat);
        let mut sq = 0.0f32;
        for (c, plane) in self.feat.chunks_exact_mut(n).enumerate() {
            for (v, w) in plane.iter_mut().zip(&self.window) {
                *v *= w;
                sq += *v * *v;
            }
            self.fft
                .forward_real(plane, &mut self.zf[c * n..(c + 1) * n]);
        }
        sq
    }

    /// Gaussian kernel correlation of the model with `self.zf` into `self.kf`.
    fn kernel_correlation(&mut self, xf: Option<&[Complex32]>, xx: f32, zz: f32, sigma: f32) {
        let n = self.n();
        let xf = xf.unwrap_or(&self.model_xf);
        self.acc.fill(Complex32::new(0.0, 0.0));
        for (zc, xc) in self.zf.chunks_exact(n).zip(xf.chunks_exact(n)) {
            for ((a, z), x) in self.acc.iter_mut().zip(zc).zip(xc) {
                *a += z * x.conj();
            }
        }
        self.fft.inverse_real(&mut self.acc, &mut self.resp);
        let total = (n * self.features.channels()) as f32;
        let k = -1.0 / (sigma * sigma * total);
        for r in self.resp.iter_mut() {
            *r = ((xx + zz - 2.0 * *r).max(0.0) * k).exp();
        }
        self.fft.forward_real(&self.resp, &mut self.kf);
    }

    /// Evaluates the model at (cx, cy, scale); the response stays in `self.resp`.
    fn detect(
        &mut self,
        frame: &RgbImage,
        cx: f64,
        cy: f64,
        scale: f64,
        p: &KcfParams,
    ) -> Detection {
        let zz = self.spectra_at(frame, cx, cy, scale);
        self.kernel_correlation(None, self.model_xx, zz, p.kernel_sigma);
        for (k, a) in self.kf.iter_mut().zip(&self.model_alphaf) {
            *k *= a;
        }
        self.fft.inverse_real(&mut self.kf, &mut self.resp);
        let peak = find_peak(&self.resp, self.cw, self.ch);
        let conf = psr(&self.resp, self.cw, self.ch, &peak, p.psr_exclusion);
        let px_per_cell_x = self.ww0 * scale / self.cw as f64;
        let px_per_cell_y = self.wh0 * scale / self.ch as f64;
        Detection {
            dx: peak.dx * px_per_cell_x,
            dy: peak.dy * px_per_cell_y,
            psr: conf,
            peak: peak.value,
        }
    }

    /// Learns from the window at the current position and scale (`rate` 1 = replace).
    fn learn(&mut self, frame: &RgbImage, rate: f32, p: &KcfParams) {
        let xx = self.spectra_at(frame, self.cx, self.cy, self.scale);
        let xf = std::mem::take(&mut self.zf);
        self.zf = xf.clone();
        self.kernel_correlation(Some(&xf), xx, xx, p.kernel_sigma);
        for ((a, y), k) in self.model_alphaf.iter_mut().zip(&self.yf).zip(&self.kf) {
            let new = y / (k + p.lambda);
            *a = *a * (1.0 - rate) + new * rate;
        }
        for (m, x) in self.model_xf.iter_mut().zip(&xf) {
            *m = *m * (1.0 - rate) + x * rate;
        }
        // Σx² of the blended model, by Parseval (the forward FFT is unnormalised).
        let n = self.n() as f32;
        self.model_xx = self.model_xf.iter().map(|c| c.norm_sqr()).sum::<f32>() / n;
    }

    fn outcome(&self, confidence: f64, lost: bool) -> TrackOutcome {
        let (w, h) = (self.bw0 * self.scale, self.bh0 * self.scale);
        TrackOutcome {
            bbox: BoxPx::new(self.cx - w / 2.0, self.cy - h / 2.0, w, h),
            confidence,
            lost,
        }
    }
}

impl Kcf {
    /// A KCF tracker with the given parameters (initialise it with [`ImageTracker::init`]).
    pub fn new(params: KcfParams) -> Self {
        Self {
            params,
            state: None,
        }
    }

    /// The parameters in use.
    pub fn params(&self) -> &KcfParams {
        &self.params
    }
}

impl ImageTracker for Kcf {
    fn init(&mut self, frame: &RgbImage, bbox: BoxPx) -> Result<(), TrackError> {
        let clipped = check_init(frame, bbox)?;
        let p = &self.params;
        let (cx, cy) = clipped.centre();
        let (ww, wh) = (clipped.w * (1.0 + p.padding), clipped.h * (1.0 + p.padding));
        let shrink = (p.template_area / (ww * wh)).sqrt().min(1.0);
        let cell = p.cell.max(1) as f64;
        let cw = fast_size(((ww * shrink / cell).round() as usize).max(4));
        let ch = fast_size(((wh * shrink / cell).round() as usize).max(4));
        let n = cw * ch;
        let features = FeatureExtractor::new(
            FeatureSet {
                hog: true,
                grey: true,
                colour: false,
            },
            p.cell,
        );
        let c = features.channels();
        let zero = Complex32::new(0.0, 0.0);
        let mut fft = Fft2::new(cw, ch);
        // σ in cells, from the target's size in cells.
        let target_cells = (clipped.w * cw as f64 / ww) * (clipped.h * ch as f64 / wh);
        let sigma = target_cells.sqrt() * p.output_sigma_factor;
        let mut yf = vec![zero; n];
        fft.forward_real(&gaussian_target(cw, ch, sigma, sigma), &mut yf);
        let mut st = State {
            frame_size: frame.dimensions(),
            cx,
            cy,
            bw0: clipped.w,
            bh0: clipped.h,
            scale: 1.0,
            ww0: ww,
            wh0: wh,
            cw,
            ch,
            fft,
            features,
            window: hann(cw, ch),
            yf,
            model_xf: vec![zero; c * n],
            model_alphaf: vec![zero; n],
            model_xx: 0.0,
            feat: Vec::with_capacity(c * n),
            zf: vec![zero; c * n],
            kf: vec![zero; n],
            acc: vec![zero; n],
            resp: vec![0.0; n],
            monitor: LossMonitor::default(),
        };
        st.learn(frame, 1.0, p);
        self.state = Some(st);
        Ok(())
    }

    fn update(&mut self, frame: &RgbImage) -> Result<TrackOutcome, TrackError> {
        check_frame(frame, self.state.as_ref().map(|s| s.frame_size))?;
        let p = &self.params;
        let Some(st) = self.state.as_mut() else {
            return Err(TrackError::NotInitialised);
        };
        let (fw, fh) = (st.frame_size.0 as f64, st.frame_size.1 as f64);
        if !st.monitor.is_lost() {
            let levels: &[f64] = if p.scale_step > 1.0 {
                &[1.0, 1.0 / p.scale_step, p.scale_step]
            } else {
                &[1.0]
            };
            let mut best: Option<(f32, f64, Detection)> = None;
            for &level in levels {
                let det = st.detect(frame, st.cx, st.cy, st.scale * level, p);
                let score = if level == 1.0 {
                    det.peak
                } else {
                    det.peak * p.scale_penalty
                };
                if best.as_ref().is_none_or(|b| score > b.0) {
                    best = Some((score, level, det));
                }
            }
            let Some((_, level, det)) = best else {
                return Err(TrackError::NotInitialised);
            };
            match st.monitor.assess(&p.loss, det.psr) {
                Verdict::Lost => return Ok(st.outcome(det.psr, true)),
                verdict => {
                    st.cx = (st.cx + det.dx).clamp(0.0, fw);
                    st.cy = (st.cy + det.dy).clamp(0.0, fh);
                    st.monitor.observe_motion(det.dx, det.dy);
                    if verdict == Verdict::Learn {
                        // Scale changes only on confident frames, half-way (damped): a
                        // partial occluder makes the smaller level look better.
                        st.scale = (st.scale * level.powf(p.scale_rate)).clamp(0.2, 5.0);
                        st.learn(frame, p.interp, p);
                    }
                    return Ok(st.outcome(det.psr, false));
                }
            }
        }
        let window = (st.ww0 * st.scale, st.wh0 * st.scale);
        // The monitor is taken out for the search so that the probe may borrow the rest
        // of the state mutably.
        let mut monitor = std::mem::take(&mut st.monitor);
        let scale = st.scale;
        let search = monitor.search_lost(&p.loss, (st.cx, st.cy), window, (fw, fh), |x, y| {
            let det = st.detect(frame, x, y, scale, p);
            (det.psr, det.dx, det.dy)
        });
        st.monitor = monitor;
        if let Some((cx, cy)) = search.reacquired_at {
            st.cx = cx;
            st.cy = cy;
        }
        Ok(st.outcome(search.confidence, search.reacquired_at.is_none()))
    }

    fn name(&self) -> &'static str {
        "kcf"
    }
}
