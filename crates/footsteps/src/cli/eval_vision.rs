//! The camera pipeline's part of `footsteps eval --camera images`: the detector's recall
//! and precision, the image tracker and the leader box, summed over a scenario's runs.

use footsteps::run::{DepthBand, VisionScore};
use serde::Serialize;
use std::fmt::Write as _;

/// The [`footsteps::run::VisionScore`]s of a scenario's runs, summed.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct VisionSummary {
    /// Runs with rendered frames.
    pub runs: usize,
    /// Frames handled.
    pub frames: usize,
    /// Frames that ran the detector.
    pub detection_frames: usize,
    /// Frames the image tracker followed the leader on.
    pub tracker_frames: usize,
    /// Tracker losses before the next detection step.
    pub tracker_losses: usize,
    /// Tracker (re)starts.
    pub tracker_starts: usize,
    /// People judged for recall, and found.
    pub people_judged: usize,
    /// Of those, found.
    pub people_found: usize,
    /// Detections, and those on a person.
    pub detections: usize,
    /// Of those, on a person.
    pub detections_on_people: usize,
    /// `people_found / people_judged`.
    pub detector_recall: Option<f64>,
    /// `detections_on_people / detections`.
    pub detector_precision: Option<f64>,
    /// Recall by depth band, summed.
    pub recall_by_depth: Vec<DepthBand>,
    /// Frames after the bootstrap with a leader box.
    pub leader_box_frames: usize,
    /// Of those, on someone else.
    pub leader_box_on_other: usize,
    /// Of those, on nobody.
    pub leader_box_on_nobody: usize,
    /// Largest per-run 99th percentile of a detection frame's CPU time (ms).
    pub detection_frame_cpu_p99_ms: Option<f64>,
    /// Largest per-run 99th percentile of a tracker frame's CPU time (ms).
    pub tracker_frame_cpu_p99_ms: Option<f64>,
}

/// The summary of the runs' vision scores; `None` without any.
pub fn summarise_vision<'a>(
    scores: impl IntoIterator<Item = &'a VisionScore>,
) -> Option<VisionSummary> {
    let scores: Vec<&VisionScore> = scores.into_iter().collect();
    if scores.is_empty() {
        return None;
    }
    let mut s = VisionSummary {
        runs: scores.len(),
        ..VisionSummary::default()
    };
    let worst = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, b) => a.or(b),
    };
    for v in scores {
        s.frames += v.frames;
        s.detection_frames += v.detection_frames;
        s.tracker_frames += v.tracker_frames;
        s.tracker_losses += v.tracker_losses;
        s.tracker_starts += v.tracker_starts;
        s.people_judged += v.people_judged;
        s.people_found += v.people_found;
        s.detections += v.detections;
        s.detections_on_people += v.detections_on_people;
        s.leader_box_frames += v.leader_box_frames;
        s.leader_box_on_other += v.leader_box_on_other;
        s.leader_box_on_nobody += v.leader_box_on_nobody;
        for band in &v.recall_by_depth {
            match s
                .recall_by_depth
                .iter_mut()
                .find(|b| b.from_m == band.from_m)
            {
                Some(b) => {
                    b.judged += band.judged;
                    b.found += band.found;
                }
                None => s.recall_by_depth.push(*band),
            }
        }
        s.detection_frame_cpu_p99_ms = worst(
            s.detection_frame_cpu_p99_ms,
            v.detection_frame_ms.and_then(|t| t.cpu_p99_ms),
        );
        s.tracker_frame_cpu_p99_ms = worst(
            s.tracker_frame_cpu_p99_ms,
            v.tracker_frame_ms.and_then(|t| t.cpu_p99_ms),
        );
    }
    s.detector_recall =
        (s.people_judged > 0).then(|| s.people_found as f64 / s.people_judged as f64);
    s.detector_precision =
        (s.detections > 0).then(|| s.detections_on_people as f64 / s.detections as f64);
    Some(s)
}

