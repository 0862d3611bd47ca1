//! The movers as they truly move in a run (docs/method.md §4.6): replayed from the
//! scenario (a constant velocity or a recording, blind to the robot), or reacting. A
//! reactive mover's state (where it is, how fast, the acceleration it holds) is part of
//! the world's state: at the start of every step each reactive mover chooses its
//! acceleration for the step from where everyone is then, the robot included (an
//! Intelligent Driver Model driver along its path, a social force pedestrian), and holds
//! it through the step, so that its pose at any moment of the step, which the contact
//! checks between two steps ask for, is known exactly. The robot is told nothing of it.

use std::sync::Arc;

use super::driven::{Driven, Due, RouteIntent};
use super::driver::Driver;
use super::motion::mover_pose;
use super::profile::BrakingProfile;
use crate::geometry::{Footprint, Pose2};
use crate::local::SpeedLimits;
use crate::na::{Point2, Vector2};
use crate::path::Route;
use crate::scenario::{Behaviour, MovingObstacle, Robot, Scenario, TrafficTunables};
use crate::traffic::stop_check::{stops_clear, turned, TURN_RATE};
use crate::traffic::{MoverPath, Other, RoadUser, Role, SocialForceParams};
use crate::world::World;

/// How far (in the model's ranges) a pedestrian feels a road user or an obstacle: beyond
/// ten ranges the repulsion is below e⁻¹⁰ of its strength.
const FELT_WITHIN: f64 = 10.0;

/// Below this fraction of its fastest recorded speed a pedestrian keeps its heading: its
/// body does not spin with the small velocities of standing and sidestepping (its corners
/// would sweep into whoever it stands beside).
const TURNS_ABOVE: f64 = 0.1;

/// The movers' truth during one step, as the contact checks between two steps read it.
#[derive(Clone, Copy)]
pub(super) struct TruthInStep<'a> {
    pub(super) traffic: &'a Traffic,
    pub(super) specs: &'a [MovingObstacle],
    pub(super) shapes: &'a [Footprint],
    /// The entry that is the robot itself, in a fleet (never an obstacle to itself).
    pub(super) own: Option<usize>,
}

impl TruthInStep<'_> {
    /// Mover `i`'s pose at `t`.
    pub(super) fn pose(&self, i: usize, t: f64) -> Option<Pose2> {
        if self.own == Some(i) {
            return None;
        }
        self.traffic.pose_at(i, &self.specs[i], t).map(|(p, _)| p)
    }

    /// The fastest mover `i` goes in the step from `t` of length `dt`.
    pub(super) fn speed_bound(&self, i: usize, t: f64, dt: f64) -> f64 {
        self.traffic.speed_bound(i, &self.specs[i], t, dt)
    }
}

/// Every mover's truth in a run: the scenario's movers and, in a fleet whose robots
/// each decide alone, the robots after them (docs/fleet.md), each published by its own
/// run every step.
#[derive(Debug, Clone)]
pub(crate) struct Traffic {
    movers: Vec<Truth>,
    /// Each mover's role for a driver: parked (it never moves) or on its way.
    roles: Vec<Role>,
}

/// One mover's truth.
#[derive(Debug, Clone)]
enum Truth {
    /// Its pose is the scenario's at every moment.
    Replayed,
    Driver(Driver),
    Walker(Walker),
    /// A robot of the fleet, as its own run drives it.
    Robot(Driven),
}

/// A social force pedestrian: its state at time `t` (position, velocity, heading) and
/// the acceleration it holds from then.
#[derive(Debug, Clone)]
struct Walker {
    /// When it appears.
    appears: f64,
    path: MoverPath,
    params: SocialForceParams,
    lookahead: f64,
    t: f64,
    p: Point2<f64>,
    vel: Vector2<f64>,
    heading: f64,
    a: Vector2<f64>,
    /// Its size (the larger side): within it of its recording's end, it leaves.
    size: f64,
    /// The speed below which it keeps its heading.
    turns_above: f64,
    /// The heading it turns towards over the step (where it walks at the step's end).
    facing: f64,
    gone: bool,
}

impl Walker {
    /// Position, velocity and heading at `t` (at or after its state's time).
    fn at(&self, t: f64) -> (Point2<f64>, Vector2<f64>, f64) {
        let tau = t - self.t;
        let vel = self.vel + self.a * tau;
        let heading = turned(self.heading, self.facing, TURN_RATE * tau);
        (
            self.p + self.vel * tau + 0.5 * self.a * tau * tau,
            vel,
            heading,
        )
    }
}

