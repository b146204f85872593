//! Learning curves: how often the training episodes of each run reached their goal,
//! against environment steps, read from the runs' `metrics.jsonl` and drawn as one SVG
//! per level with plotters.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use crate::runner::error::{Result, RunError, io};
use crate::runner::rundir::write_atomic;

/// Episodes in the moving window of the success rate.
pub const WINDOW: usize = 50;

/// The curves' file in a level's run directory.
pub const FILE: &str = "learning_curves.svg";

/// One run's curve: a label and its points (environment step, success rate in [0, 1]).
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// The legend's text (`pose 3`, `0.15 s`).
    pub label: String,
    /// (environment step at the episode's end, share of the last [`WINDOW`] episodes
    /// whose `goal` reward term was positive).
    pub points: Vec<(f64, f64)>,
}

/// The success-rate curve of a run's `metrics.jsonl` files (their `episode` lines),
/// each given with the environment steps spent before it (a run that restarted
/// writes one file per attempt); the window runs across the files.
pub fn success_curve(files: &[(PathBuf, u64)], label: &str) -> Result<Curve> {
    let mut hits: Vec<bool> = Vec::new();
    let mut points = Vec::new();
    for (metrics, offset) in files {
        let text = std::fs::read_to_string(metrics).map_err(io("reading", metrics))?;
        for (n, line) in text.lines().enumerate() {
            let v: serde_json::Value = serde_json::from_str(line).map_err(|e| RunError::Parse {
                what: "reading",
                path: metrics.clone(),
                message: format!("line {} is not JSON: {e}", n + 1),
            })?;
            if v["kind"] != "episode" {
                continue;
            }
            let goal = v["reward_terms"]["goal"].as_f64().unwrap_or(0.0) > 0.0;
            hits.push(goal);
            let recent = &hits[hits.len().saturating_sub(WINDOW)..];
            let rate = recent.iter().filter(|&&h| h).count() as f64 / recent.len() as f64;
            points.push((v["step"].as_f64().unwrap_or(0.0) + *offset as f64, rate));
        }
    }
    Ok(Curve {
        label: label.to_owned(),
        points,
    })
}

/// Draws `curves` into an SVG file at `path` (written atomically).
pub fn write_svg(path: &Path, title: &str, curves: &[Curve]) -> Result<()> {
    let x_max = curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.0))
        .fold(1.0, f64::max);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 520)).into_drawing_area();
        let draw = |e: DrawingAreaErrorKind<_>| RunError::Draw {
            path: path.to_owned(),
            message: e.to_string(),
        };
        root.fill(&WHITE).map_err(draw)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..x_max, 0.0..1.0)
            .map_err(draw)?;
        chart
            .configure_mesh()
            .x_desc("environment steps")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_desc(format!("goal reached, last {WINDOW} episodes"))
            .draw()
            .map_err(draw)?;
        for (k, curve) in curves.iter().enumerate() {
            let color = Palette99::pick(k).to_rgba();
            chart
                .draw_series(LineSeries::new(
                    curve.points.iter().copied(),
                    color.stroke_width(2),
                ))
                .map_err(draw)?
                .label(curve.label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(draw)?;
        root.present().map_err(draw)?;
    }
    write_atomic(path, svg.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_success_rate_is_a_moving_share_of_goal_episodes() {
        let root = tempfile::Builder::new()
            .prefix("gaitlab-curves-")
            .tempdir()
            .unwrap();
        let dir = root.path();
        let metrics = dir.join("metrics.jsonl");
        let mut text = String::from("{\"kind\":\"train\",\"step\":5,\"loss\":1.0}\n");
        for k in 0..60u32 {
            let goal = if k % 2 == 1 { 10.0 } else { 0.0 };
            text += &format!(
                "{{\"kind\":\"episode\",\"step\":{},\"return\":{goal},\"reward_terms\":{{\"goal\":{goal},\"fall\":0.0}}}}\n",
                10 * (k + 1)
            );
        }
        std::fs::write(&metrics, text).unwrap();
        let curve = success_curve(&[(metrics.clone(), 0)], "pose 1").unwrap();
        assert_eq!(curve.points.len(), 60);
        assert_eq!(curve.points[0], (10.0, 0.0));
        assert_eq!(curve.points[1], (20.0, 0.5));
        assert_eq!(curve.points[59], (600.0, 0.5));
        // A second attempt's file continues the steps and the window.
        let files = [(metrics.clone(), 0), (metrics.clone(), 600)];
        let both = success_curve(&files, "pose 1").unwrap();
        assert_eq!(both.points.len(), 120);
        assert_eq!(both.points[60], (610.0, 0.5));
        assert_eq!(both.points[119], (1200.0, 0.5));
        let svg = dir.join("curves.svg");
        write_svg(&svg, "level 1", &[curve]).unwrap();
        let page = std::fs::read_to_string(&svg).unwrap();
        assert!(page.starts_with("<svg") && page.contains("pose 1") && page.contains("polyline"));
        std::fs::write(&metrics, "not json\n").unwrap();
        let err = success_curve(&[(metrics, 0)], "x").unwrap_err();
        assert!(
            err.chain().to_string().contains("line 1"),
            "{}",
            err.chain()
        );
    }
}