/// The camera pipeline's table under its heading, when any of `summaries` rendered
/// frames; nothing otherwise.
pub fn vision_section(s: &mut String, summaries: &[super::eval::ScenarioSummary]) {
    let rows: Vec<(String, VisionSummary)> = summaries
        .iter()
        .filter_map(|r| r.vision.clone().map(|v| (r.scenario.clone(), v)))
        .collect();
    if !rows.is_empty() {
        let _ = writeln!(
            s,
            "\nThe camera pipeline on rendered frames (docs/CLI.md, `vision`):\n"
        );
        vision_table(s, &rows);
    }
}

/// The camera pipeline's table, one row per scenario that rendered frames.
pub fn vision_table(s: &mut String, rows: &[(String, VisionSummary)]) {
    let _ = writeln!(
        s,
        "| scenario | frames | detection / tracker frames | detector recall (0–2 / 2–4 / 4–6 / 6–8 m) | detector precision | tracker losses / starts | leader box on someone else / nobody | detection / tracker frame CPU p99 (ms) |"
    );
    let _ = writeln!(s, "| --- | --- | --- | --- | --- | --- | --- | --- |");
    let share = |x: Option<f64>| x.map_or("–".to_string(), |x| format!("{x:.2}"));
    for (name, v) in rows {
        let bands: Vec<String> = v
            .recall_by_depth
            .iter()
            .map(|b| share((b.judged > 0).then(|| b.found as f64 / b.judged as f64)))
            .collect();
        let ms = |x: Option<f64>| x.map_or("–".to_string(), |x| format!("{x:.1}"));
        let _ = writeln!(
            s,
            "| {name} | {} | {} / {} | {} ({}) | {} | {} / {} | {} / {} of {} | {} / {} |",
            v.frames,
            v.detection_frames,
            v.tracker_frames,
            share(v.detector_recall),
            bands.join(" / "),
            share(v.detector_precision),
            v.tracker_losses,
            v.tracker_starts,
            v.leader_box_on_other,
            v.leader_box_on_nobody,
            v.leader_box_frames,
            ms(v.detection_frame_cpu_p99_ms),
            ms(v.tracker_frame_cpu_p99_ms),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn score(judged: usize, found: usize, detections: usize, on_people: usize) -> VisionScore {
        VisionScore {
            frames: 10,
            detection_frames: 4,
            tracker_frames: 6,
            people_judged: judged,
            people_found: found,
            detections,
            detections_on_people: on_people,
            recall_by_depth: vec![DepthBand {
                from_m: 0.0,
                to_m: 2.0,
                judged,
                found,
            }],
            ..VisionScore::default()
        }
    }

    #[test]
    fn runs_are_summed_before_the_ratios_are_taken() {
        let runs = [score(10, 9, 10, 10), score(30, 15, 20, 10)];
        let s = summarise_vision(&runs).unwrap_or_default();
        assert_eq!(
            (s.runs, s.frames, s.people_judged, s.people_found),
            (2, 20, 40, 24)
        );
        assert_eq!(s.detector_recall, Some(0.6));
        assert_eq!(s.detector_precision, Some(20.0 / 30.0));
        assert_eq!(s.recall_by_depth.len(), 1);
        assert_eq!(
            (s.recall_by_depth[0].judged, s.recall_by_depth[0].found),
            (40, 24)
        );
        let mut table = String::new();
        vision_table(&mut table, &[("hallway".into(), s)]);
        assert!(
            table.contains("| hallway | 20 | 8 / 12 | 0.60 (0.60) | 0.67 |"),
            "{table}"
        );
        assert!(summarise_vision(&[]).is_none());
    }

    #[test]
    fn the_section_appears_only_when_a_scenario_rendered_frames() {
        let boxes = super::super::eval::summarise("hallway", &[]);
        let mut out = String::new();
        vision_section(&mut out, std::slice::from_ref(&boxes));
        assert!(out.is_empty(), "{out}");
        let mut rendered = boxes.clone();
        rendered.scenario = "lab".into();
        rendered.vision = summarise_vision(&[score(4, 3, 3, 3)]);
        vision_section(&mut out, &[boxes, rendered]);
        assert!(
            out.contains("rendered frames") && out.contains("| lab |"),
            "{out}"
        );
        assert!(!out.contains("| hallway |"), "{out}");
    }
}
