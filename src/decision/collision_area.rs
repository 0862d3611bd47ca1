//! The geometry behind the decision algorithm: each vehicle's margin-grown footprint
//! moving along its heading, the paper's four-point collision area of two crossing strips
//! (Fig. 7), the area of a shared lane (Fig. 9), the occupancy windows, and the exact
//! contact interval of the two rectangles.
//!
//! Everything works in a vehicle's own coordinate `s` along its heading, measured from its
//! reference point at the time of the assessment; one `sin_cos` per vehicle, no allocation.

use parry2d_f64::na::{Point2, Vector2};

use super::{Mover, Window};

/// A vehicle with its heading frame and its footprint grown by the safety margin on every
/// side, computed once per assessment.
#[derive(Debug, Clone, Copy)]
pub(super) struct Track {
    /// Reference point now.
    pub(super) p: Point2<f64>,
    /// Unit heading.
    pub(super) t: Vector2<f64>,
    /// Unit left normal (`t` turned by +90°).
    pub(super) n: Vector2<f64>,
    /// Speed along `t` (>= 0).
    pub(super) speed: f64,
    /// `s` of the grown rear edge now: `-rear_overhang - margin`.
    pub(super) rear: f64,
    /// `s` of the grown front edge now: `length - rear_overhang + margin`.
    pub(super) front: f64,
    /// Half the grown length: `length / 2 + margin`.
    pub(super) half_length: f64,
    /// Half the grown width, the strip's half-width: `width / 2 + margin`.
    pub(super) half_width: f64,
    /// `s` of the footprint's centre (grown or not): `length / 2 - rear_overhang`.
    pub(super) centre_offset: f64,
}

impl Track {
    /// The track of `m` with its footprint grown by `margin` on all four sides.
    pub(super) fn new(m: &Mover, margin: f64) -> Self {
        let (sin, cos) = m.pose.theta.sin_cos();
        let fp = &m.footprint;
        Track {
            p: m.pose.position(),
            t: Vector2::new(cos, sin),
            n: Vector2::new(-sin, cos),
            speed: m.speed,
            rear: -fp.rear_overhang - margin,
            front: fp.length - fp.rear_overhang + margin,
            half_length: 0.5 * fp.length + margin,
            half_width: 0.5 * fp.width + margin,
            centre_offset: fp.center_offset(),
        }
    }

    /// The velocity vector `speed · t` (eq. 8's `u⃗` or `v⃗_i`).
    pub(super) fn velocity(&self) -> Vector2<f64> {
        self.t * self.speed
    }

    /// The footprint's centre now.
    pub(super) fn centre(&self) -> Point2<f64> {
        self.p + self.t * self.centre_offset
    }

    /// The grown footprint's corners at time `time`, counter-clockwise from the rear right.
    pub(super) fn grown_corners(&self, time: f64) -> [Point2<f64>; 4] {
        let p = self.p + self.t * (self.speed * time);
        let rear = self.t * self.rear;
        let front = self.t * self.front;
        let side = self.n * self.half_width;
        [
            p + rear - side,
            p + front - side,
            p + front + side,
            p + rear + side,
        ]
    }

    /// The span `[s_min, s_max]` of points projected on the heading.
    pub(super) fn span(&self, points: &[Point2<f64>; 4]) -> (f64, f64) {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for q in points {
            let s = self.t.dot(&(q - self.p));
            lo = lo.min(s);
            hi = hi.max(s);
        }
        (lo, hi)
    }

    /// When the grown footprint overlaps the stretch `[s_min, s_max]` of its own line:
    /// entry when the front reaches `s_min`, exit when the rear passes `s_max`. `None` when
    /// it never does: the stretch is wholly behind the rear, or ahead of a stationary
    /// vehicle. A stationary vehicle already overlapping stays: `[0, INFINITY]`.
    pub(super) fn window(&self, s_min: f64, s_max: f64) -> Option<Window> {
        if self.rear >= s_max {
            return None;
        }
        if self.speed > 0.0 {
            Some(Window {
                entry: (s_min - self.front).max(0.0) / self.speed,
                exit: (s_max - self.rear) / self.speed,
            })
        } else if self.front > s_min {
            Some(Window {
                entry: 0.0,
                exit: f64::INFINITY,
            })
        } else {
            None
        }
    }

    /// The paper's `ct` (step B): the time the footprint's centre needs to reach the
    /// point at `s_c` on its line. Clamped at 0 when the centre has already passed it
    /// (the footprint is then still in the area, or the encounter would be no conflict),
    /// `INFINITY` at speed 0.
    pub(super) fn time_to(&self, s_c: f64) -> f64 {
        if self.speed > 0.0 {
            ((s_c - self.centre_offset) / self.speed).max(0.0)
        } else {
            f64::INFINITY
        }
    }
}

