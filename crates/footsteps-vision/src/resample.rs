//! Antialiased bilinear resizing of an 8-bit RGB image straight to `f32` values.
//!
//! Both networks want a fixed-size float input (300×300 for the detector, 224×224 for the
//! embedder). The reference detections were made on frames shrunk with PIL's bilinear
//! filter, which is antialiased: when shrinking by a factor `s` the triangle filter is
//! stretched to a support of `s` source pixels, so every source pixel contributes. The
//! `image` crate's `Triangle` filter computes the same weights, but through a generic path
//! (a float intermediate image of four channels, then a rounding back to `u8`) that costs
//! as much as a sixth of the detector's network time. This module computes the weights
//! once per axis, runs the two separable passes on three channels and hands back floats
//! without the rounding, which the callers map to the network's normalisation as they
//! write the tensor.

/// The source samples and weights behind one output sample along one axis.
#[derive(Debug, Clone)]
struct Taps {
    /// First source index.
    start: usize,
    /// Normalised weights of sources `start`, `start + 1`, ….
    weights: Vec<f32>,
}

/// The triangle (bilinear) kernel: 1 − |x| on [−1, 1], 0 elsewhere.
fn triangle(x: f64) -> f64 {
    let x = x.abs();
    if x < 1.0 { 1.0 - x } else { 0.0 }
}

/// The taps of every output sample when resampling `in_size` samples to `out_size`
/// (both non-zero): output `i` is centred on source coordinate `(i + 0.5)·scale`, and the
/// kernel is widened by the scale when shrinking, as PIL does.
fn axis_taps(in_size: usize, out_size: usize) -> Vec<Taps> {
    let scale = in_size as f64 / out_size as f64;
    let filter_scale = scale.max(1.0);
    let support = filter_scale;
    (0..out_size)
        .map(|i| {
            let centre = (i as f64 + 0.5) * scale;
            // Source pixel j covers [j, j + 1); its centre is j + 0.5.
            let first = ((centre - support + 0.5).floor().max(0.0)) as usize;
            let end = ((centre + support + 0.5).floor() as usize).min(in_size);
            let first = first.min(end.saturating_sub(1));
            let raw: Vec<f64> = (first..end)
                .map(|j| triangle((j as f64 - centre + 0.5) / filter_scale))
                .collect();
            let total: f64 = raw.iter().sum();
            let weights = if total > 0.0 {
                raw.iter().map(|w| (w / total) as f32).collect()
            } else {
                // Cannot happen for non-empty axes (the nearest source always has a
                // positive weight); fall back to that nearest source all the same.
                let mut w = vec![0.0; raw.len()];
                if let Some(first) = w.first_mut() {
                    *first = 1.0;
                }
                w
            };
            Taps {
                start: first,
                weights,
            }
        })
        .collect()
}

