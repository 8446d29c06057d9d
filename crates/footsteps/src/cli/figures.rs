//! What the `demo` and `sim` figures share: one colour per series across both, the
//! scenario's obstacles and people under the scenario's names.

use footsteps::run::person_name;
use footsteps_core::Point2;
#[cfg(test)]
use footsteps_io::plot::WALL_COLOR;
use footsteps_io::plot::{Area, Series, SeriesStyle};
use footsteps_sim::{ObstacleShape, PersonId, Scenario};

/// An RGB colour.
pub type Rgb = (u8, u8, u8);

/// Colour of the leader's true path.
pub const LEADER: Rgb = (214, 39, 40);
/// Colour of the leader's footsteps.
pub const FOOTSTEPS: Rgb = (140, 86, 75);
/// Colour of the leader positions the fusion measured.
pub const MEASURED: Rgb = (255, 127, 14);
/// Colour of the reconstructed (clothoid) path.
pub const PATH: Rgb = (44, 160, 44);
/// Colour of the robot's path.
pub const ROBOT: Rgb = (31, 119, 180);
/// Colour of the robot's footprint.
pub const FOOTPRINT: Rgb = (158, 202, 225);
/// Colour of a LIDAR snapshot.
pub const LIDAR: Rgb = (23, 190, 207);
/// Fill of the obstacles.
pub const OBSTACLES: Rgb = (175, 175, 175);

/// Every colour given to something other than a pedestrian.
#[cfg(test)]
const RESERVED: [Rgb; 9] = [
    LEADER, FOOTSTEPS, MEASURED, PATH, ROBOT, FOOTPRINT, LIDAR, OBSTACLES, WALL_COLOR,
];

/// The first pedestrians' colours; later ones get hues spread round the colour wheel.
const PEOPLE: [Rgb; 6] = [
    (148, 103, 189),
    (227, 119, 194),
    (188, 189, 34),
    (106, 61, 154),
    (255, 187, 120),
    (0, 100, 100),
];

/// Colour of the `index`-th pedestrian of the scenario (0-based): unlike any other
/// pedestrian's and any other series' (checked for the first 60 people).
pub fn person_colour(index: usize) -> Rgb {
    if let Some(&c) = PEOPLE.get(index) {
        return c;
    }
    // Golden-angle steps keep consecutive hues far apart; three lightnesses separate
    // the hues that come round close to each other.
    let k = index - PEOPLE.len();
    let hue = (k as f64 * 137.507_764).rem_euclid(360.0);
    hsl(hue, 0.7, [0.35, 0.5, 0.65][k % 3])
}

fn hsl(hue_deg: f64, saturation: f64, lightness: f64) -> Rgb {
    let c = (1.0 - (2.0 * lightness - 1.0).abs()) * saturation;
    let h = hue_deg / 60.0;
    let x = c * (1.0 - (h.rem_euclid(2.0) - 1.0).abs());
    let (r, g, b) = match h as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = lightness - c / 2.0;
    let byte = |v: f64| ((v + m) * 255.0).round().clamp(0.0, 255.0) as u8;
    (byte(r), byte(g), byte(b))
}

/// Vertices of circles drawn as polygons in figures.
const CIRCLE_VERTICES: usize = 24;

/// The scenario's obstacles (circles as 24-gons) under one legend entry that names them.
pub fn obstacle_area(scenario: &Scenario) -> Option<Area> {
    if scenario.obstacles.is_empty() {
        return None;
    }
    let polygons = scenario
        .obstacles
        .iter()
        .map(|o| match &o.shape {
            ObstacleShape::Polygon(points) => points.clone(),
            ObstacleShape::Circle(c) => (0..CIRCLE_VERTICES)
                .map(|k| {
                    let angle = k as f64 * std::f64::consts::TAU / CIRCLE_VERTICES as f64;
                    c.centre + Point2::from_angle(angle) * c.radius_m
                })
                .collect(),
        })
        .collect();
    let names: Vec<&str> = scenario.obstacles.iter().map(|o| o.name.as_str()).collect();
    let label = match names.as_slice() {
        [one] => format!("obstacle {one}"),
        [a, b, c, _, ..] => {
            format!("obstacles {a}, {b}, {c} and {} more", names.len() - 3)
        }
        all => format!("obstacles {}", all.join(", ")),
    };
    Some(Area {
        label,
        color: OBSTACLES,
        polygons,
    })
}

/// The legend text of the leader's true path.
pub fn leader_label(scenario: &Scenario) -> String {
    format!("{} (truth)", scenario.leader.name)
}

/// Each pedestrian's path with a circle where they are at the end, under their
/// scenario name and in their own colour.
pub fn people_series<'a>(
    scenario: &Scenario,
    paths: impl IntoIterator<Item = (&'a PersonId, &'a Vec<Point2>)>,
) -> Vec<Series> {
    paths
        .into_iter()
        .filter(|(id, _)| !id.is_leader())
        .map(|(id, path)| Series {
            label: person_name(*id, scenario),
            color: person_colour(id.0 as usize - 1),
            style: SeriesStyle::LineToCircle,
            size: 2,
            points: path.clone(),
        })
        .collect()
}

/// Legend entries that share a colour (empty when every entry has its own).
#[cfg(test)]
pub fn shared_colours(figure: &footsteps_io::plot::Figure) -> Vec<(String, String)> {
    let legend = figure.legend();
    let mut shared = Vec::new();
    for (i, a) in legend.iter().enumerate() {
        for b in &legend[i + 1..] {
            if a.color == b.color {
                shared.push((a.label.clone(), b.label.clone()));
            }
        }
    }
    shared
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_pedestrian_and_every_fixed_series_has_its_own_colour() {
        let colours: Vec<Rgb> = RESERVED
            .into_iter()
            .chain((0..60).map(person_colour))
            .collect();
        for (i, a) in colours.iter().enumerate() {
            for (j, b) in colours.iter().enumerate().skip(i + 1) {
                assert_ne!(a, b, "colours {i} and {j}");
            }
        }
    }
}
