//! Bad input to the trackers: clear errors, never panics; and tracking of known shifts.

#![allow(clippy::unwrap_used)]

use footsteps_core::{BoxPx, RgbImage};
use footsteps_vision::track::{TrackError, TrackerKind};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A smooth random texture (blurred noise), so every window has structure.
fn texture(w: u32, h: u32, seed: u64) -> RgbImage {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (gw, gh) = (w / 8 + 2, h / 8 + 2);
    let grid: Vec<[f32; 3]> = (0..gw * gh)
        .map(|_| [rng.random(), rng.random(), rng.random()])
        .collect();
    RgbImage::from_fn(w, h, |x, y| {
        let (fx, fy) = (x as f32 / 8.0, y as f32 / 8.0);
        let (x0, y0) = (fx as u32, fy as u32);
        let (tx, ty) = (fx - x0 as f32, fy - y0 as f32);
        let at = |i: u32, j: u32, c: usize| grid[(j * gw + i) as usize][c];
        let mut px = [0u8; 3];
        for (c, p) in px.iter_mut().enumerate() {
            let top = at(x0, y0, c) * (1.0 - tx) + at(x0 + 1, y0, c) * tx;
            let bot = at(x0, y0 + 1, c) * (1.0 - tx) + at(x0 + 1, y0 + 1, c) * tx;
            *p = (30.0 + 200.0 * (top * (1.0 - ty) + bot * ty)) as u8;
        }
        image::Rgb(px)
    })
}

/// `img` moved by (dx, dy) whole pixels (border replicated).
fn shifted(img: &RgbImage, dx: i64, dy: i64) -> RgbImage {
    let (w, h) = img.dimensions();
    RgbImage::from_fn(w, h, |x, y| {
        let sx = (x as i64 - dx).clamp(0, w as i64 - 1) as u32;
        let sy = (y as i64 - dy).clamp(0, h as i64 - 1) as u32;
        *img.get_pixel(sx, sy)
    })
}

#[test]
fn invalid_initial_boxes_are_refused() {
    let img = texture(160, 120, 1);
    let bad = [
        (BoxPx::new(10.0, 10.0, 0.0, 20.0), "zero"),
        (BoxPx::new(10.0, 10.0, 20.0, -3.0), "negative"),
        (BoxPx::new(f64::NAN, 10.0, 20.0, 20.0), "finite"),
        (BoxPx::new(10.0, 10.0, f64::INFINITY, 20.0), "finite"),
        (BoxPx::new(500.0, 10.0, 20.0, 20.0), "outside"),
        (BoxPx::new(-50.0, -50.0, 20.0, 20.0), "outside"),
        (BoxPx::new(158.0, 10.0, 20.0, 20.0), "smaller"),
    ];
    for kind in TrackerKind::ALL {
        for (bbox, why) in bad {
            let mut t = kind.create();
            match t.init(&img, bbox) {
                Err(TrackError::InvalidBox {
                    reason,
                    width_px: 160,
                    height_px: 120,
                    ..
                }) => {
                    assert!(reason.contains(why), "{kind} {bbox:?}: {reason}")
                }
                other => panic!("{kind} {bbox:?}: {other:?}"),
            }
            // Still uninitialised afterwards.
            assert_eq!(t.update(&img), Err(TrackError::NotInitialised), "{kind}");
        }
        let empty = RgbImage::new(0, 0);
        assert!(matches!(
            kind.create().init(&empty, BoxPx::new(0.0, 0.0, 5.0, 5.0)),
            Err(TrackError::InvalidBox { .. })
        ));
    }
}

#[test]
fn update_before_init_and_frame_size_changes_are_errors() {
    let img = texture(160, 120, 2);
    for kind in TrackerKind::ALL {
        let mut t = kind.create();
        assert_eq!(t.update(&img), Err(TrackError::NotInitialised));
        t.init(&img, BoxPx::new(50.0, 30.0, 40.0, 50.0)).unwrap();
        let other = texture(120, 160, 2);
        assert_eq!(
            t.update(&other),
            Err(TrackError::FrameSizeChanged {
                expected_w: 160,
                expected_h: 120,
                actual_w: 120,
                actual_h: 160
            })
        );
        // The tracker is still usable on frames of the right size.
        assert!(t.update(&img).is_ok());
        assert_eq!(t.name(), kind.name());
    }
}

#[test]
fn tracker_names_parse() {
    for kind in TrackerKind::ALL {
        assert_eq!(kind.name().parse::<TrackerKind>(), Ok(kind));
        assert_eq!(kind.name().to_uppercase().parse::<TrackerKind>(), Ok(kind));
    }
    let err = "medianflow".parse::<TrackerKind>().unwrap_err();
    assert!(err.to_string().contains("medianflow"));
}

#[test]
fn boxes_partly_outside_are_clipped_and_tracked() {
    let img = texture(200, 150, 3);
    for kind in TrackerKind::ALL {
        let mut t = kind.create();
        t.init(&img, BoxPx::new(-20.0, -10.0, 60.0, 60.0)).unwrap();
        let o = t.update(&img).unwrap();
        // Clipped to (0, 0, 40, 50) at init; on the same frame it stays there.
        assert!(
            (o.bbox.x - 0.0).abs() < 1.5 && (o.bbox.y - 0.0).abs() < 1.5,
            "{kind}: {o:?}"
        );
        assert!(
            (o.bbox.w - 40.0).abs() < 3.0 && (o.bbox.h - 50.0).abs() < 3.0,
            "{kind}: {o:?}"
        );
        assert!(!o.lost);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, rng_seed: proptest::test_runner::RngSeed::Fixed(20261217), ..ProptestConfig::default() })]

    /// A textured frame shifted by a few pixels: every tracker follows the shift.
    #[test]
    fn trackers_follow_a_known_shift(seed in 0u64..1000, dx in -6i64..=6, dy in -6i64..=6,
                                     x in 60.0f64..120.0, y in 50.0f64..90.0,
                                     w in 30.0f64..60.0, h in 30.0f64..70.0) {
        let img = texture(240, 200, seed);
        let moved = shifted(&img, dx, dy);
        for kind in TrackerKind::ALL {
            let mut t = kind.create();
            t.init(&img, BoxPx::new(x, y, w, h)).unwrap();
            let o = t.update(&moved).unwrap();
            prop_assert!(!o.lost, "{kind}: {o:?}");
            prop_assert!(o.confidence.is_finite());
            let (ex, ey) = (x + dx as f64, y + dy as f64);
            // The box's centre, not its corner, is tracked: compare centres.
            let (cx, cy) = o.bbox.centre();
            let (tx, ty) = (ex + w / 2.0, ey + h / 2.0);
            prop_assert!((cx - tx).abs() < 1.5 && (cy - ty).abs() < 1.5,
                "{kind}: centre ({cx:.2},{cy:.2}) expected ({tx:.2},{ty:.2})");
        }
    }
}