impl Traffic {
    /// The movers of `scenario` before the run's first step, each reactive one placed
    /// where it appears, at the speed its path wants then.
    pub(crate) fn new(scenario: &Scenario) -> Self {
        let tunables = &scenario.sim.traffic;
        let robot = &scenario.robot;
        let movers = scenario
            .moving_obstacles
            .iter()
            .map(|m| Truth::of(m, tunables, robot))
            .collect();
        let roles = (scenario.moving_obstacles.iter())
            .map(|m| match MoverPath::of(m).never_moves() {
                true => Role::Parked,
                false => Role::Mover,
            })
            .collect();
        Traffic { movers, roles }
    }

    /// The movers of `scenario` followed by `robots` fleet robots, not placed yet (each is
    /// placed by its first [`Traffic::publish`]).
    pub(crate) fn with_robots(scenario: &Scenario, robots: usize) -> Self {
        let mut traffic = Traffic::new(scenario);
        for _ in 0..robots {
            traffic.movers.push(Truth::Robot(Driven::Absent));
            traffic.roles.push(Role::Robot);
        }
        traffic
    }

    /// Fleet robot entry `i` drives `route` from `t` at `profile`: what its run decided
    /// for the step (and the arc it said it stops before, and where it is due on a
    /// schedule), its footprint's `reach` and its speed `limits`.
    pub(crate) fn publish(
        &mut self,
        i: usize,
        (route, t): (&Arc<Route>, f64),
        motion: (BrakingProfile, Option<f64>, Option<Due>),
        (reach, limits): (f64, SpeedLimits),
    ) {
        self.movers[i] = Truth::Robot(Driven::driving((route, t), motion, (reach, limits)));
    }

    /// What fleet robot entry `i` shares of its motion at `t`, while it drives.
    pub(super) fn intent_at(&self, i: usize, t: f64) -> Option<RouteIntent> {
        match &self.movers[i] {
            Truth::Robot(d) => d.intent_at(t),
            _ => None,
        }
    }

    /// Fleet robot entry `i` stands at `pose` for good: its run is over.
    pub(crate) fn park(&mut self, i: usize, pose: Pose2) {
        self.movers[i] = Truth::Robot(Driven::Standing(pose));
    }

    /// Whether entry `i` is a fleet robot.
    pub(crate) fn is_robot(&self, i: usize) -> bool {
        matches!(self.movers[i], Truth::Robot(_))
    }

    /// Mover `i`'s pose and speed at `t`, within the step under way (`None` where it is
    /// absent: before it appears, or once it is gone).
    pub(super) fn pose_at(&self, i: usize, spec: &MovingObstacle, t: f64) -> Option<(Pose2, f64)> {
        match &self.movers[i] {
            Truth::Replayed => mover_pose(spec, t).map(|p| (p, spec.speed)),
            Truth::Driver(d) => {
                if t < d.appears {
                    return None;
                }
                let (s, v) = d.at(t);
                (s < d.path.length()).then(|| (d.path.pose_at(s), v))
            }
            Truth::Walker(w) => {
                if t < w.appears || w.gone {
                    return None;
                }
                let (p, vel, heading) = w.at(t);
                Some((Pose2::new(p.x, p.y, heading), vel.norm()))
            }
            Truth::Robot(d) => d.pose_at(t),
        }
    }

    /// The fastest mover `i` goes within the step from `t` of length `dt`: what bounds
    /// how fast it can close a gap.
    pub(super) fn speed_bound(&self, i: usize, spec: &MovingObstacle, t: f64, dt: f64) -> f64 {
        match &self.movers[i] {
            Truth::Replayed => spec.speed,
            Truth::Driver(d) => d.at(t.max(d.t)).1.max(d.at(t.max(d.t) + dt).1),
            Truth::Walker(w) => {
                let t = t.max(w.t);
                w.at(t).1.norm().max(w.at(t + dt).1.norm())
            }
            // its corners, on a curved route, outrun its reference point
            Truth::Robot(d) => d.speed_bound(),
        }
    }

