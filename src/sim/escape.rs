//! Active avoidance (docs/method.md §4.4): standing still is no refuge from a mover that
//! comes at the robot. Every step the command is kept only where, after one step of it,
//! the robot keeps a way out: braking to rest and standing touches nothing, or driving on
//! towards cruise speed touches nothing. Where neither holds, the robot takes the first
//! escape among simple motions, each checked against every sensed mover (predicted at
//! constant velocity) over a horizon, standing included, and against the static world:
//! its route or a copy shifted to either side and back (on a gentle ramp or on arcs at
//! the steering limit), driven on at a speed, stopped and driven on later, raced on and
//! stood short of what is ahead, pulled over beside the lane, or turned out of the
//! route's line on an arc. Only when none exists is the encounter `unavoidable`, logged
//! before the contact.

use super::manoeuvre::{shifted, turned_out, Policy, Ramp, Shift, SpeedPlan};
use super::safety::{first_contact, first_contact_while_moving, Hit, SpeedProfile};
use super::stepper::Stepper;
use super::EventKind;
use crate::decision::Mover;
use crate::geometry::Pose2;
use crate::local::is_passable;
use crate::path::Route;
use crate::Result;

/// Lateral offsets of the shifted routes, in robot widths (0.35 to 1.5 for the default
/// 0.25-wide robot), nearest first; each to either side.
const OFFSETS_IN_WIDTHS: [f64; 4] = [1.4, 2.8, 4.0, 6.0];
/// How long a shifted route holds its offset, in robot lengths; the last stands for "as
/// long as the route allows" (back just before the goal).
const HOLDS_IN_LENGTHS: [f64; 3] = [4.0, 12.0, f64::INFINITY];
/// How far a turn-out drives on its arc before it stands, in robot lengths (turned by
/// about 20° to 120° at the default steering limit).
const TURN_OUT_ARCS_IN_LENGTHS: [f64; 4] = [0.8, 1.4, 2.0, 2.8];
/// Over how much of its route a turn-out's way back eases onto it, in robot lengths.
const TURN_OUT_BACK_IN_LENGTHS: [f64; 3] = [4.0, 7.0, 10.0];
/// A turn-out's arc curvature as a fraction of the bound (the way back has the rest).
const TURN_OUT_CURVATURE: f64 = 0.95;
/// Lateral offsets of the sharp shifts (turning out on arcs and back parallel), in robot
/// widths.
const SHARP_OFFSETS_IN_WIDTHS: [f64; 3] = [1.4, 2.8, 4.0];
/// How long a sharp shift holds its offset, in robot lengths.
const SHARP_HOLDS_IN_LENGTHS: [f64; 2] = [0.0, 4.0];
/// The curvatures of a sharp shift's arcs, as fractions of the bound: the sharpest
/// first, then one that leaves room for the route's own bending.
const SHARP_CURVATURES: [f64; 2] = [0.95, 0.75];
/// Waits of the stop-and-go motions (s).
const WAITS: [f64; 3] = [1.0, 2.0, 4.0];
/// The paces of the keep-pace escapes, as factors of a mover's speed along the robot's
/// heading: a little faster opens the gap to a mover behind, a little slower to one
/// ahead.
const PACE_FACTORS: [f64; 2] = [1.1, 0.9];
/// Movers slower than this fraction of cruise speed along the robot's heading are not
/// paced (standing behind them is among the escapes already).
const PACE_MIN_IN_CRUISE: f64 = 0.05;
/// How many robot lengths further back, one at a time, a race-and-stand escape may set
/// its standing point short of what the race would run into.
const RACE_BACK_OFFS: usize = 3;
/// How much later than braking's a contact must come for the robot to drive on towards
/// it rather than brake, where braking is hit while moving and no escape exists (s).
const DELAY_MARGIN: f64 = 1.0;
/// How long after a failed search the next may start (s).
const ESCAPE_RETRY: f64 = 0.25;
/// Speeds below this fraction of cruise speed count as standing (a robot creeping on
/// behind what blocks it is as stuck as one that stands).
const STANDING: f64 = 0.05;
/// How long the robot stands with nothing threatening it before it looks for a way on
/// (s), and how long it waits to look again when there is none.
const STUCK_TIME: f64 = 1.0;
/// The separation a way out keeps from every mover, in robot widths: a way out that
/// grazes a mover is lost to the smallest deviation. An escape is let go only once a
/// way out with twice this separation is kept without it (hysteresis).
const WAY_OUT_GAP_IN_WIDTHS: f64 = 0.1;

/// The escape being driven: its speed policy along the route it put in place.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Escape {
    /// The speed policy.
    pub(super) policy: Policy,
    /// The mover that made it necessary.
    pub(super) obstacle: usize,
    /// The arc where a shifted route is back on the route it left (where it started,
    /// for an escape on the route itself).
    back: f64,
    /// Whether it gets a robot that stood in its way going again (kept until `back`).
    unblocks: bool,
    /// Whether it only puts a contact off (no escape kept clear): kept until the next
    /// search, not re-checked.
    delays: bool,
    /// The shifted lane it drives, if it left its route.
    lane: Option<Lane>,
}

