//! MOSSE: the minimum output sum of squared error filter (Bolme et al., CVPR 2010).
//!
//! The filter `H*` minimises `Σ_i |F_i ⊙ H* − G|²` over training patches `F_i` (in the
//! Fourier domain) for a Gaussian target `G` peaked on the object, which gives the
//! closed form `H* = A / B` with `A = Σ G ⊙ F_i*` and `B = Σ F_i ⊙ F_i*`. Training
//! starts from the first box and a few randomly warped copies of it (small rotations,
//! scalings and shifts, seeded), and `A`, `B` are then running averages with the
//! learning rate. Patches are grey, log-transformed, normalised to zero mean and unit
//! variance and multiplied by a cosine window. The confidence is the PSR of the
//! response; see [`super::loss`] for what happens when it drops.

use footsteps_core::{BoxPx, RgbImage};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rustfft::num_complex::Complex32;

use super::fft2::{Fft2, fast_size};
use super::loss::{LossMonitor, LossParams, Verdict};
use super::patch::{Region, Sampler};
use super::response::{find_peak, psr};
use super::validate::{check_frame, check_init};
use super::windows::{gaussian_target, hann};
use super::{ImageTracker, TrackError, TrackOutcome};

/// MOSSE parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct MosseParams {
    /// Weight of the newest frame in the running filter (0–1; default 0.125, Bolme's
    /// value). Higher adapts faster to appearance change and to occluders alike.
    pub learning_rate: f64,
    /// Standard deviation of the Gaussian target (template samples; default 2.0).
    pub sigma: f64,
    /// Regulariser added to the filter's denominator, as a fraction of its mean
    /// spectral energy (default 0.01). Larger gives smoother, less selective filters.
    pub regularisation: f64,
    /// Randomly warped training copies of the first patch (default 8).
    pub perturbations: usize,
    /// Largest rotation of a warped copy (rad, default 0.1).
    pub max_rotation: f64,
    /// Largest relative scale change of a warped copy (default 0.05).
    pub max_scale: f64,
    /// Seed of the warps (default 0); same seed, same filter.
    pub seed: u64,
    /// Extra context around the box, as a fraction of its size (default 0.5; the paper
    /// uses the box alone, 0.0). Context makes the filter more discriminative and lets
    /// it follow larger motions (the every-second-frame tennis clip needs it), at the
    /// cost of a larger template.
    pub padding: f64,
    /// Largest template area (samples², default 12 000); larger windows are downsampled.
    pub max_template_area: usize,
    /// Half-size of the window excluded around the peak when computing the PSR
    /// (samples, default 5: Bolme's 11 × 11).
    pub psr_exclusion: usize,
    /// Loss detection (PSR units).
    pub loss: LossParams,
}

impl Default for MosseParams {
    fn default() -> Self {
        Self {
            learning_rate: 0.125,
            sigma: 2.0,
            regularisation: 0.01,
            perturbations: 8,
            max_rotation: 0.1,
            max_scale: 0.05,
            seed: 0,
            padding: 0.5,
            max_template_area: 12_000,
            psr_exclusion: 5,
            loss: LossParams {
                lost_ratio: 0.45,
                lost_min: 5.0,
                update_ratio: 0.65,
                reacquire_ratio: 0.15,
                reacquire_min: 8.0,
                reference_rate: 0.05,
                search_growth: 0.1,
                search_max: 1.0,
                lost_decay: 0.98,
                max_candidates: 6,
                predict_frames: 40,
            },
        }
    }
}

/// The MOSSE tracker; see the module docs.
pub struct Mosse {
    params: MosseParams,
    state: Option<State>,
}

struct State {
    frame_size: (u32, u32),
    /// Target centre (px).
    cx: f64,
    cy: f64,
    /// Target size (px).
    bw: f64,
    bh: f64,
    /// Template size (samples) and image px per sample.
    tw: usize,
    th: usize,
    px_per_sample: f64,
    fft: Fft2,
    window: Vec<f32>,
    target: Vec<Complex32>,
    a: Vec<Complex32>,
    b: Vec<Complex32>,
    filter: Vec<Complex32>,
    lambda: f32,
    sampler: Sampler,
    patch: Vec<f32>,
    spec: Vec<Complex32>,
    resp: Vec<f32>,
    monitor: LossMonitor,
}

