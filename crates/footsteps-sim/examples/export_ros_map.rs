//! Rasterises a polygon map to a ROS map_server map (PGM + YAML).
//!
//! `cargo run -p footsteps-sim --example export_ros_map -- maps/hallway.toml maps 0.05 0 0`
//! writes `maps/hallway.pgm` and `maps/hallway.yaml`; the optional point (x y) lies inside
//! the walls, and space not reachable from it is marked unknown.

use footsteps_sim::{SimMap, write_ros_map};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let map_path = PathBuf::from(
        args.next()
            .ok_or("usage: export_ros_map MAP.toml OUT_DIR [RESOLUTION_M]")?,
    );
    let out_dir = PathBuf::from(args.next().ok_or("missing OUT_DIR")?);
    let resolution: f64 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(0.05);
    let map = SimMap::load(&map_path)?;
    let mut grid = map.to_occupancy_grid(resolution, 1.0)?;
    let inside: Vec<f64> = args.map(|s| s.parse()).collect::<Result<_, _>>()?;
    if let [x, y] = inside[..] {
        footsteps_sim::mark_unreachable_unknown(&mut grid, footsteps_core::Point2::new(x, y));
    }
    write_ros_map(&grid, &out_dir, map.name())?;
    println!(
        "{}: {}x{} cells at {resolution} m",
        map.name(),
        grid.width,
        grid.height
    );
    Ok(())
}
