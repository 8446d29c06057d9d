//! Figures like the paper's Fig. 6a/7: top views (map walls, obstacles, trajectories,
//! point markers, a LIDAR snapshot) and time plots with events marked, drawn with
//! plotters as SVG, or as PNG encoded by `image` from plotters' RGB buffer.
//!
//! The figure is plain data ([`Figure`]) so that any producer (the simulator, a bag
//! replay) can fill it without this crate knowing about them. The legend is drawn in a
//! band below the plot, so it never hides what is plotted.

use footsteps_core::Point2;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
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
    /// A polyline with an open circle at its last point (where someone is at the end).
    LineToCircle,
    /// Small filled dots.
    Dots,
    /// Small open circles.
    Circles,
    /// Stars (x-shaped crosses), like the paper's measured leader positions.
    Stars,
    /// A vertical line across the plot at each point's x (its y is ignored): events on a
    /// time axis.
    VerticalLines,
}

/// One labelled set of points.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text (empty: no legend entry).
    pub label: String,
    /// Colour (RGB).
    pub color: (u8, u8, u8),
    /// How to draw it.
    pub style: SeriesStyle,
    /// Line width or marker size (px).
    pub size: u32,
    /// The points in the plot's coordinates (non-finite ones are skipped).
    pub points: Vec<Point2>,
}

/// Filled polygons of one kind (obstacles, the robot's footprint) under one legend entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Area {
    /// Legend text (empty: no legend entry).
    pub label: String,
    /// Fill colour (RGB).
    pub color: (u8, u8, u8),
    /// The polygons in the plot's coordinates.
    pub polygons: Vec<Vec<Point2>>,
}

/// Axis labels, ranges and shape of the plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Axes {
    /// Label of the horizontal axis, with its unit.
    pub x_label: String,
    /// Label of the vertical axis, with its unit.
    pub y_label: String,
    /// Horizontal range (`None`: what is drawn, with a margin).
    pub x_range: Option<(f64, f64)>,
    /// Vertical range (`None`: what is drawn, with a margin).
    pub y_range: Option<(f64, f64)>,
    /// Plot height over width (`None`: the same scale on both axes, as for a map).
    pub aspect: Option<f64>,
}

impl Default for Axes {
    fn default() -> Self {
        Self {
            x_label: "x (m)".into(),
            y_label: "y (m)".into(),
            x_range: None,
            y_range: None,
            aspect: None,
        }
    }
}

/// What a legend entry's sample shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Swatch {
    /// A wall segment.
    Wall,
    /// A filled patch.
    Area,
    /// A sample of a series.
    Series(SeriesStyle),
}

/// One entry of the legend.
#[derive(Debug, Clone, PartialEq)]
pub struct LegendEntry {
    /// Its text.
    pub label: String,
    /// Its colour (RGB).
    pub color: (u8, u8, u8),
    /// Its sample.
    pub swatch: Swatch,
}

/// A figure: a top view by default, a time plot with other [`Axes`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Figure {
    /// Caption drawn above the plot.
    pub title: String,
    /// Axis labels, ranges and aspect.
    pub axes: Axes,
    /// Wall segments, drawn black.
    pub walls: Vec<[Point2; 2]>,
    /// Legend text of the walls (empty: no legend entry).
    pub walls_label: String,
    /// Filled areas, drawn first.
    pub areas: Vec<Area>,
    /// Trajectories and markers, drawn in order.
    pub series: Vec<Series>,
}

/// Colour the walls are drawn in.
pub const WALL_COLOR: (u8, u8, u8) = (0, 0, 0);
/// Radius of the circle at the end of a [`SeriesStyle::LineToCircle`] (px).
const END_CIRCLE_PX: u32 = 6;
/// Legend text size (px).
const LEGEND_FONT_PX: u32 = 14;
/// Height of one legend row (px).
const LEGEND_ROW_PX: u32 = 22;
/// Width of a legend entry's sample (px).
const SWATCH_PX: i32 = 28;
/// Padding round the legend band and between its entries (px).
const LEGEND_PAD_PX: i32 = 12;
/// Room for the title and the axes round the plotting area (px).
const CHROME_PX: (u32, u32) = (90, 130);

/// A generous estimate of a legend text's width: plotters cannot measure text on every
/// backend, and an entry that runs into the next is worse than a wide gap.
fn text_width_px(text: &str) -> i32 {
    (text.chars().count() as f64 * LEGEND_FONT_PX as f64 * 0.62).ceil() as i32
}

