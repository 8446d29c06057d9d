//! The shipped scenarios load, and a run is deterministic.
#![allow(clippy::unwrap_used)]

use footsteps_core::{Message, Twist};
use footsteps_sim::{Scenario, Simulator};
use std::path::PathBuf;

fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

#[test]
fn the_hallway_demo_loads_and_runs_with_all_sensors() {
    let scenario = Scenario::load(&repo("scenarios/hallway.toml")).unwrap();
    assert_eq!(scenario.name, "hallway");
    let mut sim = Simulator::new(&scenario, 7).unwrap();
    let (mut scans, mut odom, mut people) = (0, 0, 0);
    let mut leader_seen = 0;
    for _ in 0..300 {
        let out = sim.step(Twist::ZERO);
        for m in &out.messages {
            match m {
                Message::Scan(_) => scans += 1,
                Message::Odometry(_) => odom += 1,
                Message::People(p) => {
                    people += 1;
                    leader_seen += p.observations.iter().filter(|o| o.crop.is_some()).count();
                }
                Message::Camera(_) => {}
            }
        }
    }
    // 3 s: 20 Hz scans, 50 Hz odometry, 15 Hz camera.
    assert_eq!((scans, odom, people), (60, 150, 45));
    assert!(leader_seen >= 35, "{leader_seen}");
}

#[test]
fn every_shipped_scenario_loads_and_runs_its_first_seconds() {
    let mut names = Vec::new();
    for entry in std::fs::read_dir(repo("scenarios")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let scenario = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
            let mut sim = Simulator::new(&scenario, 1).unwrap();
            for _ in 0..100 {
                let out = sim.step(Twist::ZERO);
                assert!(
                    out.events
                        .iter()
                        .all(|e| !matches!(e, footsteps_sim::SimEvent::Collision { .. })),
                    "{}",
                    scenario.name
                );
            }
            names.push(scenario.name);
        }
    }
    names.sort();
    assert_eq!(
        names,
        [
            "a_occlusion",
            "b_crossing",
            "c_right_turn",
            "d_obstacle",
            "e_long_stop",
            "f_too_fast",
            "g_teach_repeat",
            "hallway",
            "lab"
        ]
    );
}