/// A route shifted sideways and back: the route it left, where, and how.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Lane {
    base: Route,
    s0: f64,
    shift: Shift,
}

/// A speed policy on a shifted route, its arcs not yet known.
#[derive(Debug, Clone, Copy, PartialEq)]
enum ShiftPolicy {
    /// Drive on at this speed.
    Go(f64),
    /// Drive at this speed and stand beside the lane, just past the way out.
    PullOver(f64),
}

/// The motions an escape search tries (see [`Stepper::find_escape`]): speed policies on
/// the route and on its shifts, and the speeds at which to turn out and stand.
struct Motions {
    on_route: Vec<Policy>,
    /// Speeds to drive on at along the route, then to stand short of what that drive
    /// would run into.
    race: Vec<f64>,
    on_shift: Vec<ShiftPolicy>,
    turn_out: Vec<f64>,
}

impl Stepper<'_> {
    /// How far ahead the ways out are checked (s): long enough for the robot to cross
    /// the sensed disc three times at cruise speed, so that a pursuer has passed.
    pub(super) fn escape_horizon(&self) -> f64 {
        let cruise = self.limits.cruise.max(1e-3);
        (3.0 * self.scenario.robot.sensor_range / cruise).clamp(6.0, 30.0)
    }

    /// The acceleration to apply: `a` where it keeps a way out; else that of the escape
    /// being driven, while it stays clear; else that of a new escape (which may change
    /// `route`); else `a`, with the encounter flagged `unavoidable`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn actively_safe(
        &mut self,
        a: f64,
        t: f64,
        route: &mut Route,
        s: f64,
        pose: &Pose2,
        v: f64,
        movers: &[Option<Mover>],
    ) -> Result<f64> {
        let sensed = self.sensed(t, pose, movers);
        let dt = self.scenario.sim.dt;
        if self
            .lane
            .as_ref()
            .is_some_and(|l| s >= l.s0 + l.shift.length())
        {
            self.lane = None; // back on the route it left
        }
        if v > STANDING * self.limits.cruise {
            self.standing_since = None;
        } else if self.standing_since.is_none() {
            self.standing_since = Some(t);
        }
        let gap = WAY_OUT_GAP_IN_WIDTHS * self.footprint.width;
        let release_gap = if self.escape.is_some() {
            2.0 * gap
        } else {
            gap
        };
        let threat = self.no_way_out(a, route, s, v, &sensed, release_gap);
        if let Some(e) = self.escape.take() {
            let plan = e.policy.plan(s, v, t, &self.limits);
            // kept while a threat lasts, or until the robot that it got going is past
            // what blocked it (or stands again, where it pulled over short of it: what
            // gets it past is looked for again); and only while it keeps clear
            let stood_again = self
                .standing_since
                .is_some_and(|since| t - since >= STUCK_TIME);
            let needed = threat.is_some() || (e.unblocks && s < e.back && !stood_again);
            let kept = if e.delays {
                t < self.escape_retry
            } else {
                self.takes(route, s, v, &plan, &sensed)
            };
            if needed && kept {
                self.escape = Some(e);
                return Ok(plan.first_step(dt));
            }
            if threat.is_none() {
                self.event(
                    t,
                    Some(e.obstacle),
                    EventKind::Resume,
                    None,
                    "a way out is kept without the escape: the decision algorithm drives again"
                        .into(),
                );
            }
        }
        let Some(threat) = threat else {
            self.withdraw_unavoidable(t, "a way out exists again");
            return self.unblock(a, t, route, s, v, &sensed);
        };
        if t < self.escape_retry {
            return Ok(a);
        }
        self.cancel.check()?;
        let policies = self.threat_policies(t, v, route.pose_at(s).theta, &sensed);
        match self.find_escape(t, route, s, v, &sensed, threat.obstacle, policies) {
            Some((escape, plan, candidate, what)) => {
                if let Some(r) = candidate {
                    *route = r;
                    self.lane = escape.lane.clone();
                }
                self.withdraw_unavoidable(t, "an escape exists");
                self.event(t, Some(escape.obstacle), EventKind::Escape, None, what);
                self.escape = Some(escape);
                Ok(plan.first_step(dt))
            }
            None => {
                self.escape = None;
                self.escape_retry = t + ESCAPE_RETRY;
                if self.result.unavoidable.is_none() {
                    let why = format!(
                        "obstacle {} would touch the robot in {:.2} s, and no escape (its route \
                         or one shifted by up to {:.2} to either side, at any speed from \
                         standing to {}, or turning out and standing) keeps clear of every \
                         sensed mover",
                        threat.obstacle,
                        threat.t,
                        OFFSETS_IN_WIDTHS[OFFSETS_IN_WIDTHS.len() - 1] * self.footprint.width,
                        self.limits.max_speed
                    );
                    self.event(
                        t,
                        Some(threat.obstacle),
                        EventKind::Unavoidable,
                        None,
                        why.clone(),
                    );
                    self.result.unavoidable = Some(why);
                }
                // only on predictions that hold by assumption: a recorded mover's is an
                // estimate, and does not outrank the brake
                if threat.moving && self.predicted_exactly(&sensed) {
                    if let Some((escape, plan, what)) =
                        self.delaying(t, route, s, v, &sensed, &threat)
                    {
                        self.event(t, Some(escape.obstacle), EventKind::Escape, None, what);
                        self.escape = Some(escape);
                        return Ok(plan.first_step(dt));
                    }
                }
                Ok(a)
            }
        }
    }

    /// Whether every sensed mover is predicted exactly: one at constant velocity (the
    /// paper's Assumption 5), not a recorded one whose velocity is an estimate.
    fn predicted_exactly(&self, sensed: &[(usize, Mover)]) -> bool {
        let movers = &self.scenario.moving_obstacles;
        sensed.iter().all(|(i, _)| movers[*i].trajectory.is_none())
    }

    /// With no escape, where braking would be hit while the robot still moves (every
    /// sensed mover predicted exactly): the speed on its route that puts the first
    /// contact off longest, if by [`DELAY_MARGIN`] more than braking does. It buys time
    /// in which an escape may open again (a mover ahead that closed the escape from a
    /// pursuer is met only after the pursuer has turned away); the encounter stays
    /// flagged `unavoidable`.
    fn delaying(
        &self,
        t: f64,
        route: &Route,
        s: f64,
        v: f64,
        sensed: &[(usize, Mover)],
        threat: &Hit,
    ) -> Option<(Escape, SpeedPlan, String)> {
        let l = self.limits;
        let gap = WAY_OUT_GAP_IN_WIDTHS * self.footprint.width;
        let horizon = self.escape_horizon();
        let latest = [v, l.cruise, l.max_speed]
            .into_iter()
            .map(|speed| {
                let policy = Policy::Go { speed };
                let plan = policy.plan(s, v, t, &l);
                let hit = first_contact(route, &plan, &self.footprint, sensed, horizon, true, gap);
                (hit.map_or(f64::INFINITY, |h| h.t), policy, plan)
            })
            .max_by(|a, b| a.0.total_cmp(&b.0))?;
        let (first, policy, plan) = latest;
        (first > threat.t + DELAY_MARGIN).then(|| {
            let escape = Escape {
                policy,
                obstacle: threat.obstacle,
                back: s,
                unblocks: false,
                delays: true,
                lane: None,
            };
            let what = format!(
                "no escape, and braking is hit while moving in {:.2} s: {}, a contact put off \
                 to {:.2} s",
                threat.t,
                describe(&policy, None),
                first
            );
            (escape, plan, what)
        })
    }

    /// Takes back an `unavoidable` flag once the robot has a way out or an escape again:
    /// the flag says what holds when the contact comes, the events what held before.
    fn withdraw_unavoidable(&mut self, t: f64, why: &str) {
        if self.result.unavoidable.take().is_some() {
            self.event(
                t,
                None,
                EventKind::Resume,
                None,
                format!("{why}: the encounter is no longer unavoidable"),
            );
        }
    }

    /// `a`, unless the robot has stood for [`STUCK_TIME`] with no threat and `a` would
    /// not get it going (it brakes, or it would drive into a mover that stands, which
    /// the safety brake does not allow): then the first motion that drives on clear of
    /// every sensed mover, on its route or around what blocks it (no deadlock behind a
    /// stopped car).
    fn unblock(
        &mut self,
        a: f64,
        t: f64,
        route: &mut Route,
        s: f64,
        v: f64,
        sensed: &[(usize, Mover)],
    ) -> Result<f64> {
        if t < self.escape_retry || sensed.is_empty() {
            return Ok(a);
        }
        let held_back = || {
            self.driving_on_hits(route, s, v, sensed)
                .is_some_and(|(hit, _)| {
                    hit.moving
                        && sensed
                            .iter()
                            .any(|(i, m)| *i == hit.obstacle && self.stands(m))
                })
        };
        if a > 0.0 && !held_back() {
            return Ok(a);
        }
        let stuck = self
            .standing_since
            .is_some_and(|since| t - since >= STUCK_TIME);
        let pose = route.pose_at(s);
        let blocker = if stuck {
            sensed
                .iter()
                .min_by(|(_, m), (_, n)| {
                    let d = |x: &Mover| (x.pose.position() - pose.position()).norm();
                    d(m).total_cmp(&d(n))
                })
                .map(|(i, _)| *i)
        } else {
            self.blocked_by(route, s, v, sensed)
        };
        let Some(blocker) = blocker else {
            return Ok(a);
        };
        self.cancel.check()?;
        let policies = self.unblock_policies();
        let mut found = self.find_escape(t, route, s, v, sensed, blocker, policies);
        if found.is_none() {
            // no way past nearby: another way round, if the world has one
            if let Some(a) = self.drive_replanned(a, t, (route, s), v, blocker, stuck, sensed)? {
                return Ok(a);
            }
        }
        if found.is_none() {
            if let Some(stop_at) = self.short_of(route, s, v, sensed) {
                // no way past yet: closer, with room left to steer around it from there
                let policy = Policy::PullOver {
                    stop_at,
                    speed: self.limits.cruise,
                };
                let motions = Motions {
                    on_route: vec![policy],
                    race: Vec::new(),
                    on_shift: Vec::new(),
                    turn_out: Vec::new(),
                };
                found = self
                    .find_escape(t, route, s, v, sensed, blocker, motions)
                    .map(|(mut e, plan, r, what)| {
                        e.back = stop_at;
                        (e, plan, r, what)
                    });
            }
        }
        let Some((mut escape, plan, candidate, what)) = found else {
            self.escape_retry = t + if stuck { STUCK_TIME } else { ESCAPE_RETRY };
            return Ok(a);
        };
        let on_route = candidate.is_none();
        if let Some(r) = candidate {
            *route = r;
            self.lane = escape.lane.clone();
        }
        escape.unblocks = true;
        if on_route && escape.back <= s {
            // driving on along the route: for as far as the sensor reaches
            escape.back = s + self.scenario.robot.sensor_range;
        }
        let why = match self.standing_since {
            Some(since) => format!("stood {:.1} s", t - since),
            None => "slowing down behind it".into(),
        };
        self.event(
            t,
            Some(blocker),
            EventKind::Escape,
            None,
            format!("{why}: {what}"),
        );
        // standing is counted again from here: an escape that leaves the robot standing
        // (pulled over short of what blocks it) is let go after a while
        self.standing_since = None;
        self.escape = Some(escape);
        Ok(plan.first_step(self.scenario.sim.dt))
    }

    /// Where a new global path around the standing `blocker` is found (see
    /// [`Stepper::replanned`]): `route` becomes it, the path detours rejoin from then on,
    /// and the acceleration to drive it at cruise speed where that keeps clear (else `a`:
    /// the robot stands on the new route until it does). `None` without a new path.
    #[allow(clippy::too_many_arguments)]
    fn drive_replanned(
        &mut self,
        a: f64,
        t: f64,
        (route, s): (&mut Route, f64),
        v: f64,
        blocker: usize,
        stuck: bool,
        sensed: &[(usize, Mover)],
    ) -> Result<Option<f64>> {
        let pose = route.pose_at(s);
        let Some(replanned) = self.replanned(t, (route, s), &pose, blocker, stuck, sensed)? else {
            return Ok(None);
        };
        *route = replanned;
        self.lane = None;
        self.detour_for = None;
        self.new_global = Some(route.clone());
        let policy = Policy::Go {
            speed: self.limits.cruise,
        };
        let plan = policy.plan(s, v, t, &self.limits);
        if !self.takes(route, s, v, &plan, sensed) {
            self.escape_retry = t + ESCAPE_RETRY;
            return Ok(Some(a));
        }
        self.escape = Some(Escape {
            policy,
            obstacle: blocker,
            back: s + self.scenario.robot.sensor_range,
            unblocks: true,
            delays: false,
            lane: None,
        });
        Ok(Some(plan.first_step(self.scenario.sim.dt)))
    }

    /// The first contact driving on from arc `s` at speed `v` towards cruise speed along
    /// `route` would have with a sensed mover while moving, within the horizon.
    fn driving_on_hits(
        &self,
        route: &Route,
        s: f64,
        v: f64,
        sensed: &[(usize, Mover)],
    ) -> Option<(Hit, SpeedPlan)> {
        let mut on = SpeedPlan::new(s, v, self.limits.max_speed);
        on.reach(self.limits.cruise, &self.limits);
        let gap = WAY_OUT_GAP_IN_WIDTHS * self.footprint.width;
        let horizon = self.escape_horizon();
        first_contact(route, &on, &self.footprint, sensed, horizon, false, gap).map(|h| (h, on))
    }

    /// Where to stop when driving on would run into something standing in the way: far
    /// enough short of it to shift around it from there (two transitions of the
    /// smallest shift); `None` when nothing stands in the way, or when that is behind.
    fn short_of(&self, route: &Route, s: f64, v: f64, sensed: &[(usize, Mover)]) -> Option<f64> {
        let (hit, on) = self.driving_on_hits(route, s, v, sensed)?;
        let (_, m) = sensed.iter().find(|(i, _)| *i == hit.obstacle)?;
        let smallest = Shift::new(
            OFFSETS_IN_WIDTHS[0] * self.footprint.width,
            0.0,
            self.max_curvature,
        );
        let stop_at = on.at(hit.t).0 - 2.0 * smallest.transition;
        (m.speed <= 0.0 && stop_at > s + self.footprint.length).then_some(stop_at)
    }

    /// The obstacle standing or creeping in the robot's way (see
    /// [`crate::local::is_passable`]) that driving on towards cruise speed would run
    /// into, if any: the robot slowing down behind it looks for a way past before it
    /// stands too close to steer around it.
    fn blocked_by(
        &self,
        route: &Route,
        s: f64,
        v: f64,
        sensed: &[(usize, Mover)],
    ) -> Option<usize> {
        let robot = Mover::new(route.pose_at(s), v, self.footprint);
        let (hit, _) = self.driving_on_hits(route, s, v, sensed)?;
        let (_, m) = sensed.iter().find(|(i, _)| *i == hit.obstacle)?;
        is_passable(&robot, m, &self.limits).then_some(hit.obstacle)
    }

    /// Whether the robot, driving `route` from arc `s` at speed `v` towards cruise speed,
    /// keeps a way out (see [`Stepper::actively_safe`]): what a new route must not take
    /// away where the present one has it.
    pub(super) fn keeps_way_out(
        &self,
        route: &Route,
        s: f64,
        v: f64,
        sensed: &[(usize, Mover)],
    ) -> bool {
        let l = &self.limits;
        let a = ((l.cruise - v) / self.scenario.sim.dt).clamp(-l.max_decel, l.max_accel);
        self.way_out_after(a, route, s, v, sensed)
    }

    /// Whether, after one step at `a` from arc `s` at speed `v`, the robot keeps a way
    /// out on `route` (braking to rest and standing, or driving on towards cruise speed,
    /// clear of every sensed mover within the horizon).
    pub(super) fn way_out_after(
        &self,
        a: f64,
        route: &Route,
        s: f64,
        v: f64,
        sensed: &[(usize, Mover)],
    ) -> bool {
        let gap = WAY_OUT_GAP_IN_WIDTHS * self.footprint.width;
        self.no_way_out(a, route, s, v, sensed, gap).is_none()
    }

    /// Whether an escape from `threat` exists on `route` (see [`Stepper::find_escape`]).
    pub(super) fn has_escape(
        &self,
        t: f64,
        route: &Route,
        s: f64,
        v: f64,
        sensed: &[(usize, Mover)],
        threat: usize,
    ) -> bool {
        let policies = self.threat_policies(t, v, route.pose_at(s).theta, sensed);
        self.find_escape(t, route, s, v, sensed, threat, policies)
            .is_some()
    }

    /// `None` when, after one step at `a`, braking to rest and standing or driving on
    /// towards cruise speed keeps `gap` from every sensed mover within the horizon; else
    /// the first contact of braking to rest (the way out the robot would otherwise take).
    fn no_way_out(
        &self,
        a: f64,
        route: &Route,
        s: f64,
        v: f64,
        sensed: &[(usize, Mover)],
        gap: f64,
    ) -> Option<Hit> {
        if sensed.is_empty() {
            return None;
        }
        let horizon = self.escape_horizon();
        let fp = &self.footprint;
        let brake = self.profile(s, v, a);
        let stop = first_contact(route, &brake, fp, sensed, horizon, true, gap)?;
        let mut on = SpeedPlan::new(s, v, self.limits.max_speed);
        on.phase(self.scenario.sim.dt, a);
        on.reach(self.limits.cruise, &self.limits);
        first_contact(route, &on, fp, sensed, horizon, true, gap).map(|_| stop)
    }

    /// Whether the robot may take `plan` from arc `s` at speed `v`: it keeps clear (see
    /// [`Stepper::clear`]); and where a sensed mover is a recorded one, whose velocity is
    /// an estimate (not the paper's Assumption 5), passive safety also holds after its
    /// first step (braking to rest from there touches no mover while moving) unless
    /// braking now already cannot keep it. A prediction that may be wrong does not
    /// outrank the brake; one that holds by assumption does (it touches nothing at all).
    fn takes(
        &self,
        route: &Route,
        s: f64,
        v: f64,
        plan: &SpeedPlan,
        sensed: &[(usize, Mover)],
    ) -> bool {
        let fp = &self.footprint;
        let first = self.profile(s, v, plan.first_step(self.scenario.sim.dt));
        let passive = self.predicted_exactly(sensed)
            || first_contact_while_moving(route, &first, fp, sensed).is_none()
            || first_contact_while_moving(
                route,
                &self.profile(s, v, -self.limits.max_decel),
                fp,
                sensed,
            )
            .is_some();
        passive && self.clear(route, plan, sensed)
    }

    /// Where the decision algorithm asks for a detour: the speed, cruise speed or else
    /// `max_speed`, at which driving on along the route keeps the decision's safety
    /// margin from every sensed mover, standing included, within the horizon; `None`
    /// when neither does. Decided together, the least change of course that keeps clear
    /// of them all comes first: a meeting the paper's rule calls head-on may be passed
    /// on the route (a mover on a lane beside it), and a detour leaves the route the
    /// robot's way out was kept on. Only on predictions that hold by assumption: with a
    /// recorded mover in view, whose velocity is an estimate, the paper's rules decide.
    pub(super) fn route_suffices(
        &self,
        t: f64,
        (route, s): (&Route, f64),
        v: f64,
        sensed: &[(usize, Mover)],
    ) -> Option<f64> {
        if !self.predicted_exactly(sensed) {
            return None;
        }
        let margin = self.params.safety_margin;
        let horizon = self.escape_horizon();
        [self.limits.cruise, self.limits.max_speed]
            .into_iter()
            .find(|&speed| {
                let plan = Policy::Go { speed }.plan(s, v, t, &self.limits);
                first_contact(route, &plan, &self.footprint, sensed, horizon, true, margin)
                    .is_none()
            })
    }

    /// Whether `plan` along `route` keeps clear of every sensed mover within the horizon,
    /// standing included. Such a plan supersedes the passive-safety brake: it touches
    /// nothing at all, where braking might be hit.
    fn clear(&self, route: &Route, plan: &SpeedPlan, sensed: &[(usize, Mover)]) -> bool {
        let gap = WAY_OUT_GAP_IN_WIDTHS * self.footprint.width;
        let horizon = self.escape_horizon();
        first_contact(route, plan, &self.footprint, sensed, horizon, true, gap).is_none()
    }

    /// The escapes from a threat, in order: on the route, driving on and standing
    /// first (one of the two was a way out a step ago), then faster, slower, standing a
    /// while, and keeping pace with each sensed mover going the robot's way (a little
    /// faster and a little slower than its speed along the robot's heading: what keeps
    /// a gap to one behind and one ahead in a lane); on a shift, driving on, pulling
    /// over beside the lane, slower.
    fn threat_policies(&self, t: f64, v: f64, heading: f64, sensed: &[(usize, Mover)]) -> Motions {
        let l = self.limits;
        let go = |speed: f64| Policy::Go { speed };
        let mut on_route = vec![
            go(l.cruise),
            Policy::StopThenGo {
                resume_at: f64::INFINITY,
                speed: l.cruise,
            },
            go(l.max_speed),
            go(0.5 * l.cruise),
            go(0.25 * l.cruise),
        ];
        on_route.extend(WAITS.iter().map(|w| Policy::StopThenGo {
            resume_at: t + w,
            speed: l.cruise,
        }));
        for (_, m) in sensed {
            let along = m.speed * (m.pose.theta - heading).cos();
            if along > PACE_MIN_IN_CRUISE * l.cruise {
                on_route.extend(
                    PACE_FACTORS
                        .iter()
                        .map(|f| go((f * along).min(l.max_speed))),
                );
            }
        }
        let on_shift = vec![
            ShiftPolicy::Go(l.cruise),
            ShiftPolicy::Go(l.max_speed),
            ShiftPolicy::PullOver(v.max(0.5 * l.cruise)),
            ShiftPolicy::Go(0.5 * l.cruise),
            ShiftPolicy::Go(0.25 * l.cruise),
        ];
        Motions {
            on_route,
            race: vec![l.max_speed, v.max(l.cruise)],
            on_shift,
            turn_out: vec![v.max(0.5 * l.cruise), l.cruise.max(v)],
        }
    }

    /// The motions that get a robot standing in its way going again: driving on at
    /// cruise speed or at half of it, on its route or around what blocks it.
    fn unblock_policies(&self) -> Motions {
        let c = self.limits.cruise;
        Motions {
            on_route: vec![Policy::Go { speed: c }, Policy::Go { speed: 0.5 * c }],
            race: Vec::new(),
            on_shift: vec![ShiftPolicy::Go(c), ShiftPolicy::Go(0.5 * c)],
            turn_out: Vec::new(),
        }
    }

    /// The first escape that keeps clear, in order: the route itself at every policy of
    /// `on_route`, then shifts nearest first, away from `threat` first, at every policy
    /// of `on_shift`, then turn-outs, shortest first, away from `threat` first, standing
    /// where the arc ends after driving at each speed of `turn_out`. With it, its plan
    /// now, the new route if it left its own, and a line for the event log.
    #[allow(clippy::too_many_arguments, clippy::type_complexity)]
    fn find_escape(
        &self,
        t: f64,
        route: &Route,
        s: f64,
        v: f64,
        sensed: &[(usize, Mover)],
        threat: usize,
        motions: Motions,
    ) -> Option<(Escape, SpeedPlan, Option<Route>, String)> {
        let l = self.limits;
        let escape = |policy, back| Escape {
            policy,
            obstacle: threat,
            back,
            unblocks: false,
            delays: false,
            lane: None,
        };
        let try_policy = |route: &Route, policy: Policy| {
            let plan = policy.plan(s, v, t, &l);
            self.takes(route, s, v, &plan, sensed).then_some(plan)
        };
        for &policy in &motions.on_route {
            if let Some(plan) = try_policy(route, policy) {
                return Some((escape(policy, s), plan, None, describe(&policy, None)));
            }
        }
        // on past the threat, then standing short of what the drive would run into (a
        // stopped car come into view ahead of a robot racing past a mover)
        let fp = &self.footprint;
        let gap = WAY_OUT_GAP_IN_WIDTHS * fp.width;
        for &speed in &motions.race {
            let go = Policy::Go { speed }.plan(s, v, t, &l);
            let Some(hit) = first_contact(route, &go, fp, sensed, self.escape_horizon(), true, gap)
            else {
                continue;
            };
            let reached = go.at(hit.t).0;
            for k in 1..=RACE_BACK_OFFS {
                let stop_at = reached - k as f64 * fp.length;
                if stop_at <= s {
                    break;
                }
                let policy = Policy::PullOver { stop_at, speed };
                if let Some(plan) = try_policy(route, policy) {
                    let what = format!(
                        "escape on its route: drives on at {speed:.2} and stands at arc {stop_at:.2}"
                    );
                    return Some((escape(policy, s), plan, None, what));
                }
            }
        }
        if motions.on_shift.is_empty() && motions.turn_out.is_empty() {
            return None;
        }
        let pose = route.pose_at(s);
        let side = sensed
            .iter()
            .find(|(i, _)| *i == threat)
            .map(|(_, m)| pose.heading().perp(&(m.pose.position() - pose.position())))
            .unwrap_or(0.0);
        let spacing = self.route_spacing();
        // shifts: the gentle lanes at the policies of `on_shift`, then the sharp ones
        // standing where turned furthest out or at the full offset, or swerving on
        // without slowing down (past what stands in the way while a mover follows close
        // behind)
        let gentle = if motions.on_shift.is_empty() {
            Vec::new()
        } else {
            self.lanes(route, s, side)
        };
        let gentle = gentle.into_iter().map(|lane| {
            let policies: Vec<Policy> = motions
                .on_shift
                .iter()
                .map(|p| match *p {
                    ShiftPolicy::Go(speed) => Policy::Go { speed },
                    ShiftPolicy::PullOver(speed) => Policy::PullOver {
                        stop_at: s.max(lane.s0 + lane.shift.transition) + self.footprint.length,
                        speed,
                    },
                })
                .collect();
            (lane, policies)
        });
        let sharp = if motions.turn_out.is_empty() {
            Vec::new()
        } else {
            self.sharp_lanes(route, s, side)
        };
        let sharp = sharp.into_iter().map(|lane| {
            let stops = [
                lane.s0 + lane.shift.furthest_out(),
                lane.s0 + lane.shift.transition + self.footprint.length,
            ];
            let standing = stops.into_iter().flat_map(|stop_at| {
                motions
                    .turn_out
                    .iter()
                    .map(move |&speed| Policy::PullOver { stop_at, speed })
            });
            let going = [v.max(l.cruise), l.max_speed].map(|speed| Policy::Go { speed });
            let policies: Vec<Policy> = standing.chain(going).collect();
            (lane, policies)
        });
        for (lane, policies) in gentle.chain(sharp) {
            let Some((candidate, back)) = shifted(
                &lane.base,
                lane.s0,
                &lane.shift,
                spacing,
                self.max_curvature,
            ) else {
                continue;
            };
            // to where it is back on its route, in the new route's own arc length (a shift
            // is longer than the stretch of route it replaces)
            if !self.statically_clear(&candidate, s, back, spacing) {
                continue;
            }
            for policy in policies {
                if let Some(plan) = try_policy(&candidate, policy) {
                    let what = describe(&policy, Some(&lane.shift));
                    let mut e = escape(policy, back);
                    e.lane = Some(lane);
                    return Some((e, plan, Some(candidate), what));
                }
            }
        }
        if motions.turn_out.is_empty() {
            return None;
        }
        let away = if side > 0.0 { -1.0 } else { 1.0 };
        let curvature = TURN_OUT_CURVATURE * self.max_curvature;
        for out in TURN_OUT_ARCS_IN_LENGTHS.map(|k| k * fp.length) {
            for sign in [away, -away] {
                let Some((candidate, stop_at, back)) =
                    TURN_OUT_BACK_IN_LENGTHS.iter().find_map(|k| {
                        let (r, stop_at, back) = turned_out(
                            route,
                            s,
                            sign * curvature,
                            out,
                            k * fp.length,
                            spacing,
                            self.max_curvature,
                        )?;
                        self.statically_clear(&r, s, back, spacing)
                            .then_some((r, stop_at, back))
                    })
                else {
                    continue;
                };
                for &speed in &motions.turn_out {
                    let policy = Policy::PullOver { stop_at, speed };
                    if let Some(plan) = try_policy(&candidate, policy) {
                        let what = format!(
                            "escape turning out to the {} over {out:.2} and standing, then back",
                            if sign > 0.0 { "left" } else { "right" }
                        );
                        return Some((escape(policy, back), plan, Some(candidate), what));
                    }
                }
            }
        }
        None
    }

    /// The shifted lanes to try from arc `s` of `route`: first the lane the robot is in
    /// held longer (it need not leave it to pass what stands beside it), then new shifts
    /// nearest first, away from the side `side` (of the threat: positive left) first,
    /// each held a few robot lengths or as long as the route allows.
    fn lanes(&self, route: &Route, s: f64, side: f64) -> Vec<Lane> {
        let fp = &self.footprint;
        let mut out = Vec::new();
        let hold_for = |shift: &Shift, s0: f64, base: &Route, lengths: f64| {
            if lengths.is_finite() {
                lengths * fp.length
            } else {
                base.length() - s0 - 2.0 * shift.transition - fp.length
            }
        };
        if let Some(lane) = self.lane.as_ref().filter(|l| s < l.s0 + l.shift.length()) {
            // still before the way back: the same lane, its hold reaching further
            let held = (s - lane.s0 - lane.shift.transition).max(0.0);
            for lengths in HOLDS_IN_LENGTHS {
                let mut shift = lane.shift;
                shift.hold = held + hold_for(&shift, lane.s0 + held, &lane.base, lengths);
                if shift.hold > lane.shift.hold {
                    out.push(Lane {
                        shift,
                        ..lane.clone()
                    });
                }
            }
        }
        // away from the threat first
        let away = if side > 0.0 { -1.0 } else { 1.0 };
        for k in OFFSETS_IN_WIDTHS {
            for sign in [away, -away] {
                for lengths in HOLDS_IN_LENGTHS {
                    let mut shift = Shift::new(sign * k * fp.width, 0.0, self.max_curvature);
                    shift.hold = hold_for(&shift, s, route, lengths);
                    if shift.hold >= 0.0 {
                        out.push(Lane {
                            base: route.clone(),
                            s0: s,
                            shift,
                        });
                    }
                }
            }
        }
        out
    }

    /// The sharp shifts to try from arc `s` of `route`: nearest first, away from the
    /// side `side` first, each held briefly, the sharpest arcs first.
    fn sharp_lanes(&self, route: &Route, s: f64, side: f64) -> Vec<Lane> {
        let fp = &self.footprint;
        let away = if side > 0.0 { -1.0 } else { 1.0 };
        let mut out = Vec::new();
        for k in SHARP_OFFSETS_IN_WIDTHS {
            for sign in [away, -away] {
                for lengths in SHARP_HOLDS_IN_LENGTHS {
                    for f in SHARP_CURVATURES {
                        let offset = sign * k * fp.width;
                        let hold = lengths * fp.length;
                        if let Some(shift) = Shift::sharp(offset, hold, f * self.max_curvature) {
                            out.push(Lane {
                                base: route.clone(),
                                s0: s,
                                shift,
                            });
                        }
                    }
                }
            }
        }
        out
    }

    /// Whether the robot's rectangle keeps off every static obstacle along `route` from
    /// arc `from` to `to`: at every sample by more than the most any of its points can
    /// move between two samples, so nothing touches in between either.
    fn statically_clear(&self, route: &Route, from: f64, to: f64, spacing: f64) -> bool {
        let reach = self.footprint.reach();
        let need = spacing * (1.0 + self.max_curvature * reach);
        let n = ((to - from) / spacing).ceil() as usize;
        (0..=n).all(|k| {
            let pose = route.pose_at(from + (to - from) * k as f64 / n.max(1) as f64);
            self.world.clearance_below(&pose, false, 2.0 * need) > need
        })
    }
}

/// The event line of an escape.
fn describe(policy: &Policy, shift: Option<&Shift>) -> String {
    let speed = match policy {
        Policy::Go { speed } => format!("drives on at {speed:.2}"),
        Policy::StopThenGo { resume_at, speed } => {
            format!("stops, and drives on at {speed:.2} from t = {resume_at:.2} s")
        }
        Policy::PullOver { .. } => "pulls over and stands".into(),
    };
    match shift {
        None => format!("escape on its route: {speed}"),
        Some(sh) => format!(
            "escape {:.2} to the {}{} for {:.2} and back: {speed}",
            sh.offset.abs(),
            if sh.offset > 0.0 { "left" } else { "right" },
            match sh.ramp {
                Ramp::Cosine => "",
                Ramp::Arcs { .. } => ", turning out sharply,",
            },
            sh.hold
        ),
    }
}