impl Mosse {
    /// A MOSSE tracker with the given parameters (initialise it with [`ImageTracker::init`]).
    pub fn new(params: MosseParams) -> Self {
        Self {
            params,
            state: None,
        }
    }

    /// The parameters in use.
    pub fn params(&self) -> &MosseParams {
        &self.params
    }
}

/// `ln(1 + x)` for grey levels 0–255, tabulated every 1/16 for linear interpolation
/// (error below 1e-3; `f32::ln` per pixel was the largest cost of an update).
fn log_table() -> &'static [f32; LOG_TABLE_LEN] {
    static TABLE: std::sync::OnceLock<[f32; LOG_TABLE_LEN]> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let mut t = [0.0f32; LOG_TABLE_LEN];
        for (i, v) in t.iter_mut().enumerate() {
            *v = (1.0 + i as f32 / LOG_TABLE_STEPS).ln();
        }
        t
    })
}

const LOG_TABLE_STEPS: f32 = 16.0;
const LOG_TABLE_LEN: usize = 256 * 16 + 2;

fn log1p_grey(x: f32, table: &[f32; LOG_TABLE_LEN]) -> f32 {
    let u = (x * LOG_TABLE_STEPS).clamp(0.0, (LOG_TABLE_LEN - 2) as f32);
    let i = u as usize;
    let f = u - i as f32;
    table[i] + (table[i + 1] - table[i]) * f
}

/// Log transform, zero mean, unit variance, cosine window, in place.
fn preprocess(patch: &mut [f32], window: &[f32]) {
    let n = patch.len() as f32;
    let table = log_table();
    let mut sum = 0.0f32;
    for v in patch.iter_mut() {
        *v = log1p_grey(*v, table);
        sum += *v;
    }
    let mean = sum / n;
    let mut ss = 0.0f32;
    for v in patch.iter_mut() {
        *v -= mean;
        ss += *v * *v;
    }
    let inv = 1.0 / (ss / n).sqrt().max(1e-6);
    for (v, w) in patch.iter_mut().zip(window) {
        *v *= inv * w;
    }
}

impl State {
    fn region(&self, cx: f64, cy: f64) -> Region {
        Region {
            cx,
            cy,
            w: self.tw as f64 * self.px_per_sample,
            h: self.th as f64 * self.px_per_sample,
        }
    }

    /// Grey, preprocessed patch centred at (cx, cy), transformed into `self.spec`.
    fn spectrum_at(&mut self, frame: &RgbImage, cx: f64, cy: f64) {
        let region = self.region(cx, cy);
        self.sampler
            .grey(frame, region, self.tw, self.th, &mut self.patch);
        preprocess(&mut self.patch, &self.window);
        self.fft.forward_real(&self.patch, &mut self.spec);
    }

    /// Correlates the filter with the patch at (cx, cy): shift (px) and PSR.
    fn detect(&mut self, frame: &RgbImage, cx: f64, cy: f64, exclusion: usize) -> (f64, f64, f64) {
        self.spectrum_at(frame, cx, cy);
        for (s, h) in self.spec.iter_mut().zip(&self.filter) {
            *s *= h;
        }
        self.fft.inverse_real(&mut self.spec, &mut self.resp);
        let peak = find_peak(&self.resp, self.tw, self.th);
        let conf = psr(&self.resp, self.tw, self.th, &peak, exclusion);
        (
            peak.dx * self.px_per_sample,
            peak.dy * self.px_per_sample,
            conf,
        )
    }