    /// Each reactive mover present at `t` chooses its acceleration for the step from
    /// where every road user is at `t`: the `robots` (as road users), the other movers
    /// (their `shapes`), and, for a pedestrian, the static obstacles of `world`.
    pub(super) fn choose(
        &mut self,
        t: f64,
        (specs, shapes): (&[MovingObstacle], &[Footprint]),
        robots: &[RoadUser],
        world: &World,
        dt: f64,
    ) {
        let reacts = |m: &Truth| matches!(m, Truth::Driver(_) | Truth::Walker(_));
        if !self.movers.iter().any(reacts) {
            return;
        }
        let users: Vec<Option<RoadUser>> = (0..self.movers.len())
            .map(|i| {
                if self.is_robot(i) {
                    return None; // among `robots`
                }
                let (pose, speed) = self.pose_at(i, &specs[i], t)?;
                Some(RoadUser {
                    pose,
                    footprint: shapes[i],
                    velocity: pose.heading() * speed,
                    role: self.roles[i],
                    max_decel: self.movers[i].max_decel(),
                })
            })
            .collect();
        for (i, truth) in self.movers.iter_mut().enumerate() {
            if users[i].is_none() {
                continue;
            }
            let others: Vec<RoadUser> = users
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .filter_map(|(_, u)| *u)
                .chain(robots.iter().copied())
                .collect();
            match truth {
                Truth::Replayed | Truth::Robot(_) => {}
                Truth::Driver(d) => d.choose(t, &shapes[i], &others, dt),
                Truth::Walker(w) => w.choose(t, &specs[i], &shapes[i], &others, world, dt),
            }
        }
    }

    /// Every reactive mover driven on to `t` at the acceleration it holds (its state is
    /// then at `t`); a pedestrian past its recording's end and at its last point leaves.
    pub(crate) fn advance(&mut self, t: f64, specs: &[MovingObstacle]) {
        for (truth, spec) in self.movers.iter_mut().zip(specs) {
            match truth {
                Truth::Replayed => {}
                Truth::Driver(d) if d.t < t => {
                    (d.s, d.v) = d.at(t);
                    d.t = t;
                }
                Truth::Walker(w) if w.t < t && !w.gone => {
                    (w.p, w.vel, w.heading) = w.at(t);
                    w.t = t;
                    let end = w.path.pose_at(w.path.length());
                    let ended = spec.trajectory.as_ref().and_then(|p| p.last()).map(|p| p.t);
                    w.gone = ended.is_some_and(|last| t >= last)
                        && (w.p - end.position()).norm() <= w.size;
                }
                _ => {}
            }
        }
    }
}

impl Truth {
    /// The hardest it may brake, as a driver's stop check assumes: a replayed mover's
    /// bound is not known, so it may stand at once.
    fn max_decel(&self) -> f64 {
        match self {
            Truth::Replayed => f64::INFINITY,
            Truth::Driver(d) => d.params.max_decel,
            Truth::Walker(w) => w.params.max_accel,
            Truth::Robot(d) => d.max_decel(),
        }
    }

    fn of(m: &MovingObstacle, tunables: &TrafficTunables, robot: &Robot) -> Self {
        let path = MoverPath::of(m);
        match m.behaviour {
            Behaviour::Replay => Truth::Replayed,
            Behaviour::Idm => Truth::Driver(Driver {
                appears: m.t0,
                v: path.desired_speed(m.t0),
                path,
                params: tunables.idm(m, robot),
                t: m.t0,
                s: 0.0,
                a: 0.0,
            }),
            Behaviour::SocialForce => {
                let (params, lookahead) = tunables.social_force(m);
                let start = mover_pose(m, m.t0).unwrap_or(Pose2::new(m.x, m.y, m.theta));
                let speed = path.desired_speed(m.t0);
                let shape = m.footprint(robot);
                Truth::Walker(Walker {
                    appears: m.t0,
                    size: shape.length.max(shape.width),
                    turns_above: TURNS_ABOVE * m.speed,
                    facing: start.theta,
                    path,
                    params,
                    lookahead,
                    t: m.t0,
                    p: start.position(),
                    vel: start.heading() * speed,
                    heading: start.theta,
                    a: Vector2::zeros(),
                    gone: false,
                })
            }
        }
    }
}

