//! Top-view figures like the paper's Fig. 6a/7: map walls, trajectories (leader, robot,
//! pedestrians), point markers (footsteps, measured leader positions) and a LIDAR
//! snapshot, drawn with plotters as SVG, or as PNG encoded by `image` from plotters' RGB
//! buffer.
//!
//! The figure is plain data ([`Figure`]) so that any producer (the simulator, a bag
//! replay) can fill it without this crate knowing about them.

use footsteps_core::Point2;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use thiserror::Error;

/// Why a figure could not be drawn or saved.
#[derive(Debug, Error)]
pub enum PlotError {
    /// The drawing backend failed.
    #[error("plot {file}: {message}")]
    Draw {
        /// The output file.
        file: String,
        /// The backend's message.
        message: String,
    },
    /// The figure has nothing finite to draw.
    #[error("plot {file}: nothing to draw (no finite points)")]
    Empty {
        /// The output file.
        file: String,
    },
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesStyle {
    /// A polyline.
    Line,
    /// Small filled dots.
    Dots,
    /// Small open circles.
    Circles,
    /// Stars (x-shaped crosses), like the paper's measured leader positions.
    Stars,
}

/// One labelled set of points.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Colour (RGB).
    pub color: (u8, u8, u8),
    /// How to draw it.
    pub style: SeriesStyle,
    /// Line width or marker size (px).
    pub size: u32,
    /// The points in ⟨W⟩ (non-finite ones are skipped).
    pub points: Vec<Point2>,
}

/// A top-view figure.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Figure {
    /// Caption drawn above the plot.
    pub title: String,
    /// Wall segments in ⟨W⟩.
    pub walls: Vec<[Point2; 2]>,
    /// Filled polygons (obstacles, the robot's footprint), drawn light grey.
    pub polygons: Vec<Vec<Point2>>,
    /// Trajectories and markers, drawn in order.
    pub series: Vec<Series>,
}

impl Figure {
    /// The bounding box of everything drawn, with a 0.5 m margin and equal aspect kept
    /// by the caller's choice of image size.
    fn bounds(&self) -> Option<(f64, f64, f64, f64)> {
        let walls = self.walls.iter().flat_map(|w| w.iter().copied());
        let polys = self.polygons.iter().flat_map(|p| p.iter().copied());
        let series = self.series.iter().flat_map(|s| s.points.iter().copied());
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for p in walls.chain(polys).chain(series).filter(|p| p.is_finite()) {
            x0 = x0.min(p.x);
            x1 = x1.max(p.x);
            y0 = y0.min(p.y);
            y1 = y1.max(p.y);
        }
        (x0.is_finite() && y0.is_finite()).then_some((x0 - 0.5, x1 + 0.5, y0 - 0.5, y1 + 0.5))
    }

