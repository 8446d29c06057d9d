//! The rendered camera: frames that agree with the world's geometry and the truth boxes.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use footsteps_core::{CameraFrame, Message};
use footsteps_sim::{CameraOutput, ObservationSource, Scenario, Simulator, StepOutput};
use std::path::Path;

fn scenario(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../scenarios/{name}.toml"));
    let mut s = Scenario::load(&path).unwrap();
    s.sensors.camera.output = CameraOutput::Images;
    s
}

/// Steps until the first camera frame at or after `t_s`, with its step.
fn frame_at(sim: &mut Simulator, t_s: f64) -> (CameraFrame, StepOutput) {
    loop {
        let out = sim.step(footsteps_core::Twist::ZERO);
        if out.stamp.as_secs_f64() < t_s {
            continue;
        }
        if let Some(frame) = out.messages.iter().find_map(|m| match m {
            Message::Camera(f) => Some(f.clone()),
            _ => None,
        }) {
            return (frame, out);
        }
    }
}

#[test]
fn a_rendered_frame_is_a_valid_camera_frame_with_the_leader_where_the_truth_says() {
    let mut sim = Simulator::new(&scenario("hallway"), 1).unwrap();
    let (frame, out) = frame_at(&mut sim, 1.0);
    frame.validate().unwrap();
    assert!(
        !out.messages.iter().any(|m| matches!(m, Message::People(_))),
        "images replace the ideal boxes"
    );
    if let Ok(dir) = std::env::var("FOOTSTEPS_RENDER_DUMP") {
        frame.rgb.save(Path::new(&dir).join("hallway.png")).unwrap();
    }
    let truth = &out.camera_truth[0];
    let leader = truth
        .labels
        .iter()
        .find(|l| matches!(l.source, ObservationSource::Person(id) if id.is_leader()))
        .expect("the leader stands in view at the bootstrap");
    let b = leader.true_box;
    // The depth inside the leader's box is the leader's, the depth beside it the wall's.
    let centre = frame
        .depth
        .get((b.x + 0.5 * b.w) as u32, (b.y + 0.4 * b.h) as u32)
        .unwrap() as f64;
    assert!(
        (centre - leader.true_depth_m).abs() < 0.1,
        "depth {centre} against {}",
        leader.true_depth_m
    );
    let beside = frame
        .depth
        .get(
            (b.x + b.w + 40.0).min(639.0) as u32,
            (b.y + 0.4 * b.h) as u32,
        )
        .unwrap() as f64;
    assert!(
        beside > centre + 0.5,
        "the wall behind is farther: {beside} vs {centre}"
    );
}

#[test]
fn the_same_seed_renders_the_same_pixels_and_another_seed_does_not() {
    let s = scenario("hallway");
    let a = frame_at(&mut Simulator::new(&s, 3).unwrap(), 0.5).0;
    let b = frame_at(&mut Simulator::new(&s, 3).unwrap(), 0.5).0;
    let c = frame_at(&mut Simulator::new(&s, 4).unwrap(), 0.5).0;
    assert_eq!(a, b);
    assert_ne!(a.rgb, c.rgb);
}

#[test]
fn a_render_parameter_outside_its_domain_is_refused_naming_it() {
    let mut s = scenario("hallway");
    s.sensors.camera.render.texture_contrast = 1.5;
    let Err(err) = Simulator::new(&s, 1) else {
        panic!("accepted")
    };
    let err = err.to_string();
    assert!(
        err.contains("sensors.camera.render.texture_contrast") && err.contains("1.5"),
        "{err}"
    );
    let mut s = scenario("hallway");
    s.sensors.camera.render.pixel_noise = f64::NAN;
    let Err(err) = Simulator::new(&s, 1) else {
        panic!("accepted")
    };
    let err = err.to_string();
    assert!(err.contains("sensors.camera.render.pixel_noise"), "{err}");
}

#[test]
fn a_scenario_file_asks_for_images_by_name_and_an_unknown_output_is_refused() {
    let dir = std::env::temp_dir().join(format!("footsteps-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/hallway.toml"),
    )
    .unwrap()
    .replace(
        "../maps/",
        &format!("{}/../../maps/", env!("CARGO_MANIFEST_DIR")),
    )
    .replace(
        "../testdata/",
        &format!("{}/../../testdata/", env!("CARGO_MANIFEST_DIR")),
    );
    for (output, ok) in [("images", true), ("pixels", false)] {
        let text = if base.contains("[sensors.camera]") {
            base.replace(
                "[sensors.camera]",
                &format!("[sensors.camera]\noutput = \"{output}\""),
            )
        } else {
            format!("{base}\n[sensors.camera]\noutput = \"{output}\"\n")
        };
        let file = dir.join(format!("{output}.toml"));
        std::fs::write(&file, text).unwrap();
        match Scenario::load(&file) {
            Ok(s) => {
                assert!(ok, "{output} accepted");
                assert_eq!(s.sensors.camera.output, CameraOutput::Images);
            }
            Err(e) => {
                assert!(!ok, "{output}: {e}");
                assert!(e.to_string().contains("pixels"), "{e}");
            }
        }
    }
}

#[test]
fn a_camera_that_hands_over_boxes_still_renders_on_request_and_keeps_its_boxes() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/hallway.toml");
    let mut sim = Simulator::new(&Scenario::load(&path).unwrap(), 1).unwrap();
    let (frame, truth) = sim.render_camera().unwrap();
    frame.validate().unwrap();
    assert!(
        truth
            .labels
            .iter()
            .any(|l| matches!(l.source, ObservationSource::Person(id) if id.is_leader()))
    );
    let mut kinds = (0, 0);
    while sim.time().as_secs_f64() < 1.0 {
        for m in sim.step(footsteps_core::Twist::ZERO).messages {
            match m {
                Message::People(_) => kinds.0 += 1,
                Message::Camera(_) => kinds.1 += 1,
                _ => {}
            }
        }
    }
    assert!(kinds.0 > 10 && kinds.1 == 0, "{kinds:?}");
}
