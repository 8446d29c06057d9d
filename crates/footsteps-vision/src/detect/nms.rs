//! Box decoding and greedy non-maximum suppression for the SSD outputs.

use super::anchors::Anchor;

/// Scales of the Faster R-CNN box coder the detector was trained with (y, x, h, w).
const BOX_CODER_SCALES: [f32; 4] = [10.0, 10.0, 5.0, 5.0];

/// A box in normalised image coordinates: (ymin, xmin, ymax, xmax).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormBox {
    /// Top edge (fraction of the height).
    pub ymin: f32,
    /// Left edge (fraction of the width).
    pub xmin: f32,
    /// Bottom edge (fraction of the height).
    pub ymax: f32,
    /// Right edge (fraction of the width).
    pub xmax: f32,
}

impl NormBox {
    /// Area (may be 0 for degenerate boxes).
    fn area(&self) -> f32 {
        (self.ymax - self.ymin).max(0.0) * (self.xmax - self.xmin).max(0.0)
    }

    /// Intersection over union, 0 when the union is empty.
    pub fn iou(&self, other: &NormBox) -> f32 {
        let ih = (self.ymax.min(other.ymax) - self.ymin.max(other.ymin)).max(0.0);
        let iw = (self.xmax.min(other.xmax) - self.xmin.max(other.xmin)).max(0.0);
        let inter = ih * iw;
        let union = self.area() + other.area() - inter;
        if union > 0.0 { inter / union } else { 0.0 }
    }

    /// The box clipped to the unit square.
    pub fn clipped(&self) -> NormBox {
        NormBox {
            ymin: self.ymin.clamp(0.0, 1.0),
            xmin: self.xmin.clamp(0.0, 1.0),
            ymax: self.ymax.clamp(0.0, 1.0),
            xmax: self.xmax.clamp(0.0, 1.0),
        }
    }
}

/// Decodes one box encoding (ty, tx, th, tw) relative to its anchor.
pub fn decode(encoding: [f32; 4], anchor: &Anchor) -> NormBox {
    let [ty, tx, th, tw] = encoding;
    let yc = ty / BOX_CODER_SCALES[0] * anchor.height + anchor.y_centre;
    let xc = tx / BOX_CODER_SCALES[1] * anchor.width + anchor.x_centre;
    let h = (th / BOX_CODER_SCALES[2]).exp() * anchor.height;
    let w = (tw / BOX_CODER_SCALES[3]).exp() * anchor.width;
    NormBox {
        ymin: yc - 0.5 * h,
        xmin: xc - 0.5 * w,
        ymax: yc + 0.5 * h,
        xmax: xc + 0.5 * w,
    }
}

/// Greedy NMS: visits candidates by decreasing score (ties by index, so the result is
/// deterministic) and keeps one unless it overlaps a kept box by more than `iou_threshold`.
/// Returns the indices kept, best first, at most `max_out`.
pub fn non_max_suppression(
    boxes: &[NormBox],
    scores: &[f32],
    iou_threshold: f32,
    max_out: usize,
) -> Vec<usize> {
    let mut order: Vec<usize> = (0..boxes.len().min(scores.len())).collect();
    order.sort_by(|&a, &b| scores[b].total_cmp(&scores[a]).then(a.cmp(&b)));
    let mut kept: Vec<usize> = Vec::new();
    for i in order {
        if kept.len() >= max_out {
            break;
        }
        if kept
            .iter()
            .all(|&k| boxes[k].iou(&boxes[i]) <= iou_threshold)
        {
            kept.push(i);
        }
    }
    kept
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { rng_seed: proptest::test_runner::RngSeed::Fixed(20261217), ..ProptestConfig::default() })]
        #[test]
        fn kept_boxes_are_sorted_and_overlap_at_most_the_threshold(
            raw in proptest::collection::vec((0.0..1.0f32, 0.0..1.0f32, 0.01..0.5f32, 0.01..0.5f32, 0.0..1.0f32), 0..40),
            iou in 0.1..0.9f32,
        ) {
            let boxes: Vec<NormBox> = raw.iter().map(|&(y, x, h, w, _)| NormBox { ymin: y, xmin: x, ymax: y + h, xmax: x + w }).collect();
            let scores: Vec<f32> = raw.iter().map(|r| r.4).collect();
            let kept = non_max_suppression(&boxes, &scores, iou, 100);
            prop_assert!(kept.windows(2).all(|w| scores[w[0]] >= scores[w[1]]));
            for (i, &a) in kept.iter().enumerate() {
                for &b in &kept[i + 1..] {
                    prop_assert!(boxes[a].iou(&boxes[b]) <= iou);
                }
            }
            // Every dropped box overlaps a kept box with a score at least its own.
            for j in 0..boxes.len() {
                if !kept.contains(&j) {
                    prop_assert!(kept.iter().any(|&k| scores[k] >= scores[j] && boxes[k].iou(&boxes[j]) > iou));
                }
            }
        }
    }

    #[test]
    fn zero_encoding_decodes_to_the_anchor() {
        let a = Anchor {
            y_centre: 0.5,
            x_centre: 0.25,
            height: 0.2,
            width: 0.1,
        };
        let b = decode([0.0; 4], &a);
        assert!((b.ymin - 0.4).abs() < 1e-6 && (b.xmax - 0.3).abs() < 1e-6);
    }

    #[test]
    fn nms_drops_the_weaker_of_two_overlapping_boxes_and_keeps_a_distant_one() {
        let b = |x: f32| NormBox {
            ymin: 0.0,
            xmin: x,
            ymax: 0.5,
            xmax: x + 0.2,
        };
        let boxes = [b(0.0), b(0.01), b(0.6)];
        let kept = non_max_suppression(&boxes, &[0.8, 0.9, 0.5], 0.6, 10);
        assert_eq!(kept, vec![1, 2]);
        assert_eq!(
            non_max_suppression(&boxes, &[0.8, 0.9, 0.5], 0.6, 1),
            vec![1]
        );
    }
}
