//! A turn in several moves out of a pose boxed in at both ends (docs/fleet.md, "turning
//! in several moves"): a car that can neither turn away driving forward nor back off far
//! enough to, with obstacles close ahead and behind, turns as a driver does in a narrow
//! street, at full lock forward, then at full lock backing, then forward again, until it
//! stands where it can turn away (the caller's `free`).
//!
//! The search is breadth first over the number of moves (the fewest direction changes,
//! then the shortest), a move driving forward or backing at full lock either way or
//! straight, as far as it stays clear or half that, the directions alternating. Each move
//! is certified by conservative advancement: from a pose whose rectangle clears
//! everything by `c`, no point of it comes closer than `d_safe` while the reference point
//! drives `(c − d_safe) / (1 + |κ| r)` further (`r` the rectangle's reach from the
//! reference point, `κ` the move's curvature: the bound `path::certify` certifies a path
//! by), and a move ends where the clearance falls below [`ROOM`] × `d_safe`, so that the
//! next one has room to start. Poses are merged on a grid of [`CELL`] and [`HEADING_BIN`]
//! (hybrid A*'s way; Dolgov, Thrun, Montemerlo & Diebel 2008, as `planner::lattice`).

use std::collections::VecDeque;
use std::f64::consts::{FRAC_PI_2, TAU};

use rustc_hash::FxHashSet;

use crate::geometry::{Clearance, Pose2};
use crate::path::moves::pose_along;
use crate::path::StagingMove;

/// The most moves a turn may take.
pub const MAX_MOVES: usize = 8;
/// The fraction of full lock the arcs turn at: a hair inside the robot's limit.
pub const LOCK: f64 = 0.98;
/// The clearance a move ends at, in multiples of `d_safe`: room for the next to start.
pub const ROOM: f64 = 2.0;
/// The shortest move kept (world units).
const MIN_MOVE: f64 = 0.2;
/// The grid poses are merged on: position (world units) and heading (radians).
const CELL: f64 = 0.1;
/// See [`CELL`].
const HEADING_BIN: f64 = TAU / 144.0;
/// Poses reached at most before the search gives up.
const MAX_NODES: usize = 6_000;
/// The smallest step of the conservative advancement: below it the move ends.
const MIN_STEP: f64 = 1e-3;

/// A pose of the search: the move that reached it and the pose it came from.
struct Node {
    pose: Pose2,
    parent: usize,
    by: Option<StagingMove>,
    moves: usize,
    length: f64,
}

/// The fewest moves, then the shortest, that take a robot of `clearance`'s rectangle
/// from `start` to a pose where `free` holds, each keeping `d_safe` (see the module's
/// note); `None` where the search finds none within [`MAX_MOVES`] moves and
/// [`MAX_NODES`] poses.
pub fn turn_free(
    clearance: &Clearance,
    start: &Pose2,
    radius: f64,
    d_safe: f64,
    free: &dyn Fn(&Pose2) -> bool,
) -> Option<Vec<StagingMove>> {
    let lock = LOCK / radius;
    let reach = clearance.footprint.reach();
    let mut nodes = vec![Node {
        pose: *start,
        parent: 0,
        by: None,
        moves: 0,
        length: 0.0,
    }];
    let mut seen: FxHashSet<(i64, i64, i64)> = FxHashSet::default();
    seen.insert(cell(start));
    let mut queue = VecDeque::from([0usize]);
    let mut found: Option<usize> = None;
    while let Some(at) = queue.pop_front() {
        let (pose, moves) = (nodes[at].pose, nodes[at].moves);
        if found.is_some_and(|f| nodes[f].moves <= moves) || moves >= MAX_MOVES {
            // every pose of fewer moves is expanded: the best of the found is final
            break;
        }
        let last_reverse = nodes[at].by.map(|m| m.reverse);
        for reverse in [true, false] {
            if last_reverse == Some(reverse) {
                continue;
            }
            for curvature in [lock, -lock, 0.0] {
                let cap = if curvature == 0.0 {
                    2.0 * radius
                } else {
                    FRAC_PI_2 / lock
                };
                let most = clear_length(clearance, (&pose, reverse, curvature), cap, d_safe, reach);
                for length in [most, 0.5 * most] {
                    if length < MIN_MOVE {
                        continue;
                    }
                    let m = StagingMove::driven(pose, reverse, curvature, length);
                    if !seen.insert(cell(&m.to)) || nodes.len() >= MAX_NODES {
                        continue;
                    }
                    nodes.push(Node {
                        pose: m.to,
                        parent: at,
                        by: Some(m),
                        moves: moves + 1,
                        length: nodes[at].length + length,
                    });
                    let k = nodes.len() - 1;
                    if free(&m.to) {
                        if found.is_none_or(|f| nodes[k].length < nodes[f].length) {
                            found = Some(k);
                        }
                    } else {
                        queue.push_back(k);
                    }
                }
            }
        }
    }
    let mut k = found?;
    let mut moves = Vec::new();
    while let Some(m) = nodes[k].by {
        moves.push(m);
        k = nodes[k].parent;
    }
    moves.reverse();
    Some(moves)
}

/// The grid cell of a pose (see [`CELL`]).
fn cell(p: &Pose2) -> (i64, i64, i64) {
    let heading = p.theta.rem_euclid(TAU);
    (
        (p.x / CELL).round() as i64,
        (p.y / CELL).round() as i64,
        (heading / HEADING_BIN).round() as i64 % (TAU / HEADING_BIN).round() as i64,
    )
}

/// How far, up to `cap`, a move from `from` (backing where `reverse`, at `curvature`)
/// keeps `d_safe` by conservative advancement, to the last pose where the clearance is
/// still [`ROOM`] × `d_safe` (see the module's note).
fn clear_length(
    clearance: &Clearance,
    (from, reverse, curvature): (&Pose2, bool, f64),
    cap: f64,
    d_safe: f64,
    reach: f64,
) -> f64 {
    let rate = 1.0 + curvature.abs() * reach;
    let room = ROOM * d_safe;
    let cutoff = room + 1.0;
    let (mut s, mut roomy) = (0.0, 0.0);
    loop {
        let c = clearance.at(&pose_along(from, reverse, curvature, s), cutoff);
        if c >= room {
            roomy = s;
        }
        let step = (c - d_safe) / rate;
        if step < MIN_STEP {
            return roomy;
        }
        s += step;
        if s >= cap {
            // the poses up to `cap` are covered by the last step: is `cap` roomy too?
            let c = clearance.at(&pose_along(from, reverse, curvature, cap), cutoff);
            return if c >= room { cap } else { roomy };
        }
    }
}