/// Where each legend entry goes in a band `width_px` wide (the centre left of its
/// sample), and the band's height.
fn legend_layout(entries: &[LegendEntry], width_px: u32) -> (Vec<(i32, i32)>, u32) {
    if entries.is_empty() {
        return (Vec::new(), 0);
    }
    let row_px = LEGEND_ROW_PX as i32;
    let (mut x, mut row) = (LEGEND_PAD_PX, 0);
    let mut positions = Vec::with_capacity(entries.len());
    for e in entries {
        let w = SWATCH_PX + 6 + text_width_px(&e.label) + 2 * LEGEND_PAD_PX;
        if x > LEGEND_PAD_PX && x + w > width_px as i32 - LEGEND_PAD_PX {
            row += 1;
            x = LEGEND_PAD_PX;
        }
        positions.push((x, LEGEND_PAD_PX / 2 + row * row_px + row_px / 2));
        x += w;
    }
    let height = (row + 1) * row_px + LEGEND_PAD_PX;
    (positions, height as u32)
}

impl Figure {
    /// The extent of what is drawn: (x0, x1, y0, y1), the y extent infinite where only
    /// vertical lines are drawn.
    fn extent(&self) -> Option<(f64, f64, f64, f64)> {
        let walls = self.walls.iter().flat_map(|w| w.iter().copied());
        let areas = self
            .areas
            .iter()
            .flat_map(|a| a.polygons.iter().flatten().copied());
        let series = self
            .series
            .iter()
            .filter(|s| s.style != SeriesStyle::VerticalLines)
            .flat_map(|s| s.points.iter().copied());
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for p in walls.chain(areas).chain(series).filter(|p| p.is_finite()) {
            x0 = x0.min(p.x);
            x1 = x1.max(p.x);
            y0 = y0.min(p.y);
            y1 = y1.max(p.y);
        }
        let marks = self
            .series
            .iter()
            .filter(|s| s.style == SeriesStyle::VerticalLines)
            .flat_map(|s| s.points.iter().map(|p| p.x))
            .filter(|x| x.is_finite());
        for x in marks {
            x0 = x0.min(x);
            x1 = x1.max(x);
        }
        x0.is_finite().then_some((x0, x1, y0, y1))
    }

    /// The plotted ranges: the axes' where set, else what is drawn with a margin (0.5 m
    /// round a map, 5 % of the span on other plots).
    fn bounds(&self) -> Option<(f64, f64, f64, f64)> {
        let extent = self.extent();
        let margin = |lo: f64, hi: f64| match self.axes.aspect {
            None => 0.5,
            Some(_) if hi > lo => 0.05 * (hi - lo),
            Some(_) => 0.5,
        };
        let x = self.axes.x_range.or_else(|| {
            let (x0, x1, _, _) = extent?;
            Some((x0 - margin(x0, x1), x1 + margin(x0, x1)))
        })?;
        let y = self.axes.y_range.or_else(|| {
            let (_, _, y0, y1) = extent?;
            y0.is_finite()
                .then(|| (y0 - margin(y0, y1), y1 + margin(y0, y1)))
        })?;
        let ok = |(lo, hi): (f64, f64)| lo.is_finite() && hi.is_finite() && lo < hi;
        (ok(x) && ok(y)).then_some((x.0, x.1, y.0, y.1))
    }

    /// The legend: the walls, the labelled areas and the labelled series, in drawing
    /// order.
    pub fn legend(&self) -> Vec<LegendEntry> {
        let walls = (!self.walls.is_empty() && !self.walls_label.is_empty()).then(|| LegendEntry {
            label: self.walls_label.clone(),
            color: WALL_COLOR,
            swatch: Swatch::Wall,
        });
        let areas = self
            .areas
            .iter()
            .filter(|a| !a.label.is_empty())
            .map(|a| LegendEntry {
                label: a.label.clone(),
                color: a.color,
                swatch: Swatch::Area,
            });
        let series = self
            .series
            .iter()
            .filter(|s| !s.label.is_empty())
            .map(|s| LegendEntry {
                label: s.label.clone(),
                color: s.color,
                swatch: Swatch::Series(s.style),
            });
        walls.into_iter().chain(areas).chain(series).collect()
    }