    /// Blends the current `self.spec` into A and B with `rate`, then refreshes the filter.
    fn learn(&mut self, rate: f32) {
        for ((a, b), (f, g)) in self
            .a
            .iter_mut()
            .zip(self.b.iter_mut())
            .zip(self.spec.iter().zip(&self.target))
        {
            let fc = f.conj();
            *a = *a * (1.0 - rate) + g * fc * rate;
            *b = *b * (1.0 - rate) + Complex32::new(f.norm_sqr(), 0.0) * rate;
        }
        self.refresh_filter();
    }

    fn refresh_filter(&mut self) {
        for ((h, a), b) in self.filter.iter_mut().zip(&self.a).zip(&self.b) {
            *h = a * (1.0 / (b.re + self.lambda));
        }
    }

    fn outcome(&self, confidence: f64, lost: bool) -> TrackOutcome {
        TrackOutcome {
            bbox: BoxPx::new(
                self.cx - self.bw / 2.0,
                self.cy - self.bh / 2.0,
                self.bw,
                self.bh,
            ),
            confidence,
            lost,
        }
    }

    fn clamp_centre(&mut self) {
        self.cx = self.cx.clamp(0.0, self.frame_size.0 as f64);
        self.cy = self.cy.clamp(0.0, self.frame_size.1 as f64);
    }
}

/// Samples a grey patch through an affine warp `m` (template → image offsets, px) about
/// (cx, cy): used only at initialisation for the perturbed training copies.
fn warped_grey(
    frame: &RgbImage,
    (cx, cy): (f64, f64),
    m: [f64; 4],
    px: f64,
    (tw, th): (usize, usize),
    out: &mut Vec<f32>,
) {
    out.resize(tw * th, 0.0);
    let (w, h) = frame.dimensions();
    let grey = |x: i64, y: i64| -> f32 {
        let p = frame.get_pixel(
            x.clamp(0, w as i64 - 1) as u32,
            y.clamp(0, h as i64 - 1) as u32,
        );
        0.299 * p[0] as f32 + 0.587 * p[1] as f32 + 0.114 * p[2] as f32
    };
    for j in 0..th {
        let v = (j as f64 + 0.5 - th as f64 / 2.0) * px;
        for i in 0..tw {
            let u = (i as f64 + 0.5 - tw as f64 / 2.0) * px;
            let x = cx + m[0] * u + m[1] * v - 0.5;
            let y = cy + m[2] * u + m[3] * v - 0.5;
            let (x0, y0) = (x.floor(), y.floor());
            let (fx, fy) = ((x - x0) as f32, (y - y0) as f32);
            let (x0, y0) = (x0 as i64, y0 as i64);
            let top = grey(x0, y0) * (1.0 - fx) + grey(x0 + 1, y0) * fx;
            let bot = grey(x0, y0 + 1) * (1.0 - fx) + grey(x0 + 1, y0 + 1) * fx;
            out[j * tw + i] = top * (1.0 - fy) + bot * fy;
        }
    }
}

