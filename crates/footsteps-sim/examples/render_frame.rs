//! Writes what the rendered camera sees in a scenario at given times, with the robot
//! standing at its start: `cargo run -p footsteps-sim --example render_frame --
//! scenarios/hallway.toml OUT_DIR 1 5 10` writes `OUT_DIR/frame_<t>s.png` and prints
//! each frame's truth boxes.

use footsteps_core::Twist;
use footsteps_sim::{Scenario, Simulator};
use std::path::{Path, PathBuf};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [scenario, out, times @ ..] = args.as_slice() else {
        return Err("usage: render_frame SCENARIO.toml OUT_DIR T_S...".into());
    };
    let scenario = Scenario::load(Path::new(scenario))?;
    let out = PathBuf::from(out);
    std::fs::create_dir_all(&out)?;
    let mut sim = Simulator::new(&scenario, scenario.seed)?;
    for t in times {
        let t_s: f64 = t.parse().map_err(|e| format!("time `{t}`: {e}"))?;
        while sim.time().as_secs_f64() < t_s && !sim.is_finished() {
            sim.step(Twist::ZERO);
        }
        let (frame, truth) = sim.render_camera()?;
        let file = out.join(format!("frame_{t}s.png"));
        frame.rgb.save(&file)?;
        println!("{}", file.display());
        for label in &truth.labels {
            let b = label.true_box;
            println!(
                "  {:?}: box x {:.0} y {:.0} w {:.0} h {:.0}, {:.0} % visible, depth {:.2} m",
                label.source,
                b.x,
                b.y,
                b.w,
                b.h,
                100.0 * label.visible_fraction,
                label.true_depth_m
            );
        }
    }
    Ok(())
}
