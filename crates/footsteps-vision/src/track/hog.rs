//! A compact histogram-of-oriented-gradients (HOG) cell descriptor, FHOG-like.
//!
//! Per cell of `cell × cell` pixels: 9 contrast-insensitive orientation bins (0–π),
//! each pixel's gradient magnitude split between its two nearest bins and, bilinearly,
//! between the four nearest cells (so features change smoothly with sub-cell shifts,
//! which keeps correlation peaks sharp and unbiased). Each cell's histogram is then
//! normalised by the gradient energy of the four 2 × 2 blocks that contain it, truncated
//! at 0.2 and the four normalised copies summed (as in Felzenszwalb's FHOG, without its
//! contrast-sensitive and texture channels, which would cost FFTs for little gain here).

/// Orientation bins per cell.
pub const HOG_BINS: usize = 9;

/// Scratch buffers of the HOG computation (reused between frames).
#[derive(Debug, Default, Clone)]
pub struct HogScratch {
    hist: Vec<f32>,
    energy: Vec<f32>,
}

/// A fast `atan2` approximation (max error ≈ 0.0015 rad), enough for binning.
fn fast_atan2(y: f32, x: f32) -> f32 {
    use std::f32::consts::{FRAC_PI_2, PI};
    let ax = x.abs();
    let ay = y.abs();
    let (mn, mx) = if ax < ay { (ax, ay) } else { (ay, ax) };
    if mx == 0.0 {
        return 0.0;
    }
    let a = mn / mx;
    let s = a * a;
    let mut r = ((-0.046_496_473 * s + 0.159_314_22) * s - 0.327_622_77) * s * a + a;
    if ay > ax {
        r = FRAC_PI_2 - r;
    }
    if x < 0.0 {
        r = PI - r;
    }
    if y < 0.0 { -r } else { r }
}

/// `floor` for the small finite values here, without the libm call `f32::floor` makes.
#[inline]
fn fast_floor(v: f32) -> isize {
    let i = v as isize;
    if (i as f32) > v { i - 1 } else { i }
}

/// HOG of the row-major grey patch `grey` (`pw × ph` pixels, both multiples of `cell`),
/// written channel-major into `out` (`HOG_BINS` planes of `(pw/cell) × (ph/cell)` cells).
pub fn hog(
    grey: &[f32],
    pw: usize,
    ph: usize,
    cell: usize,
    scratch: &mut HogScratch,
    out: &mut [f32],
) {
    let (cw, chh) = (pw / cell, ph / cell);
    let ncell = cw * chh;
    debug_assert!(out.len() >= HOG_BINS * ncell);
    scratch.hist.clear();
    scratch.hist.resize(HOG_BINS * ncell, 0.0);
    let hist = &mut scratch.hist;
    let bin_width = std::f32::consts::PI / HOG_BINS as f32;
    let inv_cell = 1.0 / cell as f32;
    for y in 0..ph {
        let ym = y.saturating_sub(1);
        let yp = (y + 1).min(ph - 1);
        let fy = (y as f32 + 0.5) * inv_cell - 0.5;
        let cy0 = fast_floor(fy);
        let wy1 = fy - cy0 as f32;
        for x in 0..pw {
            let xm = x.saturating_sub(1);
            let xp = (x + 1).min(pw - 1);
            let gx = grey[y * pw + xp] - grey[y * pw + xm];
            let gy = grey[yp * pw + x] - grey[ym * pw + x];
            let mag = (gx * gx + gy * gy).sqrt();
            if mag == 0.0 {
                continue;
            }
            let mut theta = fast_atan2(gy, gx);
            if theta < 0.0 {
                theta += std::f32::consts::PI;
            }
            let b = theta / bin_width - 0.5;
            let b0f = fast_floor(b);
            let wb1 = b - b0f as f32;
            let b0 = b0f.rem_euclid(HOG_BINS as isize) as usize;
            let b1 = (b0 + 1) % HOG_BINS;
            let fx = (x as f32 + 0.5) * inv_cell - 0.5;
            let cx0 = fast_floor(fx);
            let wx1 = fx - cx0 as f32;
            for (dy, wy) in [(0isize, 1.0 - wy1), (1, wy1)] {
                let cy = cy0 + dy;
                if cy < 0 || cy >= chh as isize {
                    continue;
                }
                for (dx, wx) in [(0isize, 1.0 - wx1), (1, wx1)] {
                    let cx = cx0 + dx;
                    if cx < 0 || cx >= cw as isize {
                        continue;
                    }
                    let c = cy as usize * cw + cx as usize;
                    let m = mag * wy * wx;
                    hist[b0 * ncell + c] += m * (1.0 - wb1);
                    hist[b1 * ncell + c] += m * wb1;
                }
            }
        }
    }
    scratch.energy.clear();
    scratch.energy.resize(ncell, 0.0);
    for b in 0..HOG_BINS {
        for (e, h) in scratch
            .energy
            .iter_mut()
            .zip(&hist[b * ncell..(b + 1) * ncell])
        {
            *e += h * h;
        }
    }
    let energy = &scratch.energy;
    let at = |x: isize, y: isize| -> f32 {
        let xc = x.clamp(0, cw as isize - 1) as usize;
        let yc = y.clamp(0, chh as isize - 1) as usize;
        energy[yc * cw + xc]
    };
    for y in 0..chh as isize {
        for x in 0..cw as isize {
            // The four 2 × 2 blocks containing cell (x, y).
            let mut inv = [0.0f32; 4];
            for (k, (ox, oy)) in [(-1isize, -1isize), (0, -1), (-1, 0), (0, 0)]
                .into_iter()
                .enumerate()
            {
                let e = at(x + ox, y + oy)
                    + at(x + ox + 1, y + oy)
                    + at(x + ox, y + oy + 1)
                    + at(x + ox + 1, y + oy + 1);
                inv[k] = 1.0 / (e + 1e-4).sqrt();
            }
            let c = y as usize * cw + x as usize;
            for b in 0..HOG_BINS {
                let h = hist[b * ncell + c];
                let v: f32 = inv.iter().map(|n| (h * n).min(0.2)).sum();
                out[b * ncell + c] = 0.5 * v;
            }
        }
    }
}

