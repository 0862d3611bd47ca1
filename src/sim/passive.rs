//! Perception and the passive-safety guard (docs/method.md §4.3): what the robot senses,
//! computed once a step, and the check that one more step of the command leaves it able
//! to brake to rest touching no sensed mover.

use super::contact::first_contact_while_moving;
use super::driven::RouteIntent;
use super::event_data::{Unavoidable, UnavoidableCause};
use super::handoff::{Guarded, Override, Sensed};
use super::intent::{first_contact_with_intents, Shared};
use super::profile::BrakingProfile;
use super::sensing::Perception;
use super::state::View;
use crate::decision::Mover;
use crate::geometry::Pose2;
use crate::path::Route;

impl View<'_, '_> {
    /// What the robot senses at time `t` from `pose` of the movers present (`truth`),
    /// computed once a step: every later stage reads it, none senses again.
    pub(super) fn perceive(&self, t: f64, pose: &Pose2, truth: &[Option<Mover>]) -> Sensed {
        let mut sensor = self.robot.sensor.clone();
        let mut movers = sensor.sense(t, pose, &self.env.scenario.moving_obstacles, truth);
        // one that stands for good (a fleet robot whose run is over) keeps its pose
        for (m, parked) in movers.iter_mut().zip(&self.robot.parked) {
            if let Some(m) = m.as_mut().filter(|_| *parked) {
                m.accel_bound = 0.0;
            }
        }
        let (known, tracks) = self.known(t, pose, &movers);
        Sensed {
            perception: Perception { movers, known },
            sensor,
            tracks,
        }
    }

    /// What the robot knows of the movers at time `t`, with their indices: those in
    /// sensor range of `pose` as sensed, and those sensed before and out of range since,
    /// predicted from their last sensing at constant velocity (a track, as a vehicle's
    /// tracker keeps one) while they may still come within twice the range; and the
    /// tracks of those in range, from now on.
    #[allow(clippy::type_complexity)]
    pub(super) fn known(
        &self,
        t: f64,
        pose: &Pose2,
        movers: &[Option<Mover>],
    ) -> (Vec<(usize, Mover)>, Vec<(usize, (f64, Mover))>) {
        let range = self.env.scenario.robot.sensor_range;
        let here = pose.position();
        let (mut out, mut tracks) = (Vec::new(), Vec::new());
        for (i, m) in movers.iter().enumerate() {
            if let Some(m) = m.filter(|m| (m.pose.position() - here).norm() <= range) {
                tracks.push((i, (t, m)));
                out.push((i, m));
            } else if let Some((seen, last)) = self.robot.memory[i].track {
                let mut m = last;
                let d = last.speed * (t - seen);
                m.pose.x += d * last.pose.heading().x;
                m.pose.y += d * last.pose.heading().y;
                if (m.pose.position() - here).norm() <= 2.0 * range {
                    out.push((i, m));
                }
            }
        }
        (out, tracks)
    }

    /// The intents of the fleet robots among the `known` movers, with their rectangles
    /// (`observed` holds one for every fleet robot that drives).
    pub(super) fn intents_of<'o>(
        &self,
        known: &[(usize, Mover)],
        observed: &'o [Option<RouteIntent>],
    ) -> Vec<Shared<'o>> {
        (known.iter())
            .filter_map(|(i, _)| {
                let intent = observed.get(*i)?.as_ref()?;
                Some((*i, intent, self.env.shapes[*i]))
            })
            .collect()
    }

    /// One control step at `a` from arc `s` at speed `v`, then braking to rest.
    pub(super) fn profile(&self, s: f64, v: f64, a: f64) -> BrakingProfile {
        let l = &self.env.limits;
        BrakingProfile::new(s, v, a, self.env.scenario.sim.dt, l.max_speed, l.max_decel)
    }

    /// The passive-safety guard (see [`super::safety`]): [`Override::Safe`] when, after
    /// one step at `a`, the robot can still brake to rest touching no sensed mover; the
    /// hardest braking otherwise ([`Override::SafetyBrake`]), with the encounter flagged
    /// unavoidable when even that cannot stop in time. Where even braking at once cannot
    /// keep a mover coming from behind off, and `a` keeps a way out, `a` stands: passive
    /// safety is out of reach there, and the way out is the safer motion.
    pub(super) fn passive_guard(
        &self,
        a: f64,
        t: f64,
        (route, s): (&Route, f64),
        pose: &Pose2,
        v: f64,
        (sensed, intents): (&[(usize, Mover)], &[Shared<'_>]),
    ) -> Guarded {
        let brake = -self.env.limits.max_decel;
        // a fleet robot that shares its route is predicted along it (`intent.rs`)
        let movers: Vec<(usize, Mover)> = (sensed.iter())
            .filter(|(i, _)| !intents.iter().any(|(j, _, _)| j == i))
            .copied()
            .collect();
        let (footprint, profile_of) = (self.env.footprint, |a: f64| self.profile(s, v, a));
        let contact = |a: f64| {
            let profile = profile_of(a);
            let mover = first_contact_while_moving(route, &profile, &footprint, &movers);
            let robot = first_contact_with_intents(route, &profile, &footprint, intents);
            match (mover, robot) {
                (Some(m), Some(r)) => Some(if r.1 < m.1 { r } else { m }),
                (m, r) => m.or(r),
            }
        };
        let threat = if a > brake { contact(a) } else { None };
        // even braking at once: asked only when the command brakes or must be overridden
        let when_braking = (a <= brake || threat.is_some())
            .then(|| contact(brake))
            .flatten();
        // Braking cannot keep a mover coming from behind off while the robot moves: the
        // brake only brings it sooner, so the command stands where it keeps a way out,
        // and the active check takes over. (Ahead, braking at least slows the contact.)
        let from_behind = |j: usize| {
            sensed.iter().any(|(i, m)| {
                *i == j && (m.pose.position() - pose.position()).dot(&pose.heading()) < 0.0
            })
        };
        let active = when_braking.is_some_and(|(j, _)| from_behind(j))
            && self.way_out_after(a, route, s, v, sensed);
        let unavoidable = when_braking
            .filter(|_| !active)
            .map(|(j, when)| Unavoidable {
                t,
                obstacle: j,
                within: when,
                cause: UnavoidableCause::BrakingHitWhileMoving,
            });
        let mut guarded = match threat.filter(|_| !active) {
            None => Guarded::of(a, Override::Safe),
            Some((obstacle, within)) => Guarded::of(
                brake,
                Override::SafetyBrake {
                    obstacle,
                    overridden: a,
                    within,
                },
            ),
        };
        guarded.unavoidable = unavoidable;
        guarded
    }
}
