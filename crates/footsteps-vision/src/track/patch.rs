//! Sub-window sampling: a rectangle of the frame, resampled bilinearly to a fixed size.
//!
//! Trackers look at a window around the target that may stick out of the frame; the
//! border pixels are replicated there, which keeps the correlation responses free of
//! the strong artificial edge a zero fill would add.

use footsteps_core::RgbImage;

/// A window of the frame: centre and size in image pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Region {
    /// Centre column (px, continuous: pixel `k` covers `[k, k+1)`).
    pub cx: f64,
    /// Centre row (px).
    pub cy: f64,
    /// Width of the window in the image (px).
    pub w: f64,
    /// Height of the window in the image (px).
    pub h: f64,
}

/// Per output column (or row): the two source indices and the weight of the second.
fn axis_taps(
    centre: f64,
    extent: f64,
    out_len: usize,
    src_len: u32,
    taps: &mut Vec<(usize, usize, f32)>,
) {
    taps.clear();
    let step = extent / out_len as f64;
    let last = src_len.saturating_sub(1) as f64;
    for i in 0..out_len {
        // Output pixel centres map to source pixel centres; sample coordinates are in
        // index space, where pixel k's centre is k.
        let u = (centre + (i as f64 + 0.5 - out_len as f64 / 2.0) * step - 0.5).clamp(0.0, last);
        let i0 = u.floor();
        let f = (u - i0) as f32;
        let i0 = i0 as usize;
        let i1 = (i0 + 1).min(last as usize);
        taps.push((i0, i1, f));
    }
}

/// Reusable sampler (keeps its tap tables to avoid allocating every frame).
#[derive(Debug, Default, Clone)]
pub struct Sampler {
    xs: Vec<(usize, usize, f32)>,
    ys: Vec<(usize, usize, f32)>,
    row: Vec<f32>,
}

impl Sampler {
    /// Samples `region` of `frame` into planar R, G, B planes of `out_w × out_h` each
    /// (values 0–255), concatenated in `out` (length `3 · out_w · out_h`).
    pub fn rgb(
        &mut self,
        frame: &RgbImage,
        region: Region,
        out_w: usize,
        out_h: usize,
        out: &mut Vec<f32>,
    ) {
        let n = out_w * out_h;
        out.resize(3 * n, 0.0);
        axis_taps(region.cx, region.w, out_w, frame.width(), &mut self.xs);
        axis_taps(region.cy, region.h, out_h, frame.height(), &mut self.ys);
        let stride = frame.width() as usize * 3;
        let raw = frame.as_raw();
        let (r_plane, rest) = out.split_at_mut(n);
        let (g_plane, b_plane) = rest.split_at_mut(n);
        for (j, &(y0, y1, fy)) in self.ys.iter().enumerate() {
            let row0 = &raw[y0 * stride..(y0 + 1) * stride];
            let row1 = &raw[y1 * stride..(y1 + 1) * stride];
            for (i, &(x0, x1, fx)) in self.xs.iter().enumerate() {
                let k = j * out_w + i;
                let mut px = [0.0f32; 3];
                for (c, v) in px.iter_mut().enumerate() {
                    let a = row0[3 * x0 + c] as f32;
                    let b = row0[3 * x1 + c] as f32;
                    let cc = row1[3 * x0 + c] as f32;
                    let d = row1[3 * x1 + c] as f32;
                    let top = a + (b - a) * fx;
                    let bot = cc + (d - cc) * fx;
                    *v = top + (bot - top) * fy;
                }
                r_plane[k] = px[0];
                g_plane[k] = px[1];
                b_plane[k] = px[2];
            }
        }
    }

    /// Samples `region` of `frame` as grey levels (0–255, ITU-R 601 luma weights) into
    /// `out` (length `out_w · out_h`, row-major).
    pub fn grey(
        &mut self,
        frame: &RgbImage,
        region: Region,
        out_w: usize,
        out_h: usize,
        out: &mut Vec<f32>,
    ) {
        out.resize(out_w * out_h, 0.0);
        axis_taps(region.cx, region.w, out_w, frame.width(), &mut self.xs);
        axis_taps(region.cy, region.h, out_h, frame.height(), &mut self.ys);
        let stride = frame.width() as usize * 3;
        let raw = frame.as_raw();
        // The source columns the taps touch; taps are monotonic in x.
        let (lo, hi) = match (self.xs.first(), self.xs.last()) {
            (Some(a), Some(b)) => (a.0, b.1),
            _ => return,
        };
        let span = hi - lo + 1;
        self.row.resize(span, 0.0);
        for (j, &(y0, y1, fy)) in self.ys.iter().enumerate() {
            // Vertical blend first, once per source column, then the horizontal taps:
            // each source pixel's luma is computed once per output row, not per tap.
            let row0 = &raw[y0 * stride + 3 * lo..y0 * stride + 3 * (hi + 1)];
            let row1 = &raw[y1 * stride + 3 * lo..y1 * stride + 3 * (hi + 1)];
            for ((v, a), b) in self
                .row
                .iter_mut()
                .zip(row0.chunks_exact(3))
                .zip(row1.chunks_exact(3))
            {
                let la = 0.299 * a[0] as f32 + 0.587 * a[1] as f32 + 0.114 * a[2] as f32;
                let lb = 0.299 * b[0] as f32 + 0.587 * b[1] as f32 + 0.114 * b[2] as f32;
                *v = la + (lb - la) * fy;
            }
            let out_row = &mut out[j * out_w..(j + 1) * out_w];
            for (o, &(x0, x1, fx)) in out_row.iter_mut().zip(&self.xs) {
                let (a, b) = (self.row[x0 - lo], self.row[x1 - lo]);
                *o = a + (b - a) * fx;
            }
        }
    }
}

/// Grey levels of planar RGB (as written by [`Sampler::rgb`]).
pub fn grey_from_planar(rgb: &[f32], out: &mut Vec<f32>) {
    let n = rgb.len() / 3;
    out.resize(n, 0.0);
    let (r, rest) = rgb.split_at(n);
    let (g, b) = rest.split_at(n);
    for i in 0..n {
        out[i] = 0.299 * r[i] + 0.587 * g[i] + 0.114 * b[i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identity_sampling_copies_pixels_and_replicates_borders() {
        let img = RgbImage::from_fn(8, 6, |x, y| image::Rgb([(x * 10) as u8, (y * 10) as u8, 7]));
        let mut s = Sampler::default();
        let mut out = Vec::new();
        // A window exactly on pixels 2..6 × 1..4 at scale 1.
        s.rgb(
            &img,
            Region {
                cx: 4.0,
                cy: 2.5,
                w: 4.0,
                h: 3.0,
            },
            4,
            3,
            &mut out,
        );
        assert_eq!(&out[0..4], &[20.0, 30.0, 40.0, 50.0]);
        assert_eq!(out[12], 10.0); // G plane, first row is y = 1.
        // Far outside on the left: every sample is the border column.
        s.rgb(
            &img,
            Region {
                cx: -50.0,
                cy: 3.0,
                w: 4.0,
                h: 2.0,
            },
            4,
            2,
            &mut out,
        );
        assert!(out[..8].iter().all(|&v| v == 0.0));
        let mut grey = Vec::new();
        s.grey(
            &img,
            Region {
                cx: 4.0,
                cy: 2.5,
                w: 4.0,
                h: 3.0,
            },
            4,
            3,
            &mut grey,
        );
        let expect = 0.299 * 20.0 + 0.587 * 10.0 + 0.114 * 7.0;
        assert!((grey[0] - expect).abs() < 1e-4);
    }
}