    /// A pixel size with the plot's aspect ratio, the given width and room for the
    /// legend below.
    pub fn size_for_width(&self, width_px: u32) -> (u32, u32) {
        let (_, legend_px) = legend_layout(&self.legend(), width_px);
        let aspect = match (self.axes.aspect, self.bounds()) {
            (Some(a), _) => Some(a),
            (None, Some((x0, x1, y0, y1))) => Some((y1 - y0) / (x1 - x0)),
            (None, None) => None,
        };
        match aspect {
            Some(aspect) => {
                let plot_px =
                    (width_px.saturating_sub(CHROME_PX.0)) as f64 * aspect.clamp(0.15, 4.0);
                (width_px, plot_px.round() as u32 + CHROME_PX.1 + legend_px)
            }
            None => (width_px, width_px / 2 + legend_px),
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
        let (width_px, height_px) = root.dim_in_pixel();
        let entries = self.legend();
        let (positions, legend_px) = legend_layout(&entries, width_px);
        let legend_px = legend_px.min(height_px / 2);
        let (plot_area, legend_area) = root.split_vertically(height_px - legend_px);
        let mut chart = ChartBuilder::on(&plot_area)
            .caption(&self.title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc(self.axes.x_label.as_str())
            .y_desc(self.axes.y_label.as_str())
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(|e| err(&e))?;
        for area in &self.areas {
            let fill = rgb(area.color).filled();
            for poly in &area.polygons {
                let pts: Vec<(f64, f64)> = poly
                    .iter()
                    .filter(|p| p.is_finite())
                    .map(|p| (p.x, p.y))
                    .collect();
                if pts.len() >= 3 {
                    chart
                        .draw_series(std::iter::once(Polygon::new(pts, fill)))
                        .map_err(|e| err(&e))?;
                }
            }
        }
        let wall_style = rgb(WALL_COLOR).stroke_width(2);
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
            let color = rgb(s.color);
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .filter(|p| p.is_finite())
                .map(|p| (p.x, p.y))
                .collect();
            let size = s.size.max(1);
            match s.style {
                SeriesStyle::Line => {
                    chart.draw_series(LineSeries::new(pts, color.stroke_width(size)))
                }
                SeriesStyle::LineToCircle => {
                    let last = pts.last().copied();
                    chart
                        .draw_series(LineSeries::new(pts, color.stroke_width(size)))
                        .map_err(|e| err(&e))?;
                    chart.draw_series(
                        last.into_iter()
                            .map(|p| Circle::new(p, END_CIRCLE_PX, color.stroke_width(2))),
                    )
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
                SeriesStyle::VerticalLines => {
                    chart.draw_series(s.points.iter().filter(|p| p.x.is_finite()).map(|p| {
                        PathElement::new(vec![(p.x, y0), (p.x, y1)], color.stroke_width(size))
                    }))
                }
            }
            .map_err(|e| err(&e))?;
        }
        let text = TextStyle::from(("sans-serif", LEGEND_FONT_PX).into_font())
            .pos(Pos::new(HPos::Left, VPos::Center));
        for (entry, &(x, y)) in entries.iter().zip(&positions) {
            draw_swatch(&legend_area, entry, x, y).map_err(|e| err(&e))?;
            legend_area
                .draw(&Text::new(
                    entry.label.as_str(),
                    (x + SWATCH_PX + 6, y),
                    &text,
                ))
                .map_err(|e| err(&e))?;
        }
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

fn rgb((r, g, b): (u8, u8, u8)) -> RGBColor {
    RGBColor(r, g, b)
}

/// Draws a legend entry's sample with its left centre at (`x`, `y`).
fn draw_swatch<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entry: &LegendEntry,
    x: i32,
    y: i32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let color = rgb(entry.color);
    let line =
        |width: u32| PathElement::new(vec![(x, y), (x + SWATCH_PX, y)], color.stroke_width(width));
    match entry.swatch {
        Swatch::Wall => area.draw(&line(2)),
        Swatch::Area => area.draw(&Rectangle::new(
            [(x, y - 7), (x + SWATCH_PX, y + 7)],
            color.filled(),
        )),
        Swatch::Series(SeriesStyle::Line) => area.draw(&line(3)),
        Swatch::Series(SeriesStyle::LineToCircle) => {
            let centre = x + SWATCH_PX - END_CIRCLE_PX as i32;
            area.draw(&PathElement::new(
                vec![(x, y), (centre - END_CIRCLE_PX as i32, y)],
                color.stroke_width(3),
            ))?;
            area.draw(&Circle::new(
                (centre, y),
                END_CIRCLE_PX,
                color.stroke_width(2),
            ))
        }
        Swatch::Series(SeriesStyle::Dots) => {
            for dx in [4, SWATCH_PX / 2, SWATCH_PX - 4] {
                area.draw(&Circle::new((x + dx, y), 3, color.filled()))?;
            }
            Ok(())
        }
        Swatch::Series(SeriesStyle::Circles) => area.draw(&Circle::new(
            (x + SWATCH_PX / 2, y),
            5,
            color.stroke_width(2),
        )),
        Swatch::Series(SeriesStyle::Stars) => area.draw(&Cross::new(
            (x + SWATCH_PX / 2, y),
            5,
            color.stroke_width(2),
        )),
        Swatch::Series(SeriesStyle::VerticalLines) => area.draw(&PathElement::new(
            vec![(x + SWATCH_PX / 2, y - 8), (x + SWATCH_PX / 2, y + 8)],
            color.stroke_width(3),
        )),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    const GREY: (u8, u8, u8) = (200, 200, 200);
    const PURPLE: (u8, u8, u8) = (150, 40, 200);
    /// A fill no anti-aliased black text makes.
    const FLOOR: (u8, u8, u8) = (180, 220, 160);

    fn figure() -> Figure {
        Figure {
            title: "test".into(),
            walls: vec![
                [Point2::new(0.0, -1.0), Point2::new(10.0, -1.0)],
                [Point2::new(0.0, 1.0), Point2::new(10.0, 1.0)],
            ],
            walls_label: "walls".into(),
            areas: vec![Area {
                label: "obstacle".into(),
                color: GREY,
                polygons: vec![vec![
                    Point2::new(4.0, 0.5),
                    Point2::new(5.0, 0.5),
                    Point2::new(5.0, 0.9),
                ]],
            }],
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
            ..Default::default()
        }
    }

    fn count(img: &image::RgbImage, color: (u8, u8, u8)) -> usize {
        img.pixels()
            .filter(|p| p.0 == [color.0, color.1, color.2])
            .count()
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

    #[test]
    fn the_legend_lists_the_walls_the_areas_and_the_labelled_series() {
        let legend = figure().legend();
        let labels: Vec<(&str, Swatch)> = legend
            .iter()
            .map(|e| (e.label.as_str(), e.swatch))
            .collect();
        assert_eq!(
            labels,
            [
                ("walls", Swatch::Wall),
                ("obstacle", Swatch::Area),
                ("leader", Swatch::Series(SeriesStyle::Line)),
            ]
        );
        assert_eq!(legend[1].color, GREY);
    }

    #[test]
    fn the_legend_is_drawn_below_the_map_and_not_on_it() {
        // A map filled with one floor area (unlabelled, so that no floor sample lies
        // outside it), a marker in its lower left corner: the marker's colour anywhere
        // else on the map is its legend sample.
        let map = vec![
            Point2::new(0.0, 0.0),
            Point2::new(10.0, 0.0),
            Point2::new(10.0, 5.0),
            Point2::new(0.0, 5.0),
        ];
        let f = Figure {
            title: "legend".into(),
            areas: vec![Area {
                label: String::new(),
                color: FLOOR,
                polygons: vec![map],
            }],
            series: vec![Series {
                label: "a marker with a long label that needs room".into(),
                color: PURPLE,
                style: SeriesStyle::Line,
                size: 3,
                points: vec![Point2::new(0.2, 0.2), Point2::new(0.6, 0.2)],
            }],
            ..Default::default()
        };
        let img = f.render_rgb(f.size_for_width(600)).unwrap();
        // FOOTSTEPS_PLOT_DUMP=DIR keeps the image to look at.
        if let Ok(dir) = std::env::var("FOOTSTEPS_PLOT_DUMP") {
            img.save(Path::new(&dir).join("legend.png")).unwrap();
        }
        let floor: Vec<(u32, u32)> = img
            .enumerate_pixels()
            .filter(|(_, _, p)| p.0 == [FLOOR.0, FLOOR.1, FLOOR.2])
            .map(|(x, y, _)| (x, y))
            .collect();
        let (gx0, gx1) = (
            floor.iter().map(|p| p.0).min().unwrap(),
            floor.iter().map(|p| p.0).max().unwrap(),
        );
        let (gy0, gy1) = (
            floor.iter().map(|p| p.1).min().unwrap(),
            floor.iter().map(|p| p.1).max().unwrap(),
        );
        let purple: Vec<(u32, u32)> = img
            .enumerate_pixels()
            .filter(|(_, _, p)| p.0 == [PURPLE.0, PURPLE.1, PURPLE.2])
            .map(|(x, y, _)| (x, y))
            .collect();
        let marker_corner = |&(x, y): &(u32, u32)| x < gx0 + 40 && y > gy1 - 40;
        let on_map = purple
            .iter()
            .filter(|p| p.0 >= gx0 && p.0 <= gx1 && p.1 >= gy0 && p.1 <= gy1)
            .filter(|p| !marker_corner(p))
            .count();
        assert_eq!(
            on_map, 0,
            "legend sample on the map ({gx0}..{gx1}, {gy0}..{gy1})"
        );
        assert!(
            purple.iter().any(|p| p.1 > gy1 + 40),
            "no legend sample below the map"
        );
    }

    #[test]
    fn a_time_plot_has_its_axes_labels_and_ranges_and_marks_events_across_it() {
        let f = Figure {
            title: "error".into(),
            axes: Axes {
                x_label: "time (s)".into(),
                y_label: "following error (m)".into(),
                x_range: Some((0.0, 30.0)),
                y_range: Some((0.0, 0.5)),
                aspect: Some(0.3),
            },
            series: vec![
                Series {
                    label: "error".into(),
                    color: (31, 119, 180),
                    style: SeriesStyle::Line,
                    size: 2,
                    points: vec![Point2::new(5.0, 0.1), Point2::new(25.0, 0.4)],
                },
                Series {
                    label: "stop".into(),
                    color: PURPLE,
                    style: SeriesStyle::VerticalLines,
                    size: 2,
                    points: vec![Point2::new(12.0, 0.0), Point2::new(20.0, 0.0)],
                },
            ],
            ..Default::default()
        };
        assert_eq!(f.bounds(), Some((0.0, 30.0, 0.0, 0.5)));
        let (w, h) = f.size_for_width(1000);
        assert!(w == 1000 && h < 600, "{w}x{h}");
        let img = f.render_rgb((w, h)).unwrap();
        // Two lines across the plot, each at least as tall as a third of the figure.
        let columns: std::collections::BTreeSet<u32> = img
            .enumerate_pixels()
            .filter(|(_, _, p)| p.0 == [PURPLE.0, PURPLE.1, PURPLE.2])
            .map(|(x, _, _)| x)
            .collect();
        let tall = columns
            .iter()
            .filter(|&&x| {
                (0..h)
                    .filter(|&y| img.get_pixel(x, y).0 == [PURPLE.0, PURPLE.1, PURPLE.2])
                    .count() as u32
                    > h / 3
            })
            .count();
        assert!(tall >= 4, "{tall} tall purple columns");
        assert!(count(&img, PURPLE) > 2 * h as usize / 3);
        let dir = std::env::temp_dir().join(format!("footsteps-plot-t-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        f.save_svg(&dir.join("t.svg"), (w, h)).unwrap();
        let svg = std::fs::read_to_string(dir.join("t.svg")).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(svg.contains("time (s)") && svg.contains("following error (m)"));
        assert!(!svg.contains("x (m)") && !svg.contains("y (m)"));
    }

    #[test]
    fn vertical_lines_widen_the_time_range_but_not_the_value_range() {
        let f = Figure {
            axes: Axes {
                aspect: Some(0.3),
                ..Axes::default()
            },
            series: vec![
                Series {
                    label: String::new(),
                    color: (0, 0, 0),
                    style: SeriesStyle::Line,
                    size: 1,
                    points: vec![Point2::new(0.0, 1.0), Point2::new(10.0, 2.0)],
                },
                Series {
                    label: String::new(),
                    color: (0, 0, 0),
                    style: SeriesStyle::VerticalLines,
                    size: 1,
                    points: vec![Point2::new(20.0, 100.0)],
                },
            ],
            ..Default::default()
        };
        let (x0, x1, y0, y1) = f.bounds().unwrap();
        assert!(x0 < 0.0 && x1 > 20.0 && x1 < 22.0, "{x0}..{x1}");
        assert!(y0 < 1.0 && y0 > 0.9 && y1 > 2.0 && y1 < 2.1, "{y0}..{y1}");
    }
}