    /// A pixel size with the plot's aspect ratio and the given width.
    pub fn size_for_width(&self, width_px: u32) -> (u32, u32) {
        match self.bounds() {
            Some((x0, x1, y0, y1)) => {
                let aspect = ((y1 - y0) / (x1 - x0)).clamp(0.15, 4.0);
                // Room for the title, axis labels and legend.
                (
                    width_px,
                    ((width_px as f64 - 80.0) * aspect + 120.0).round() as u32,
                )
            }
            None => (width_px, width_px / 2),
        }
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        file: &str,
    ) -> Result<(), PlotError> {
        let err = |e: &dyn std::fmt::Display| PlotError::Draw {
            file: file.to_string(),
            message: e.to_string(),
        };
        let Some((x0, x1, y0, y1)) = self.bounds() else {
            return Err(PlotError::Empty { file: file.into() });
        };
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(40)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(|e| err(&e))?;
        for poly in &self.polygons {
            let pts: Vec<(f64, f64)> = poly
                .iter()
                .filter(|p| p.is_finite())
                .map(|p| (p.x, p.y))
                .collect();
            if pts.len() >= 3 {
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        pts,
                        RGBColor(200, 200, 200).filled(),
                    )))
                    .map_err(|e| err(&e))?;
            }
        }
        let wall_style = ShapeStyle::from(&BLACK).stroke_width(2);
        chart
            .draw_series(
                self.walls
                    .iter()
                    .filter(|w| w[0].is_finite() && w[1].is_finite())
                    .map(|w| {
                        PathElement::new(vec![(w[0].x, w[0].y), (w[1].x, w[1].y)], wall_style)
                    }),
            )
            .map_err(|e| err(&e))?;
        for s in &self.series {
            let color = RGBColor(s.color.0, s.color.1, s.color.2);
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .filter(|p| p.is_finite())
                .map(|p| (p.x, p.y))
                .collect();
            let size = s.size.max(1);
            let anno = match s.style {
                SeriesStyle::Line => {
                    chart.draw_series(LineSeries::new(pts, color.stroke_width(size)))
                }
                SeriesStyle::Dots => chart.draw_series(
                    pts.into_iter()
                        .map(|p| Circle::new(p, size, color.filled())),
                ),
                SeriesStyle::Circles => chart.draw_series(
                    pts.into_iter()
                        .map(|p| Circle::new(p, size, color.stroke_width(2))),
                ),
                SeriesStyle::Stars => chart.draw_series(
                    pts.into_iter()
                        .map(|p| Cross::new(p, size, color.stroke_width(2))),
                ),
            }
            .map_err(|e| err(&e))?;
            if !s.label.is_empty() {
                anno.label(s.label.clone()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(3))
                });
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
        Ok(())
    }

    /// Writes the figure as an SVG file of `size` pixels.
    pub fn save_svg(&self, path: &Path, size: (u32, u32)) -> Result<(), PlotError> {
        let file = path.display().to_string();
        let root = SVGBackend::new(path, size).into_drawing_area();
        self.draw(&root, &file)
    }

    /// Renders the figure to an RGB image of `size` pixels.
    pub fn render_rgb(&self, size: (u32, u32)) -> Result<image::RgbImage, PlotError> {
        let mut buffer = vec![255u8; size.0 as usize * size.1 as usize * 3];
        {
            let root = BitMapBackend::with_buffer(&mut buffer, size).into_drawing_area();
            self.draw(&root, "<png>")?;
        }
        image::RgbImage::from_raw(size.0, size.1, buffer).ok_or_else(|| PlotError::Draw {
            file: "<png>".into(),
            message: "buffer size mismatch".into(),
        })
    }

    /// Writes the figure as a PNG file of `size` pixels.
    pub fn save_png(&self, path: &Path, size: (u32, u32)) -> Result<(), PlotError> {
        let img = self.render_rgb(size)?;
        img.save_with_format(path, image::ImageFormat::Png)
            .map_err(|e| PlotError::Draw {
                file: path.display().to_string(),
                message: e.to_string(),
            })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn figure() -> Figure {
        Figure {
            title: "test".into(),
            walls: vec![
                [Point2::new(0.0, -1.0), Point2::new(10.0, -1.0)],
                [Point2::new(0.0, 1.0), Point2::new(10.0, 1.0)],
            ],
            polygons: vec![vec![
                Point2::new(4.0, 0.5),
                Point2::new(5.0, 0.5),
                Point2::new(5.0, 0.9),
            ]],
            series: vec![
                Series {
                    label: "leader".into(),
                    color: (220, 30, 30),
                    style: SeriesStyle::Line,
                    size: 2,
                    points: (0..50)
                        .map(|i| Point2::new(i as f64 * 0.2, 0.1 * (i as f64).sin()))
                        .collect(),
                },
                Series {
                    label: String::new(),
                    color: (0, 0, 0),
                    style: SeriesStyle::Dots,
                    size: 1,
                    points: vec![Point2::new(9.0, 0.9)],
                },
            ],
        }
    }

    #[test]
    fn png_shows_the_walls_in_black_and_the_leader_in_red() {
        let f = figure();
        let size = f.size_for_width(600);
        let img = f.render_rgb(size).unwrap();
        let red = img
            .pixels()
            .filter(|p| p.0[0] > 180 && p.0[1] < 80 && p.0[2] < 80)
            .count();
        let black = img.pixels().filter(|p| p.0.iter().all(|&c| c < 40)).count();
        assert!(red > 100, "{red}");
        assert!(black > 500, "{black}");
        let dir = std::env::temp_dir().join(format!("footsteps-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        f.save_png(&dir.join("f.png"), size).unwrap();
        f.save_svg(&dir.join("f.svg"), size).unwrap();
        let svg = std::fs::read_to_string(dir.join("f.svg")).unwrap();
        assert!(svg.contains("<svg") && svg.contains("leader"));
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(Figure::default().render_rgb((100, 100)).is_err());
    }
}
