//! Who is ahead of a driver in its lane (docs/method.md §4.6): the first road user its own
//! rectangle would touch, driven on along its path with the others where they are now.
//! The lane is the rectangle's sweep: a road user crossing it counts as much as one
//! driving in it, and one beside it does not.

use parry2d_f64::query;

use super::idm::Leader;
use super::lane::MoverPath;
use crate::geometry::{Footprint, Pose2};
use crate::na::Vector2;

/// Another road user as a driver sees it now.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoadUser {
    /// Its pose.
    pub pose: Pose2,
    /// Its rectangle.
    pub footprint: Footprint,
    /// Its velocity.
    pub velocity: Vector2<f64>,
}

/// The sampling of the sweep, in the driver's lengths; the first touch is then found by
/// bisection to [`REFINE`] of a length.
const SAMPLE: f64 = 0.25;
const REFINE: f64 = 1e-3;

/// The nearest road user of `others` ahead of a driver (`footprint`) at arc `s` of `path`
/// moving at `v`, within `reach` along the path: the gap to it (how far the driver can
/// drive on before its rectangle touches it) and the approach rate (`v` less the other's
/// velocity along the path there). `None` with nobody in the lane within `reach`. A road
/// user the driver touches already is at gap 0.
pub fn leader(
    path: &MoverPath,
    (s, v): (f64, f64),
    footprint: &Footprint,
    others: &[RoadUser],
    reach: f64,
) -> Option<Leader> {
    let here = path.pose_at(s).position();
    let reach = reach.min(path.length() - s).max(0.0);
    let extent = footprint.length + footprint.width;
    let near: Vec<&RoadUser> = others
        .iter()
        .filter(|o| {
            let size = o.footprint.length + o.footprint.width;
            (o.pose.position() - here).norm() <= reach + extent + size
        })
        .collect();
    if near.is_empty() {
        return None;
    }
    let touched = |arc: f64| {
        let pose = path.pose_at(arc);
        let (iso, cuboid) = (footprint.isometry(&pose), footprint.cuboid());
        near.iter().position(|o| {
            let d = query::distance(
                &iso,
                &cuboid,
                &o.footprint.isometry(&o.pose),
                &o.footprint.cuboid(),
            )
            .unwrap_or(f64::INFINITY);
            d <= 0.0
        })
    };
    let step = SAMPLE * footprint.length;
    let (mut free, mut k) = (s, 0usize);
    let (hit, mut at) = loop {
        let arc = (s + k as f64 * step).min(s + reach);
        if let Some(i) = touched(arc) {
            break (i, arc);
        }
        if arc >= s + reach {
            return None;
        }
        free = arc;
        k += 1;
    };
    if at > s {
        while at - free > REFINE * footprint.length {
            let mid = 0.5 * (free + at);
            if touched(mid).is_some() {
                at = mid;
            } else {
                free = mid;
            }
        }
    }
    let ahead = path.pose_at(at).heading();
    let other = near[hit];
    Some(Leader {
        gap: free - s,
        approach: v - other.velocity.dot(&ahead),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const CAR: Footprint = Footprint {
        length: 4.0,
        width: 2.0,
        rear_overhang: 1.0,
    };

    fn line() -> MoverPath {
        MoverPath::Line {
            start: Pose2::new(0.0, 0.0, 0.0),
            speed: 10.0,
        }
    }

    fn user(x: f64, y: f64, theta: f64, speed: f64) -> RoadUser {
        RoadUser {
            pose: Pose2::new(x, y, theta),
            footprint: CAR,
            velocity: Vector2::new(theta.cos(), theta.sin()) * speed,
        }
    }

    #[test]
    fn the_gap_is_bumper_to_bumper_along_the_lane() {
        // the driver's front at 3, the leader's rear at 30 - 1 = 29: a gap of 26
        let ahead = user(30.0, 0.0, 0.0, 4.0);
        let l = leader(&line(), (0.0, 10.0), &CAR, &[ahead], 100.0).unwrap();
        assert!((l.gap - 26.0).abs() < 4.0 * REFINE, "{}", l.gap);
        assert!((l.approach - 6.0).abs() < 1e-12);
        // out of reach, beside the lane, or behind: nobody
        assert_eq!(leader(&line(), (0.0, 10.0), &CAR, &[ahead], 20.0), None);
        let beside = user(30.0, 2.5, 0.0, 4.0);
        assert_eq!(leader(&line(), (0.0, 10.0), &CAR, &[beside], 100.0), None);
        let behind = user(-10.0, 0.0, 0.0, 4.0);
        assert_eq!(leader(&line(), (0.0, 10.0), &CAR, &[behind], 100.0), None);
    }

    #[test]
    fn a_road_user_crossing_the_lane_is_a_leader_with_no_speed_along_it() {
        // standing across the lane at x = 20: its near side at 19, the driver's front at
        // arc + 3, so a gap of 16; its velocity along the lane is none
        let across = user(20.0, -1.0, std::f64::consts::FRAC_PI_2, 1.5);
        let l = leader(&line(), (0.0, 10.0), &CAR, &[across], 100.0).unwrap();
        assert!((l.gap - 16.0).abs() < 4.0 * REFINE, "{}", l.gap);
        assert!((l.approach - 10.0).abs() < 1e-12);
        // the nearest of two
        let far = user(60.0, 0.0, 0.0, 0.0);
        let l2 = leader(&line(), (0.0, 10.0), &CAR, &[far, across], 100.0).unwrap();
        assert_eq!(l2, l);
    }

    #[test]
    fn a_road_user_already_touched_is_at_gap_zero() {
        let touching = user(3.5, 0.0, 0.0, 0.0); // its rear at 2.5, the front at 3
        let l = leader(&line(), (0.0, 3.0), &CAR, &[touching], 50.0).unwrap();
        assert_eq!(l.gap, 0.0);
    }
}