/// Resizes `image` to `out_width`×`out_height` with the antialiased bilinear filter and
/// writes the result into `out` as interleaved RGB floats in 0..=255 (row-major, length
/// `out_width·out_height·3`). Does nothing when a size is zero or `out` is too short.
pub fn resize_rgb_f32(image: &image::RgbImage, out_width: u32, out_height: u32, out: &mut [f32]) {
    let (in_w, in_h) = (image.width() as usize, image.height() as usize);
    let (out_w, out_h) = (out_width as usize, out_height as usize);
    let row_len = out_w * 3;
    if in_w == 0 || in_h == 0 || out_w == 0 || out_h == 0 || out.len() < row_len * out_h {
        return;
    }
    let src = image.as_raw();
    let columns = axis_taps(in_w, out_w);
    let rows = axis_taps(in_h, out_h);
    // Horizontal pass over the source rows that the vertical pass will read.
    let first_row = rows.first().map_or(0, |t| t.start);
    let last_row = rows
        .last()
        .map_or(0, |t| t.start + t.weights.len())
        .min(in_h);
    let mut wide = vec![0.0f32; (last_row - first_row) * row_len];
    for (y, line) in (first_row..last_row).zip(wide.chunks_exact_mut(row_len)) {
        let src_row = &src[y * in_w * 3..(y + 1) * in_w * 3];
        for (taps, px) in columns.iter().zip(line.chunks_exact_mut(3)) {
            let (mut r, mut g, mut b) = (0.0f32, 0.0f32, 0.0f32);
            let window = &src_row[taps.start * 3..(taps.start + taps.weights.len()) * 3];
            for (w, s) in taps.weights.iter().zip(window.chunks_exact(3)) {
                r += w * f32::from(s[0]);
                g += w * f32::from(s[1]);
                b += w * f32::from(s[2]);
            }
            px[0] = r;
            px[1] = g;
            px[2] = b;
        }
    }
    // Vertical pass: each output row is a weighted sum of whole intermediate rows, a loop
    // the compiler vectorises.
    for (taps, dst) in rows.iter().zip(out.chunks_exact_mut(row_len)) {
        dst.fill(0.0);
        for (k, &w) in taps.weights.iter().enumerate() {
            let y = taps.start + k - first_row;
            let line = &wide[y * row_len..(y + 1) * row_len];
            for (d, s) in dst.iter_mut().zip(line) {
                *d += w * s;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::imageops::FilterType;
    use proptest::prelude::*;

    fn pattern(w: u32, h: u32, seed: u32) -> image::RgbImage {
        image::RgbImage::from_fn(w, h, |x, y| {
            let v = x.wrapping_mul(31) ^ y.wrapping_mul(17) ^ seed;
            image::Rgb([
                (v % 256) as u8,
                ((v / 3 + x) % 256) as u8,
                ((v / 7 + 5 * y) % 256) as u8,
            ])
        })
    }

    /// The largest difference from the `image` crate's Triangle resize, which rounds to
    /// whole grey levels, so up to 0.5 plus float noise is agreement.
    fn max_diff_to_image_crate(img: &image::RgbImage, w: u32, h: u32) -> f32 {
        let reference = image::imageops::resize(img, w, h, FilterType::Triangle);
        let mut ours = vec![0.0f32; (w * h * 3) as usize];
        resize_rgb_f32(img, w, h, &mut ours);
        reference
            .as_raw()
            .iter()
            .zip(&ours)
            .map(|(&r, &o)| (f32::from(r) - o).abs())
            .fold(0.0, f32::max)
    }

    #[test]
    fn matches_the_image_crate_when_shrinking_a_frame() {
        let frame = pattern(854, 480, 3);
        let d = max_diff_to_image_crate(&frame, 300, 300);
        assert!(d <= 0.51, "max difference {d}");
    }

    #[test]
    fn matches_the_image_crate_when_enlarging_a_crop() {
        let crop = pattern(61, 143, 9);
        let d = max_diff_to_image_crate(&crop, 224, 224);
        assert!(d <= 0.51, "max difference {d}");
    }

    #[test]
    fn same_size_is_the_identity() {
        let img = pattern(40, 30, 1);
        let mut out = vec![0.0f32; 40 * 30 * 3];
        resize_rgb_f32(&img, 40, 30, &mut out);
        for (&a, &b) in img.as_raw().iter().zip(&out) {
            assert!((f32::from(a) - b).abs() < 1e-3);
        }
    }

    #[test]
    fn short_output_buffer_is_left_alone() {
        let img = pattern(10, 10, 1);
        let mut out = vec![-1.0f32; 10];
        resize_rgb_f32(&img, 4, 4, &mut out);
        assert!(out.iter().all(|&v| v == -1.0));
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, rng_seed: proptest::test_runner::RngSeed::Fixed(20261217), ..ProptestConfig::default() })]
        #[test]
        fn weights_are_a_partition_of_unity(in_size in 1usize..900, out_size in 1usize..400) {
            for t in axis_taps(in_size, out_size) {
                let sum: f32 = t.weights.iter().sum();
                prop_assert!((sum - 1.0).abs() < 1e-5);
                prop_assert!(t.weights.iter().all(|&w| w >= 0.0));
                prop_assert!(t.start + t.weights.len() <= in_size);
                prop_assert!(!t.weights.is_empty());
            }
        }

        #[test]
        fn agrees_with_the_image_crate(w in 1u32..120, h in 1u32..120, ow in 1u32..80, oh in 1u32..80, seed in 0u32..1000) {
            let img = pattern(w, h, seed);
            let d = max_diff_to_image_crate(&img, ow, oh);
            prop_assert!(d <= 0.51, "max difference {}", d);
        }
    }
}
