//! ETH/UCY pedestrian tracks (Pellegrini et al., ICCV 2009; Lerner et al., Eurographics
//! 2007) in the common four-column text form: `frame pedestrian x y` a line, whitespace
//! separated, `x` and `y` in metres.
//!
//! Each pedestrian becomes a recorded mover: a `PEDESTRIAN_SIZE` square centred on its
//! track (its reference point is the square's centre: `rear_overhang` half its side),
//! heading along its motion, present from its first frame to its last, its `max_accel`
//! [`PEDESTRIAN_ACCEL`] (a walker turns or stops within a second or so: what the robot's
//! passive-safety check allows for beyond the velocity it estimates).
//! Frames are [`SECONDS_PER_FRAME`] apart (the datasets annotate every tenth frame of
//! 25 fps video, 0.4 s, and number frames by video frame); time 0 is the file's first
//! frame, less `time_offset`. A pedestrian seen in one frame only has no motion and is
//! left out. The world is the tracks' bounding box with the robot's start and goal, grown
//! by [`MARGIN`]; it has no static obstacles (the files give none).

use std::collections::BTreeMap;
use std::path::Path;

use super::{file_name, read_text};
use crate::scenario::{
    DecisionConfig, MovingObstacle, PlannerConfig, Pose, Robot, Scenario, SimConfig,
    TrajectoryPoint, WorldBounds,
};
use crate::{Error, Result};

/// Seconds between two frame numbers (25 fps video).
pub const SECONDS_PER_FRAME: f64 = 0.04;

/// Side of a pedestrian's square footprint (metres): shoulder width with a little room.
pub const PEDESTRIAN_SIZE: f64 = 0.5;

pub use crate::scenario::PEDESTRIAN_ACCEL;

/// How far the world reaches beyond the tracks, the start and the goal (metres).
pub const MARGIN: f64 = 2.0;

/// One row of a track file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackRow {
    /// Video frame number.
    pub frame: f64,
    /// Pedestrian id.
    pub id: f64,
    /// x (metres).
    pub x: f64,
    /// y (metres).
    pub y: f64,
}

/// The largest pedestrian id read: every whole number up to it is exact in an `f64`, so
/// two ids written differently are two pedestrians.
pub const MAX_ID: f64 = 9_007_199_254_740_992.0; // 2^53

/// Parses a track file; `file` names it in errors. A pedestrian id must be a whole number
/// (`3` or `3.0`; `3.5` would be merged with pedestrian 3 by any rounding), and a
/// pedestrian is seen at most once a frame.
pub fn parse_tracks(text: &str, file: &str) -> Result<Vec<TrackRow>> {
    let mut rows = Vec::new();
    let mut seen: std::collections::HashMap<(u64, i64), usize> = std::collections::HashMap::new();
    for (n, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split_whitespace().collect();
        let at = || format!("line {}", n + 1);
        if fields.len() != 4 {
            return Err(Error::format(
                file,
                at(),
                format!("expected 4 fields (frame, id, x, y), got {}", fields.len()),
            ));
        }
        let mut v = [0.0; 4];
        for (k, (name, text)) in ["frame", "id", "x", "y"].iter().zip(&fields).enumerate() {
            v[k] = text
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    Error::format(file, at(), format!("{name} must be a number, got {text:?}"))
                })?;
        }
        if v[1].fract() != 0.0 || v[1].abs() > MAX_ID {
            return Err(Error::format(
                file,
                at(),
                format!(
                    "id must be a whole number of at most 2^53 in size, got {:?}",
                    fields[1]
                ),
            ));
        }
        // +0.0 and -0.0 are one frame
        let frame_key = (v[0] + 0.0).to_bits();
        if let Some(first) = seen.insert((frame_key, v[1] as i64), n + 1) {
            return Err(Error::format(
                file,
                at(),
                format!(
                    "pedestrian {} is at frame {} already on line {first}",
                    fields[1], fields[0]
                ),
            ));
        }
        rows.push(TrackRow {
            frame: v[0],
            id: v[1],
            x: v[2],
            y: v[3],
        });
    }
    if rows.is_empty() {
        return Err(Error::format(file, "end of file", "no tracks"));
    }
    Ok(rows)
}