/// Mean of a row-major `pw × ph` plane over each `cell × cell` cell, times `scale`, plus
/// `offset`, written into `out` (`(pw/cell) × (ph/cell)`).
pub fn cell_means(
    plane: &[f32],
    pw: usize,
    ph: usize,
    cell: usize,
    scale: f32,
    offset: f32,
    out: &mut [f32],
) {
    let cw = pw / cell;
    let chh = ph / cell;
    out[..cw * chh].fill(0.0);
    for y in 0..chh * cell {
        let row = &plane[y * pw..y * pw + cw * cell];
        let orow = &mut out[(y / cell) * cw..(y / cell + 1) * cw];
        for (cx, chunk) in row.chunks_exact(cell).enumerate() {
            orow[cx] += chunk.iter().sum::<f32>();
        }
    }
    let k = scale / (cell * cell) as f32;
    for v in &mut out[..cw * chh] {
        *v = *v * k + offset;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atan_approximation_is_close() {
        for i in 0..100 {
            let a = -3.1 + 0.062 * i as f32;
            let (y, x) = (a.sin() * 3.0, a.cos() * 3.0);
            assert!((fast_atan2(y, x) - y.atan2(x)).abs() < 2e-3, "{a}");
        }
    }

    #[test]
    fn vertical_edges_fill_the_horizontal_gradient_bin() {
        // Vertical stripes: gradients are horizontal (θ = 0 or π), i.e. bins 0 and 8.
        let (pw, ph, cell) = (32, 16, 4);
        let grey: Vec<f32> = (0..pw * ph)
            .map(|i| if (i % pw) / 4 % 2 == 0 { 200.0 } else { 20.0 })
            .collect();
        let mut out = vec![0.0; HOG_BINS * 8 * 4];
        hog(&grey, pw, ph, cell, &mut HogScratch::default(), &mut out);
        let ncell = 32;
        let sum = |b: usize| out[b * ncell..(b + 1) * ncell].iter().sum::<f32>();
        let horizontal = sum(0) + sum(8);
        let vertical = sum(4);
        assert!(
            horizontal > 10.0 * vertical.max(1e-3),
            "{horizontal} {vertical}"
        );
        assert!(out.iter().all(|v| (0.0..=0.4001).contains(v)));
        let mut means = vec![0.0; 32];
        cell_means(&grey, pw, ph, cell, 1.0 / 255.0, -0.5, &mut means);
        assert!((means[0] - (200.0 / 255.0 - 0.5)).abs() < 1e-5);
    }
}
