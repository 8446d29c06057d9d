//! `footsteps path …`: clothoid and LOESS tools with JSON on stdout.
//!
//! - `path g1 X0 Y0 TH0 X1 Y1 TH1` → `{length, kappa0, dkappa, kappa1, iterations}`
//! - `path spline FILE --bc p1|p2|free [--theta-init A --theta-end B]` (FILE: JSON
//!   `{"x":[…],"y":[…]}` or CSV with columns x,y) → `{theta, total_length, segments, …}`
//! - `path loess FILE.csv --frac F --it N` (columns t,x,y or t,x_meas,y_meas) →
//!   `{x_smooth, y_smooth}`

use anyhow::{Context, bail};
use footsteps_core::Point2;
use footsteps_path::{LoessParams, SplineEnds, SplineParams, fit_g1, fit_spline, lowess_xy};
use serde_json::json;
use std::path::{Path, PathBuf};

/// End conditions of `footsteps path spline`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BoundaryCondition {
    /// P1: given end angles (default: first / last chord directions).
    P1,
    /// P2: cyclic (angle and curvature at the last point equal the first's).
    P2,
    /// Start angle given (default: first chord), natural zero-curvature end.
    Free,
}

/// Subcommands of `footsteps path`.
#[derive(Debug, clap::Subcommand)]
pub enum PathCommand {
    /// G1 Hermite clothoid between two poses.
    G1 {
        /// x0 y0 th0 x1 y1 th1 (m, m, rad, m, m, rad).
        #[arg(num_args = 6, allow_negative_numbers = true, value_names = ["X0", "Y0", "TH0", "X1", "Y1", "TH1"])]
        values: Vec<f64>,
    },
    /// G2 clothoid spline through waypoints.
    Spline {
        /// Waypoints: JSON {"x":[…],"y":[…]} or CSV with columns x,y.
        file: PathBuf,
        /// End conditions.
        #[arg(long, value_enum, default_value_t = BoundaryCondition::P1)]
        bc: BoundaryCondition,
        /// Heading at the first waypoint, rad (p1, free).
        #[arg(long, allow_negative_numbers = true)]
        theta_init: Option<f64>,
        /// Heading at the last waypoint, rad (p1).
        #[arg(long, allow_negative_numbers = true)]
        theta_end: Option<f64>,
    },
    /// LOWESS smoothing of x(t) and y(t) (statsmodels-compatible, delta = 0).
    Loess {
        /// CSV with columns t and x,y or x_meas,y_meas.
        file: PathBuf,
        /// Fraction of the samples in each local fit.
        #[arg(long, default_value_t = 0.1)]
        frac: f64,
        /// Robustness iterations.
        #[arg(long, default_value_t = 3)]
        it: usize,
    },
}

/// Runs `footsteps path …`.
pub fn run(command: PathCommand) -> anyhow::Result<()> {
    let out = match command {
        PathCommand::G1 { values } => g1(&values)?,
        PathCommand::Spline {
            file,
            bc,
            theta_init,
            theta_end,
        } => spline(&file, bc, theta_init, theta_end)?,
        PathCommand::Loess { file, frac, it } => loess(&file, frac, it)?,
    };
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}

fn g1(v: &[f64]) -> anyhow::Result<serde_json::Value> {
    let [x0, y0, th0, x1, y1, th1] = v else {
        bail!("path g1 needs 6 numbers: X0 Y0 TH0 X1 Y1 TH1")
    };
    let fit = fit_g1(Point2::new(*x0, *y0), *th0, Point2::new(*x1, *y1), *th1)?;
    let s = fit.segment;
    Ok(json!({
        "length": s.length,
        "kappa0": s.kappa0,
        "dkappa": s.dkappa,
        "kappa1": s.kappa1(),
        "iterations": fit.iterations,
    }))
}

fn spline(
    file: &Path,
    bc: BoundaryCondition,
    theta_init: Option<f64>,
    theta_end: Option<f64>,
) -> anyhow::Result<serde_json::Value> {
    let points = read_waypoints(file)?;
    let ends = match bc {
        BoundaryCondition::P1 => SplineEnds::Clamped {
            theta_start: theta_init,
            theta_end,
        },
        BoundaryCondition::P2 => {
            if theta_init.is_some() || theta_end.is_some() {
                bail!("--bc p2 takes no --theta-init/--theta-end (the end angles are unknowns)");
            }
            SplineEnds::Cyclic
        }
        BoundaryCondition::Free => {
            if theta_end.is_some() {
                bail!("--bc free takes no --theta-end (the end is natural, zero curvature)");
            }
            SplineEnds::Free {
                theta_start: theta_init,
            }
        }
    };
    let fit = fit_spline(&points, ends, &SplineParams::default())
        .with_context(|| format!("fitting the spline through {}", file.display()))?;
    let segments: Vec<_> = fit
        .path
        .segments()
        .iter()
        .map(|s| {
            json!({
                "x0": s.x0, "y0": s.y0, "theta0": s.theta0, "theta1": s.theta1(),
                "length": s.length, "kappa0": s.kappa0, "dkappa": s.dkappa, "kappa1": s.kappa1(),
            })
        })
        .collect();
    Ok(json!({
        "theta": fit.theta,
        "total_length": fit.path.length(),
        "segments": segments,
        "iterations": fit.iterations,
        "residual_max": fit.residual,
        "max_kappa_jump": fit.path.max_curvature_jump(),
    }))
}