/// The paper's collision area of two crossing strips (Fig. 7).
#[derive(Debug, Clone, Copy)]
pub(super) struct Parallelogram {
    /// The four collision points, counter-clockwise.
    pub(super) corners: [Point2<f64>; 4],
    /// The collision point `(cx, cy)`: the centre, where the two centre lines cross.
    pub(super) centre: Point2<f64>,
    /// `s` of the centre along the robot's line (`λ`).
    pub(super) robot_s: f64,
    /// `s` of the centre along the obstacle's line (`μ`).
    pub(super) obstacle_s: f64,
    /// Half the area's extent along the robot's line.
    pub(super) robot_half_span: f64,
    /// Half the area's extent along the obstacle's line.
    pub(super) obstacle_half_span: f64,
}

/// The intersection of the two strips' bands, `|n_r · (q - p_r)| <= h_r` and
/// `|n_i · (q - p_i)| <= h_i`, for headings with `sin = t_r × t_i != 0` and
/// `cos = t_r · t_i`.
///
/// The centre lines `p_r + λ t_r = p_i + μ t_i` cross at `λ = (d × t_i) / sin`,
/// `μ = (d × t_r) / sin` (`d = p_i - p_r`). Stepping `a` across the robot's band and `b`
/// across the obstacle's moves a point by `a · t_i / sin - b · t_r / sin`, so the corners
/// are `c ± h_r t_i / sin ± h_i t_r / sin`: the four boundary lines intersected pairwise.
/// Along the robot's heading they span `λ ± (h_r |cos| + h_i) / |sin|`, along the
/// obstacle's `μ ± (h_i |cos| + h_r) / |sin|`.
pub(super) fn parallelogram(r: &Track, o: &Track, cos: f64, sin: f64) -> Parallelogram {
    let d = o.p - r.p;
    let lambda = d.perp(&o.t) / sin;
    let mu = d.perp(&r.t) / sin;
    let centre = r.p + r.t * lambda;
    let across_robot = o.t * (r.half_width / sin);
    let across_obstacle = r.t * (-o.half_width / sin);
    let c = [
        centre - across_robot - across_obstacle,
        centre + across_robot - across_obstacle,
        centre + across_robot + across_obstacle,
        centre - across_robot + across_obstacle,
    ];
    // across_robot × across_obstacle = h_r h_i / sin: counter-clockwise for sin > 0.
    let corners = if sin > 0.0 {
        c
    } else {
        [c[0], c[3], c[2], c[1]]
    };
    let (ca, sa) = (cos.abs(), sin.abs());
    Parallelogram {
        corners,
        centre,
        robot_s: lambda,
        obstacle_s: mu,
        robot_half_span: (r.half_width * ca + o.half_width) / sa,
        obstacle_half_span: (o.half_width * ca + r.half_width) / sa,
    }
}

