//! The SSD anchor boxes of the detector graph, generated here because tract cannot run the
//! graph's own anchor subgraph.
//!
//! Six feature maps (19, 10, 5, 3, 2, 1 cells per side) carry anchors of scales
//! `s_i = 0.2 + 0.75·i/5` (and `s_6 = 1`). The lowest layer has three anchors, `(0.1, 1)`,
//! `(s_0, 2)` and `(s_0, 0.5)` as (scale, aspect ratio); the others have ratios 1, 2, 1/2,
//! 3, 1/3 at `s_i` plus one of scale `√(s_i·s_{i+1})` at ratio 1. An anchor of scale `s`
//! and ratio `a` is `s/√a` high and `s·√a` wide, centred on its cell. The order is row,
//! column, anchor, which is the order of the graph's 1917 box encodings.

/// Cells per side of the six feature maps.
pub const GRID_SIZES: [usize; 6] = [19, 10, 5, 3, 2, 1];
/// Number of anchors, which is the number of box encodings the graph outputs.
pub const NUM_ANCHORS: usize = 1917;

/// One anchor in normalised image coordinates (0..1 over the whole image).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Anchor {
    /// Centre row (fraction of the image height).
    pub y_centre: f32,
    /// Centre column (fraction of the image width).
    pub x_centre: f32,
    /// Height (fraction of the image height).
    pub height: f32,
    /// Width (fraction of the image width).
    pub width: f32,
}

/// The (scale, aspect ratio) pairs of one feature map.
fn layer_specs(layer: usize) -> Vec<(f64, f64)> {
    let num_layers = GRID_SIZES.len();
    let scale = |i: usize| {
        if i < num_layers {
            0.2 + 0.75 * i as f64 / (num_layers - 1) as f64
        } else {
            1.0
        }
    };
    let s = scale(layer);
    if layer == 0 {
        return vec![(0.1, 1.0), (s, 2.0), (s, 0.5)];
    }
    let mut specs: Vec<(f64, f64)> = [1.0, 2.0, 0.5, 3.0, 1.0 / 3.0]
        .iter()
        .map(|&ar| (s, ar))
        .collect();
    specs.push(((s * scale(layer + 1)).sqrt(), 1.0));
    specs
}

/// All 1917 anchors in the graph's output order.
pub fn ssd_anchors() -> Vec<Anchor> {
    let mut anchors = Vec::with_capacity(NUM_ANCHORS);
    for (layer, &grid) in GRID_SIZES.iter().enumerate() {
        let specs = layer_specs(layer);
        for y in 0..grid {
            for x in 0..grid {
                for &(scale, ratio) in &specs {
                    anchors.push(Anchor {
                        y_centre: ((y as f64 + 0.5) / grid as f64) as f32,
                        x_centre: ((x as f64 + 0.5) / grid as f64) as f32,
                        height: (scale / ratio.sqrt()) as f32,
                        width: (scale * ratio.sqrt()) as f32,
                    });
                }
            }
        }
    }
    anchors
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn there_are_1917_anchors_with_the_expected_first_and_last() {
        let a = ssd_anchors();
        assert_eq!(a.len(), NUM_ANCHORS);
        // First anchor: cell (0,0) of the 19x19 map, scale 0.1, square.
        assert!((a[0].y_centre - 0.5 / 19.0).abs() < 1e-7);
        assert!((a[0].height - 0.1).abs() < 1e-7 && (a[0].width - 0.1).abs() < 1e-7);
        // Second anchor: scale 0.2, ratio 2, so 0.2/√2 high and 0.2·√2 wide.
        assert!((a[1].height - 0.2 / 2f32.sqrt()).abs() < 1e-6);
        assert!((a[1].width - 0.2 * 2f32.sqrt()).abs() < 1e-6);
        // Last anchor: the single 1x1 cell, interpolated scale √(0.95·1).
        let last = a[NUM_ANCHORS - 1];
        assert_eq!((last.y_centre, last.x_centre), (0.5, 0.5));
        assert!((last.height - 0.95f32.sqrt()).abs() < 1e-6);
        // The 10x10 map starts after 19·19·3 anchors with 6 per cell.
        let b = a[19 * 19 * 3];
        assert!((b.y_centre - 0.05).abs() < 1e-7 && (b.height - 0.35).abs() < 1e-6);
    }
}