impl Walker {
    /// The social force acceleration at `t` among `others` and the obstacles of `world`,
    /// towards where its recording (or line) is `lookahead` seconds on; held over the
    /// step of `dt` so that its speed stays within the model's cap.
    fn choose(
        &mut self,
        t: f64,
        spec: &MovingObstacle,
        footprint: &Footprint,
        others: &[RoadUser],
        world: &World,
        dt: f64,
    ) {
        let (p, vel, heading) = self.at(t);
        (self.p, self.vel, self.heading, self.t) = (p, vel, heading, t);
        let target = self
            .path
            .pose_at(self.path.replayed_arc(t + self.lookahead, spec.t0));
        let mut desired = (target.position() - p) / self.lookahead;
        if desired.norm() > spec.speed {
            desired *= spec.speed / desired.norm();
        }
        let me = Pose2::new(p.x, p.y, heading);
        let (iso, cuboid) = (footprint.isometry(&me), footprint.cuboid());
        let prm = &self.params;
        // each influence as an `Other` at the offset the model reads: as long as the gap
        // between the bodies (road users here have sizes; the paper's are points), in the
        // direction from the other's centre, so that one met head-on turns the pedestrian
        // aside rather than only holding it back (the nearest points of two facing sides
        // are straight across)
        let felt = |mine: Point2<f64>, theirs: Point2<f64>, centre: Point2<f64>, velocity| {
            let away = p - centre;
            let gap = (mine - theirs).norm();
            let away = if away.norm() > 0.0 {
                away / away.norm()
            } else {
                away
            };
            Other {
                position: p - away * gap,
                velocity,
            }
        };
        let mut near = Vec::new();
        for o in others {
            let cutoff = FELT_WITHIN * prm.range + o.velocity.norm() * prm.step_time;
            let oiso = o.footprint.isometry(&o.pose);
            let ocub = o.footprint.cuboid();
            if let Ok(cp) = parry2d_f64::query::closest_points(&iso, &cuboid, &oiso, &ocub, cutoff)
            {
                match cp {
                    parry2d_f64::query::ClosestPoints::WithinMargin(mine, theirs) => {
                        let centre = oiso.translation.vector.into();
                        near.push(felt(mine, theirs, centre, o.velocity));
                    }
                    parry2d_f64::query::ClosestPoints::Intersecting => {
                        let centre = oiso.translation.vector.into();
                        near.push(felt(p, p, centre, o.velocity));
                    }
                    parry2d_f64::query::ClosestPoints::Disjoint => {}
                }
            }
        }
        let walls: Vec<Point2<f64>> = world
            .obstacles()
            .nearest_points_within(&iso, &cuboid, FELT_WITHIN * prm.obstacle_range)
            .into_iter()
            .map(|(theirs, mine)| p - (mine - theirs))
            .collect();
        let a = prm.acceleration((p, vel), desired, &near, &walls);
        // the velocity the step ends at, capped, and the constant acceleration that gets
        // there, within the bound
        let next = prm.next_velocity(vel, a, dt, spec.speed.max(f64::MIN_POSITIVE));
        let mut held = (next - vel) / dt;
        if held.norm() > prm.max_accel {
            held *= prm.max_accel / held.norm();
        }
        // its body turns towards where the step ends walking (not for the small
        // velocities of standing and sidestepping)
        let turns_above = self.turns_above;
        let faces = |a: Vector2<f64>| {
            let end = vel + a * dt;
            if end.norm() > turns_above {
                end.y.atan2(end.x)
            } else {
                heading
            }
        };
        self.facing = faces(held);
        // a pedestrian does not walk, or turn its body, into a body it sees: where it
        // could not stop after this step before touching a road user (each going on at
        // its velocity, or standing), it brakes, its body held where it faces; where
        // braking straight does not stop it short either, it swerves at its bound (to
        // the right first, braking half, then across its way), if that keeps it clear
        let clear = |a: Vector2<f64>, facing: f64| {
            stops_clear(
                (p, vel, a),
                (heading, facing),
                dt,
                (prm.max_accel, turns_above),
                footprint,
                others,
            )
        };
        if !clear(held, self.facing) {
            let speed = vel.norm();
            let back = if speed > 0.0 {
                -vel / speed
            } else {
                Vector2::zeros()
            };
            let brake = back * prm.max_accel.min(speed / dt);
            // the pedestrian's right, as it walks
            let right = Vector2::new(-back.y, back.x);
            let swerves = [
                (back + right) * (prm.max_accel / std::f64::consts::SQRT_2),
                (back - right) * (prm.max_accel / std::f64::consts::SQRT_2),
                right * prm.max_accel,
                -right * prm.max_accel,
            ];
            let off_walls = |a: Vector2<f64>| {
                let q = p + vel * dt + a * (0.5 * dt * dt);
                let pose = Pose2::new(q.x, q.y, turned(heading, faces(a), TURN_RATE * dt));
                let (iso, cuboid) = (footprint.isometry(&pose), footprint.cuboid());
                world.obstacles().distance(&iso, &cuboid) > 0.0
            };
            let swerve = (!clear(brake, heading) && speed > 0.0)
                .then(|| (swerves.into_iter()).find(|&a| off_walls(a) && clear(a, faces(a))))
                .flatten();
            (held, self.facing) = match swerve {
                Some(a) => (a, faces(a)),
                None => (brake, heading),
            };
        }
        self.a = held;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::rect_distance;

    /// An open 60 x 20 world with `movers` (JSON), the robot's default size.
    fn scenario(movers: &str) -> Scenario {
        Scenario::from_json(&format!(
            r#"{{
            "world": {{"xmin": 0, "ymin": 0, "xmax": 60, "ymax": 20}},
            "robot": {{"length": 0.5, "width": 0.25, "wheelbase": 0.35, "rear_overhang": 0.075,
                      "max_steer": 0.5, "speed": 1.0, "max_speed": 2.0, "max_accel": 1.0,
                      "max_decel": 2.0}},
            "start": {{"x": 2, "y": 10, "theta": 0}}, "goal": {{"x": 58, "y": 10, "theta": 0}},
            "moving_obstacles": [{movers}]
        }}"#
        ))
        .unwrap()
    }

    /// The movers stepped for `seconds` around a robot standing at `robot`: the least
    /// distance from each mover to the robot, and the movers' last poses and speeds;
    /// every acceleration held within the mover's bound.
    fn around_a_standing_robot(
        s: &Scenario,
        robot: Pose2,
        seconds: f64,
    ) -> (Vec<f64>, Vec<Option<(Pose2, f64)>>) {
        let world = World::new(s).unwrap();
        let shapes: Vec<Footprint> = s
            .moving_obstacles
            .iter()
            .map(|m| m.footprint(&s.robot))
            .collect();
        let me = RoadUser {
            pose: robot,
            footprint: s.robot.footprint(),
            velocity: Vector2::zeros(),
            role: Role::Robot,
            max_decel: s.robot.max_decel,
        };
        let (mut traffic, dt) = (Traffic::new(s), s.sim.dt);
        let mut least = vec![f64::INFINITY; shapes.len()];
        let steps = (seconds / dt).round() as usize;
        for k in 0..steps {
            let t = k as f64 * dt;
            traffic.choose(t, (&s.moving_obstacles, &shapes), &[me], &world, dt);
            // the movers' motion within the step, sampled finely
            for j in 0..10 {
                let tau = t + dt * j as f64 / 10.0;
                for (i, shape) in shapes.iter().enumerate() {
                    if let Some((pose, _)) = traffic.pose_at(i, &s.moving_obstacles[i], tau) {
                        let d = rect_distance(
                            &me.footprint.isometry(&robot),
                            &me.footprint.cuboid(),
                            &shape.isometry(&pose),
                            &shape.cuboid(),
                        );
                        least[i] = least[i].min(d);
                    }
                }
            }
            for m in &traffic.movers {
                let (a, bound) = match m {
                    Truth::Replayed | Truth::Robot(_) => (0.0, 0.0),
                    Truth::Driver(d) => (d.a.abs(), d.params.max_accel.max(d.params.max_decel)),
                    Truth::Walker(w) => (w.a.norm(), w.params.max_accel),
                };
                assert!(a <= bound + 1e-12, "{a} over {bound}");
            }
            traffic.advance(t + dt, &s.moving_obstacles);
        }
        let end = steps as f64 * dt;
        let last = (0..shapes.len())
            .map(|i| traffic.pose_at(i, &s.moving_obstacles[i], end))
            .collect();
        (least, last)
    }

    #[test]
    fn an_idm_driver_stops_behind_a_standing_robot_at_its_standstill_gap() {
        // 2 per second from 10 behind, desired speed 2: it stops with the gap s0 = 0.4
        // of its length (0.2) between its front and the robot's rear, and a replayed one
        // drives through the robot
        let idm = r#"{"x": 0, "y": 10, "theta": 0, "speed": 2, "behaviour": "idm"}"#;
        let robot = Pose2::new(10.075, 10.0, 0.0); // its rear at x = 10
        let (least, last) = around_a_standing_robot(&scenario(idm), robot, 30.0);
        let (pose, speed) = last[0].unwrap();
        assert!(speed < 1e-6, "it stands: {speed}");
        let front = pose.x - 0.075 + 0.5;
        assert!((10.0 - front - 0.2).abs() < 0.02, "gap {}", 10.0 - front);
        assert!(least[0] > 0.15, "{least:?}");
        let replay = idm.replace(r#", "behaviour": "idm""#, "");
        let (least, _) = around_a_standing_robot(&scenario(&replay), robot, 30.0);
        assert_eq!(least[0], 0.0);
    }

    #[test]
    fn an_idm_driver_follows_a_slower_leader_and_keeps_its_desired_speed_alone() {
        // behind a replayed car at 1 per second, a driver wanting 2 settles at 1, near
        // the model's equilibrium gap; the robot far off the lane
        let movers = r#"{"x": 8, "y": 4, "theta": 0, "speed": 1},
                        {"x": 0, "y": 4, "theta": 0, "speed": 2, "behaviour": "idm"}"#;
        let s = scenario(movers);
        let (_, last) = around_a_standing_robot(&s, Pose2::new(30.0, 16.0, 0.0), 40.0);
        let ((lead, _), (me, v)) = (last[0].unwrap(), last[1].unwrap());
        assert!((v - 1.0).abs() < 0.02, "{v}");
        let params = s.sim.traffic.idm(&s.moving_obstacles[1], &s.robot);
        let expected = params.equilibrium_gap(1.0, 2.0).unwrap();
        let gap = (lead.x - 0.075) - (me.x - 0.075 + 0.5);
        assert!(
            (gap - expected).abs() < 0.05 * expected,
            "{gap} vs {expected}"
        );
        // alone on its line, at its desired speed
        let alone = scenario(r#"{"x": 0, "y": 4, "theta": 0, "speed": 2, "behaviour": "idm"}"#);
        let (_, last) = around_a_standing_robot(&alone, Pose2::new(30.0, 16.0, 0.0), 10.0);
        assert!((last[0].unwrap().1 - 2.0).abs() < 1e-9);
    }

    /// A 0.5 m square social-force pedestrian recorded walking straight from `from` at
    /// t = 0 to `to` at `t` (JSON).
    fn square_walker(from: (f64, f64), to: (f64, f64), t: f64) -> String {
        format!(
            r#"{{"behaviour": "social_force", "length": 0.5, "width": 0.5,
            "rear_overhang": 0.25, "trajectory": [
            {{"t": 0, "x": {}, "y": {}, "theta": 0}}, {{"t": {t}, "x": {}, "y": {}, "theta": 0}}]}}"#,
            from.0, from.1, to.0, to.1
        )
    }

    #[test]
    fn a_social_force_pedestrian_walks_around_a_standing_robot_within_its_bound() {
        // recorded straight through where the robot stands; it steps aside and goes on
        let s = scenario(&square_walker((4.0, 10.05), (17.0, 10.05), 10.0));
        let robot = Pose2::new(10.0, 10.0, 0.0);
        let (least, last) = around_a_standing_robot(&s, robot, 14.0);
        assert!(least[0] > 0.0, "{least:?}");
        // it got past (or left at the recording's end)
        assert!(last[0].is_none_or(|(p, _)| p.x > 12.0), "{last:?}");
    }

    #[test]
    fn a_pedestrian_too_near_to_stop_short_of_a_standing_robot_swerves_round_it() {
        // recorded at 2.5 m/s along the robot's side, overlapping it by 2.5 cm, 1.3 m off
        // it: braking at 1.5 m/s² needs 2.1 m, so braking straight touches the robot's
        // corner; swerving aside (to the left: the right is into the robot) does not
        let s = scenario(&square_walker((8.3, 10.35), (18.3, 10.35), 4.0));
        let robot = Pose2::new(9.95, 10.0, 0.0);
        let (least, _) = around_a_standing_robot(&s, robot, 3.0);
        assert!(least[0] > 0.0, "{least:?}");
    }
}