impl ImageTracker for Mosse {
    fn init(&mut self, frame: &RgbImage, bbox: BoxPx) -> Result<(), TrackError> {
        let clipped = check_init(frame, bbox)?;
        let p = &self.params;
        let (cx, cy) = clipped.centre();
        let (ww, wh) = (clipped.w * (1.0 + p.padding), clipped.h * (1.0 + p.padding));
        let shrink = (p.max_template_area as f64 / (ww * wh)).sqrt().min(1.0);
        let tw = fast_size((ww * shrink).round().max(8.0) as usize);
        let th = fast_size((wh * shrink).round().max(8.0) as usize);
        let px_per_sample = 1.0 / shrink;
        let n = tw * th;
        let zero = Complex32::new(0.0, 0.0);
        let mut fft = Fft2::new(tw, th);
        let mut target = vec![zero; n];
        fft.forward_real(&gaussian_target(tw, th, p.sigma, p.sigma), &mut target);
        let mut st = State {
            frame_size: frame.dimensions(),
            cx,
            cy,
            bw: clipped.w,
            bh: clipped.h,
            tw,
            th,
            px_per_sample,
            fft,
            window: hann(tw, th),
            target,
            a: vec![zero; n],
            b: vec![zero; n],
            filter: vec![zero; n],
            lambda: 0.0,
            sampler: Sampler::default(),
            patch: Vec::with_capacity(n),
            spec: vec![zero; n],
            resp: vec![0.0; n],
            monitor: LossMonitor::default(),
        };
        // The first patch and its perturbed copies, averaged with equal weight.
        let mut rng = ChaCha8Rng::seed_from_u64(p.seed);
        let copies = p.perturbations + 1;
        for k in 0..copies {
            let m = if k == 0 {
                [1.0, 0.0, 0.0, 1.0]
            } else {
                let rot = rng.random_range(-p.max_rotation..=p.max_rotation);
                let s = 1.0 + rng.random_range(-p.max_scale..=p.max_scale);
                let (sn, cs) = rot.sin_cos();
                [s * cs, -s * sn, s * sn, s * cs]
            };
            warped_grey(frame, (cx, cy), m, px_per_sample, (tw, th), &mut st.patch);
            preprocess(&mut st.patch, &st.window);
            st.fft.forward_real(&st.patch, &mut st.spec);
            let w = 1.0 / copies as f32;
            for ((a, b), (f, g)) in
                st.a.iter_mut()
                    .zip(st.b.iter_mut())
                    .zip(st.spec.iter().zip(&st.target))
            {
                *a += g * f.conj() * w;
                *b += Complex32::new(f.norm_sqr() * w, 0.0);
            }
        }
        let mean_energy = st.b.iter().map(|b| b.re as f64).sum::<f64>() / n as f64;
        st.lambda = (p.regularisation * mean_energy).max(1e-12) as f32;
        st.refresh_filter();
        self.state = Some(st);
        Ok(())
    }

    fn update(&mut self, frame: &RgbImage) -> Result<TrackOutcome, TrackError> {
        check_frame(frame, self.state.as_ref().map(|s| s.frame_size))?;
        let p = &self.params;
        let Some(st) = self.state.as_mut() else {
            return Err(TrackError::NotInitialised);
        };
        if !st.monitor.is_lost() {
            let (dx, dy, conf) = st.detect(frame, st.cx, st.cy, p.psr_exclusion);
            match st.monitor.assess(&p.loss, conf) {
                Verdict::Lost => return Ok(st.outcome(conf, true)),
                verdict => {
                    st.cx += dx;
                    st.cy += dy;
                    st.clamp_centre();
                    st.monitor.observe_motion(dx, dy);
                    if verdict == Verdict::Learn {
                        st.spectrum_at(frame, st.cx, st.cy);
                        st.learn(p.learning_rate as f32);
                    }
                    return Ok(st.outcome(conf, false));
                }
            }
        }
        // Lost: look around the predicted position, keep the best candidate.
        let (w, h) = (
            st.bw.max(st.tw as f64 * st.px_per_sample * 0.5),
            st.bh.max(st.th as f64 * st.px_per_sample * 0.5),
        );
        let frame_size = (st.frame_size.0 as f64, st.frame_size.1 as f64);
        // The monitor is taken out for the search so that the probe may borrow the rest
        // of the state mutably.
        let mut monitor = std::mem::take(&mut st.monitor);
        let search = monitor.search_lost(&p.loss, (st.cx, st.cy), (w, h), frame_size, |x, y| {
            let (dx, dy, conf) = st.detect(frame, x, y, p.psr_exclusion);
            (conf, dx, dy)
        });
        st.monitor = monitor;
        if let Some((cx, cy)) = search.reacquired_at {
            st.cx = cx;
            st.cy = cy;
            st.clamp_centre();
        }
        Ok(st.outcome(search.confidence, search.reacquired_at.is_none()))
    }

    fn name(&self) -> &'static str {
        "mosse"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tabulated_log_is_close() {
        let t = log_table();
        for i in 0..=2550 {
            let x = i as f32 * 0.1;
            assert!((log1p_grey(x, t) - (1.0 + x).ln()).abs() < 1e-3, "{x}");
        }
    }
}