/// The recorded movers of `rows`, one per pedestrian seen in two frames or more, in
/// order of id; time 0 at the first frame, less `time_offset` seconds. A point is kept only
/// from `time_offset` on (a pedestrian who has left by then is left out).
pub fn pedestrians(rows: &[TrackRow], time_offset: f64) -> Vec<MovingObstacle> {
    let first = rows.iter().map(|r| r.frame).fold(f64::INFINITY, f64::min);
    let mut by_id: BTreeMap<i64, Vec<(f64, f64, f64)>> = BTreeMap::new();
    for r in rows {
        let t = (r.frame - first) * SECONDS_PER_FRAME - time_offset;
        by_id.entry(r.id as i64).or_default().push((t, r.x, r.y));
    }
    let half = 0.5 * PEDESTRIAN_SIZE;
    let mut out = Vec::new();
    for (_, mut track) in by_id {
        track.sort_by(|a, b| a.0.total_cmp(&b.0));
        track.dedup_by(|b, a| b.0 == a.0);
        track.retain(|p| p.0 >= 0.0);
        if track.len() < 2 {
            continue;
        }
        // heading along each leg, the last point keeping the last leg's
        let headings: Vec<f64> = (0..track.len())
            .map(|i| {
                let (a, b) = if i + 1 < track.len() {
                    (track[i], track[i + 1])
                } else {
                    (track[i - 1], track[i])
                };
                (b.2 - a.2).atan2(b.1 - a.1)
            })
            .collect();
        let points = track
            .iter()
            .zip(&headings)
            .map(|(&(t, x, y), &theta)| TrajectoryPoint {
                t,
                x,
                y,
                theta,
                speed: None,
            })
            .collect();
        out.push(MovingObstacle {
            max_accel: Some(PEDESTRIAN_ACCEL),
            ..MovingObstacle::recorded(
                points,
                (Some(PEDESTRIAN_SIZE), Some(PEDESTRIAN_SIZE), Some(half)),
            )
        });
    }
    out
}

/// The scenario of a track file with the caller's robot, start and goal.
pub fn from_ethucy(
    path: &Path,
    start: Pose,
    goal: Pose,
    robot: &Robot,
    time_offset: f64,
) -> Result<Scenario> {
    if !(time_offset.is_finite() && time_offset >= 0.0) {
        return Err(Error::argument(
            "time_offset",
            format!("must be >= 0, got {time_offset}"),
        ));
    }
    let rows = parse_tracks(&read_text(path)?, &path.display().to_string())?;
    let mut xs: Vec<f64> = rows.iter().map(|r| r.x).collect();
    let mut ys: Vec<f64> = rows.iter().map(|r| r.y).collect();
    xs.extend([start.x, goal.x]);
    ys.extend([start.y, goal.y]);
    let lo = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min) - MARGIN;
    let hi = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max) + MARGIN;
    let movers = pedestrians(&rows, time_offset);
    let name = file_name(path);
    let scenario = Scenario {
        name: Some(name.clone()),
        description: Some(format!(
            "{} recorded pedestrians of {name} (ETH/UCY), from {time_offset} s into the recording",
            movers.len()
        )),
        world: WorldBounds {
            xmin: lo(&xs),
            ymin: lo(&ys),
            xmax: hi(&xs),
            ymax: hi(&ys),
        },
        robot: robot.clone(),
        start,
        goal,
        static_obstacles: Vec::new(),
        moving_obstacles: movers,
        planner: PlannerConfig::default(),
        decision: DecisionConfig::default(),
        sim: SimConfig::default(),
    };
    scenario.validate()?;
    Ok(scenario)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tracks_become_movers_with_their_times() {
        let rows =
            parse_tracks("10 1 0.0 0.0\n20 1 0.4 0.0\n20 2 5 5\n30 1 0.8 0.3\n", "f").unwrap();
        let movers = pedestrians(&rows, 0.0);
        assert_eq!(movers.len(), 1, "pedestrian 2 is seen once");
        let points = movers[0].trajectory.as_ref().unwrap();
        assert_eq!(points.len(), 3);
        assert!((points[1].t - 0.4).abs() < 1e-12 && (points[2].t - 0.8).abs() < 1e-12);
        // the reference point is the centre, the file's position
        assert_eq!((points[1].x, points[1].y), (0.4, 0.0));
        assert_eq!(movers[0].rear_overhang, Some(0.25));
        assert!((movers[0].speed - 0.5f64.hypot(0.0).max(0.4f64.hypot(0.3) / 0.4)).abs() < 1e-12);
    }

    #[test]
    fn a_bad_row_names_its_line() {
        let e = parse_tracks("10 1 0 0\n20 1 x 0\n", "f.txt").unwrap_err();
        assert_eq!(
            e.to_string(),
            "f.txt: line 2: x must be a number, got \"x\""
        );
    }

    #[test]
    fn ids_are_whole_numbers_and_a_pedestrian_is_once_a_frame() {
        let e = parse_tracks("10 1 0 0\n10 1.5 1 1\n", "f.txt").unwrap_err();
        assert_eq!(
            e.to_string(),
            "f.txt: line 2: id must be a whole number of at most 2^53 in size, got \"1.5\""
        );
        assert!(parse_tracks("10 1.0 0 0\n20 1 1 1\n", "f").is_ok());
        let e = parse_tracks("10 1 0 0\n\n10 1 1 1\n", "f.txt").unwrap_err();
        assert_eq!(
            e.to_string(),
            "f.txt: line 3: pedestrian 1 is at frame 10 already on line 1"
        );
    }
}