/// The collision area of a shared lane (Fig. 9): the rectangle, aligned with the lane,
/// bounding both grown footprints at `time` (their first contact). The lane's direction
/// is the bisector of the two headings (of one and the reverse of the other when they are
/// opposite), so the area does not depend on which vehicle is the robot; for exactly
/// parallel tracks it is the robot's heading. Across it is the union of the two strips,
/// along it the stretch from the rearmost to the foremost of the two ends.
/// Counter-clockwise.
pub(super) fn lane_area(r: &Track, o: &Track, cos: f64, time: f64) -> [Point2<f64>; 4] {
    let along = if cos >= 0.0 { r.t + o.t } else { r.t - o.t }.normalize();
    let across = Vector2::new(-along.y, along.x);
    let (mut s_lo, mut s_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut l_lo, mut l_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for q in r.grown_corners(time).iter().chain(&o.grown_corners(time)) {
        let v = q - r.p;
        let (s, l) = (along.dot(&v), across.dot(&v));
        s_lo = s_lo.min(s);
        s_hi = s_hi.max(s);
        l_lo = l_lo.min(l);
        l_hi = l_hi.max(l);
    }
    let at = |s: f64, l: f64| r.p + along * s + across * l;
    [
        at(s_lo, l_lo),
        at(s_hi, l_lo),
        at(s_hi, l_hi),
        at(s_lo, l_hi),
    ]
}

/// The times `t >= 0` at which the two grown rectangles overlap (strictly: touching is
/// not overlap), both moving at constant velocity; `None` if never.
///
/// Two rectangles are disjoint exactly when their projections on one of the four edge
/// normals `t_r, n_r, t_i, n_i` are (separating-axis theorem). On axis `k` the obstacle's
/// centre, relative to the robot's, is at `a + b t` (`a = d · k`, `b = w · k`, `w` the
/// relative velocity) and the projections overlap while `|a + b t| < R_k`, `R_k` the sum
/// of the two projected half-extents: one open time interval per axis, and their
/// intersection with `[0, ∞)` is the contact interval.
pub(super) fn contact_interval(r: &Track, o: &Track, cos: f64, sin: f64) -> Option<Window> {
    let d = o.centre() - r.centre();
    let w = o.velocity() - r.velocity();
    let (ca, sa) = (cos.abs(), sin.abs());
    let (lr, wr, lo, wo) = (r.half_length, r.half_width, o.half_length, o.half_width);
    // Projected half-extents: |t_r · t_i| = |n_r · n_i| = |cos|, |t_r · n_i| = |n_r · t_i| = |sin|.
    let axes = [
        (r.t, lr + lo * ca + wo * sa),
        (r.n, wr + lo * sa + wo * ca),
        (o.t, lr * ca + wr * sa + lo),
        (o.n, lr * sa + wr * ca + wo),
    ];
    let mut first = 0.0_f64;
    let mut last = f64::INFINITY;
    for (k, reach) in axes {
        let a = d.dot(&k);
        let b = w.dot(&k);
        if b == 0.0 {
            if a.abs() >= reach {
                return None;
            }
            continue;
        }
        let t1 = (-reach - a) / b;
        let t2 = (reach - a) / b;
        first = first.max(t1.min(t2));
        last = last.min(t1.max(t2));
        if first >= last {
            return None;
        }
    }
    Some(Window {
        entry: first,
        exit: last,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Footprint, Pose2};

    const FP: Footprint = Footprint::new(0.5, 0.25, 0.075);

    fn track(x: f64, y: f64, theta: f64, speed: f64) -> Track {
        Track::new(&Mover::new(Pose2::new(x, y, theta), speed, FP), 0.1)
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn track_grows_the_footprint_on_every_side() {
        // rear = -0.075 - 0.1, front = 0.5 - 0.075 + 0.1, half width 0.125 + 0.1.
        let t = track(1.0, 2.0, 0.0, 1.0);
        assert!(close(t.rear, -0.175) && close(t.front, 0.525));
        assert!(close(t.half_length, 0.35) && close(t.half_width, 0.225));
        assert!(close(t.centre_offset, 0.175));
        let c = t.grown_corners(0.0);
        assert!((c[0] - Point2::new(0.825, 1.775)).norm() < 1e-12);
        assert!((c[2] - Point2::new(1.525, 2.225)).norm() < 1e-12);
        // The grown rectangle is the footprint (0.7 x 0.45, overhang 0.175) the crate draws.
        let grown = Footprint::new(0.7, 0.45, 0.175).corners(&Pose2::new(1.0, 2.0, 0.0));
        for (a, b) in c.iter().zip(grown) {
            assert!((a - b).norm() < 1e-12);
        }
    }

    #[test]
    fn perpendicular_strips_meet_in_a_square() {
        // Robot along y = 0, obstacle along x = 6 heading +y (sin = 1, cos = 0): the bands
        // |y| <= 0.225 and |x - 6| <= 0.225 meet in the square [5.775, 6.225] x
        // [-0.225, 0.225], centred on (6, 0), at λ = 6 on the robot's line and μ = 5 on the
        // obstacle's (it starts at y = -5).
        let r = track(0.0, 0.0, 0.0, 1.0);
        let o = track(6.0, -5.0, std::f64::consts::FRAC_PI_2, 1.4);
        let sin = r.t.perp(&o.t);
        let cos = r.t.dot(&o.t);
        let a = parallelogram(&r, &o, cos, sin);
        let expected = [
            (6.225, -0.225),
            (6.225, 0.225),
            (5.775, 0.225),
            (5.775, -0.225),
        ];
        for (c, (x, y)) in a.corners.iter().zip(expected) {
            assert!((c - Point2::new(x, y)).norm() < 1e-12, "{c:?}");
        }
        assert!((a.centre - Point2::new(6.0, 0.0)).norm() < 1e-12);
        assert!(close(a.robot_s, 6.0) && close(a.obstacle_s, 5.0));
        assert!(close(a.robot_half_span, 0.225) && close(a.obstacle_half_span, 0.225));
        // The same strips with the obstacle heading -y (sin = -1) give the same square,
        // still counter-clockwise.
        let o2 = track(6.0, 5.0, -std::f64::consts::FRAC_PI_2, 1.4);
        let b = parallelogram(&r, &o2, r.t.dot(&o2.t), r.t.perp(&o2.t));
        let area = |c: &[Point2<f64>; 4]| {
            (0..4)
                .map(|i| (c[i].coords).perp(&c[(i + 1) % 4].coords))
                .sum::<f64>()
                / 2.0
        };
        assert!(close(area(&b.corners), 0.45 * 0.45));
        assert!(close(b.obstacle_s, 5.0));
    }

    #[test]
    fn windows_follow_the_grown_ends() {
        let r = track(0.0, 0.0, 0.0, 2.0);
        // Stretch [5.775, 6.225]: the front 0.525 reaches 5.775 after 5.25 / 2 s, the rear
        // -0.175 passes 6.225 after 6.4 / 2 s.
        let w = r.window(5.775, 6.225).unwrap();
        assert!(close(w.entry, 2.625) && close(w.exit, 3.2));
        // Already inside: entry 0.
        let w = r.window(-1.0, 0.3).unwrap();
        assert!(close(w.entry, 0.0) && close(w.exit, 0.475 / 2.0));
        // Wholly behind the rear.
        assert!(r.window(-3.0, -0.2).is_none());
        // Stationary: inside stays forever, ahead is never reached.
        let s = track(0.0, 0.0, 0.0, 0.0);
        assert_eq!(
            s.window(0.5, 1.0),
            Some(Window {
                entry: 0.0,
                exit: f64::INFINITY
            })
        );
        assert!(s.window(0.6, 1.0).is_none());
        assert_eq!(s.time_to(5.0), f64::INFINITY);
        // The centre (0.175) reaches s = 6 after 5.825 / 2 s; a passed point clamps to 0.
        assert!(close(r.time_to(6.0), 2.9125));
        assert_eq!(r.time_to(0.0), 0.0);
    }

    #[test]
    fn contact_of_a_head_on_pair_is_gap_over_closing_speed() {
        // Fronts at 0.425 and 10 - 0.425 = 9.575: gap 9.15, minus 2 margins 8.95, closing at
        // 2.4 /s: contact after 8.95 / 2.4 s. It ends when the grown rears pass each other:
        // the centres (0.175 and 9.825) coincide after 9.65 / 2.4 s and the overlap lasts
        // twice 0.7 / 2.4 s, so it ends after (9.65 + 0.7) / 2.4 s.
        let r = track(0.0, 0.0, 0.0, 1.0);
        let o = track(10.0, 0.0, std::f64::consts::PI, 1.4);
        let c = contact_interval(&r, &o, r.t.dot(&o.t), r.t.perp(&o.t)).unwrap();
        assert!((c.entry - 8.95 / 2.4).abs() < 1e-12, "{c:?}");
        assert!((c.exit - 10.35 / 2.4).abs() < 1e-12, "{c:?}");
        // Shifted sideways by the sum of the grown half-widths, they only touch: no contact.
        let o = track(10.0, 0.45, std::f64::consts::PI, 1.4);
        assert!(contact_interval(&r, &o, r.t.dot(&o.t), r.t.perp(&o.t)).is_none());
    }

    #[test]
    fn contact_now_and_forever() {
        // Same place, same velocity: overlapping from now on, forever.
        let r = track(0.0, 0.0, 0.3, 1.0);
        let c = contact_interval(&r, &r, 1.0, 0.0).unwrap();
        assert_eq!((c.entry, c.exit), (0.0, f64::INFINITY));
        // A past contact is none.
        let o = track(-3.0, 0.0, 0.0, 0.5);
        let r = track(0.0, 0.0, 0.0, 1.0);
        assert!(contact_interval(&r, &o, 1.0, 0.0).is_none());
    }

    #[test]
    fn lane_area_bounds_both_footprints_at_contact() {
        // Head-on pair of the contact test: at t = 8.95 / 2.4 the robot's grown footprint
        // spans [t - 0.175, t + 0.525] and the obstacle's ends at 10 - 1.4 t + 0.175; across,
        // both span [-0.225, 0.225].
        let r = track(0.0, 0.0, 0.0, 1.0);
        let o = track(10.0, 0.0, std::f64::consts::PI, 1.4);
        let t = 8.95 / 2.4;
        let a = lane_area(&r, &o, r.t.dot(&o.t), t);
        let (lo, hi) = (t - 0.175, 10.0 - 1.4 * t + 0.175);
        let expected = [(lo, -0.225), (hi, -0.225), (hi, 0.225), (lo, 0.225)];
        for (c, (x, y)) in a.iter().zip(expected) {
            assert!((c - Point2::new(x, y)).norm() < 1e-12, "{c:?}");
        }
        // The two grown fronts meet in the middle of the contact: t + 0.525 = 10 - 1.4 t - 0.525.
        assert!(((t + 0.525) - (10.0 - 1.4 * t - 0.525)).abs() < 1e-12);
    }
}