fn loess(file: &Path, frac: f64, it: usize) -> anyhow::Result<serde_json::Value> {
    let table = read_csv(file)?;
    let t = table
        .column(&["t"])
        .with_context(|| format!("{}: no column t", file.display()))?;
    let x = table
        .column(&["x", "x_meas"])
        .with_context(|| format!("{}: no column x or x_meas", file.display()))?;
    let y = table
        .column(&["y", "y_meas"])
        .with_context(|| format!("{}: no column y or y_meas", file.display()))?;
    let (sx, sy) = lowess_xy(
        &t,
        &x,
        &y,
        &LoessParams {
            frac,
            iterations: it,
        },
    )
    .with_context(|| format!("smoothing {}", file.display()))?;
    Ok(json!({ "x_smooth": sx, "y_smooth": sy }))
}

fn read_waypoints(file: &Path) -> anyhow::Result<Vec<Point2>> {
    let is_csv = file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    let (x, y) = if is_csv {
        let table = read_csv(file)?;
        let x = table
            .column(&["x"])
            .with_context(|| format!("{}: no column x", file.display()))?;
        let y = table
            .column(&["y"])
            .with_context(|| format!("{}: no column y", file.display()))?;
        (x, y)
    } else {
        #[derive(serde::Deserialize)]
        struct Waypoints {
            x: Vec<f64>,
            y: Vec<f64>,
        }
        let text =
            std::fs::read_to_string(file).with_context(|| format!("reading {}", file.display()))?;
        let w: Waypoints = serde_json::from_str(&text).with_context(|| {
            format!("{}: expected JSON {{\"x\":[…],\"y\":[…]}}", file.display())
        })?;
        (w.x, w.y)
    };
    if x.len() != y.len() {
        bail!(
            "{}: {} x values but {} y values",
            file.display(),
            x.len(),
            y.len()
        );
    }
    Ok(x.iter().zip(&y).map(|(&a, &b)| Point2::new(a, b)).collect())
}

/// A numeric CSV table with a header row.
struct Table {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Table {
    /// The first of `names` that is a column, as numbers.
    fn column(&self, names: &[&str]) -> Option<Vec<f64>> {
        let idx = names
            .iter()
            .find_map(|n| self.header.iter().position(|h| h == n))?;
        Some(self.rows.iter().map(|r| r[idx]).collect())
    }
}

fn read_csv(file: &Path) -> anyhow::Result<Table> {
    let text =
        std::fs::read_to_string(file).with_context(|| format!("reading {}", file.display()))?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((_, head)) = lines.next() else {
        bail!("{}: empty CSV file", file.display())
    };
    let header: Vec<String> = head.split(',').map(|h| h.trim().to_string()).collect();
    let mut rows = Vec::new();
    for (no, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != header.len() {
            bail!(
                "{} line {}: {} fields, the header has {}",
                file.display(),
                no + 1,
                cells.len(),
                header.len()
            );
        }
        // Non-numeric cells (e.g. walk.csv's segment label) become NaN; a NaN in a column
        // that is used is reported by the library as a non-finite input with its index.
        rows.push(
            cells
                .iter()
                .map(|c| c.parse::<f64>().unwrap_or(f64::NAN))
                .collect(),
        );
    }
    Ok(Table { header, rows })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_file(name: &str, text: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("footsteps-cli-path-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let file = dir.join(name);
        std::fs::write(&file, text).expect("write");
        file
    }

    #[test]
    fn g1_prints_the_documented_fields() {
        let v = g1(&[0.0, 0.0, 0.0, 0.0, 1.0, std::f64::consts::PI]).expect("g1");
        assert!(
            (v["length"].as_f64().expect("length") - std::f64::consts::FRAC_PI_2).abs() < 1e-12
        );
        assert_eq!(v["kappa0"].as_f64(), Some(2.0));
        assert!(v["dkappa"].is_number() && v["kappa1"].is_number() && v["iterations"].is_u64());
        assert!(g1(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0]).is_err());
    }

    #[test]
    fn spline_reads_json_and_csv_alike() {
        let json_file = temp_file("w.json", r#"{"x":[0,1,2,3],"y":[0,0.2,0.1,0.5]}"#);
        let csv_file = temp_file("w.csv", "x,y\n0,0\n1,0.2\n2,0.1\n3,0.5\n");
        let a = spline(&json_file, BoundaryCondition::P1, Some(0.0), Some(0.3)).expect("json");
        let b = spline(&csv_file, BoundaryCondition::P1, Some(0.0), Some(0.3)).expect("csv");
        assert_eq!(a, b);
        assert_eq!(a["segments"].as_array().expect("segments").len(), 3);
        assert_eq!(a["theta"][0].as_f64(), Some(0.0));
        assert!(spline(&json_file, BoundaryCondition::P2, Some(0.0), None).is_err());
        assert!(spline(&json_file, BoundaryCondition::Free, None, Some(1.0)).is_err());
    }

    #[test]
    fn loess_accepts_measured_columns() {
        let mut text = String::from("t,x_meas,y_meas,segment\n");
        for i in 0..30 {
            text += &format!("{},{},{},a\n", i as f64 * 0.1, i as f64 * 0.12, 1.0);
        }
        let file = temp_file("walk.csv", &text);
        let v = loess(&file, 0.3, 2).expect("loess");
        let xs = v["x_smooth"].as_array().expect("x");
        assert_eq!(xs.len(), 30);
        assert!((xs[10].as_f64().expect("f64") - 1.2).abs() < 1e-12);
        assert!(loess(&temp_file("bad.csv", "t,q\n0,1\n"), 0.3, 2).is_err());
    }
}
