//! The decided command carried out (docs/method.md §4.2): a detour asked for becomes a
//! route (or its fallback speed command where none can be driven, or driving on along the
//! route where that keeps the margin), and a change of command is logged: the command
//! and what changes with it as data ([`Carried`]) for the executor.

use super::event::{Event, What};
use super::event_data::{SpeedCause, SpeedCommand};
use super::handoff::{event, Carried, Decision};
use super::memory::MoverMemory;
use super::sensing::Perception;
use super::state::View;
use crate::decision::Mover;
use crate::geometry::Pose2;
use crate::local::{Command, Rate};
use crate::path::Route;
use crate::Result;

impl View<'_, '_> {
    /// A speed command as the event log records it (a detour, never logged as a speed
    /// command, as cruise: the speed it is driven at).
    pub(super) fn logged(&self, command: Command) -> SpeedCommand {
        match command {
            Command::EmergencyBrake => SpeedCommand::EmergencyBrake {
                max_decel: self.env.limits.max_decel,
            },
            Command::Decelerate(r) => SpeedCommand::Decelerate(r),
            Command::Accelerate(r) => SpeedCommand::Accelerate(r),
            Command::Hold => SpeedCommand::Hold {
                speed: self.robot.last_speed,
            },
            Command::Cruise | Command::Detour { .. } => SpeedCommand::Cruise,
        }
    }

    /// Turns the decision into the command to drive: a detour asked for into a route
    /// (or its fallback speed command where none can be planned, or driving on along
    /// the route where that keeps clear), with a change of command logged.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn carry_out(
        &self,
        decision: &Decision,
        t: f64,
        s: f64,
        pose: &Pose2,
        seen: &Perception,
        route: &Route,
        global: &Route,
    ) -> Result<Carried> {
        let mut command = decision.asked();
        // the speed command kept if the detour tried instead of it cannot be planned
        let mut fallback = decision.detour.map(|_| decision.command);
        if matches!(command, Command::Detour { .. }) && self.robot.escape.is_some() {
            // an escape is being driven: it keeps clear of every sensed mover already
            command = fallback.take().unwrap_or(Command::Cruise);
        }
        let mut carried = Carried {
            command,
            route_kept: None,
            detour: None,
            no_detour: None,
            events: Vec::new(),
        };
        let (route_kept, on_route) =
            self.kept_on_route(command, t, (route, s), &seen.known, &decision.memory);
        carried.route_kept = route_kept;
        if let Some((on_route, what)) = on_route {
            carried.command = on_route;
            carried.events.extend(what);
            return Ok(carried);
        }
        if let Command::Detour { obstacle } = command {
            match self.detour(t, s, pose, seen, obstacle, route, global)? {
                Ok((planned, taken)) => {
                    carried
                        .events
                        .push(event(t, Some(obstacle), None, What::Replan(planned)));
                    // the detour is driven at cruise speed
                    carried.command = Command::Cruise;
                    carried.detour = Some(taken);
                }
                Err(why) => {
                    command = fallback.take().unwrap_or(Command::EmergencyBrake);
                    let held = command == Command::EmergencyBrake;
                    carried.no_detour = Some((obstacle, t + self.env.settings.detour.retry, held));
                    carried.command = command;
                    let what = What::Speed {
                        command: self.logged(command),
                        cause: SpeedCause::NoDetour(why),
                    };
                    carried.events.push(event(t, Some(obstacle), None, what));
                }
            }
        } else if self.logged(command).kind() != self.logged(self.robot.last_command).kind() {
            let what = What::Speed {
                command: self.logged(command),
                cause: SpeedCause::Decision,
            };
            carried.events.push(event(t, None, None, what));
        }
        Ok(carried)
    }

    /// Where a detour is asked for, or the robot drives on since one was asked for by an
    /// obstacle not yet clear (by `memory`): the obstacle it drives on past, and the
    /// command to drive on along the route, where that keeps clear of every sensed mover
    /// (see [`View::route_suffices`]), superseding the detour and the speed commands,
    /// with its event when it starts; no command otherwise, and while an escape is driven.
    #[allow(clippy::type_complexity)]
    pub(super) fn kept_on_route(
        &self,
        command: Command,
        t: f64,
        (route, s): (&Route, f64),
        sensed: &[(usize, Mover)],
        memory: &[MoverMemory],
    ) -> (Option<usize>, Option<(Command, Option<Event>)>) {
        let route_kept = self.robot.route_kept.filter(|&o| memory[o].risky);
        let asked = match command {
            Command::Detour { obstacle } => Some(obstacle),
            _ => route_kept,
        };
        let Some(obstacle) = asked.filter(|_| self.robot.escape.is_none()) else {
            return (route_kept, None);
        };
        let Some(speed) = self.route_suffices(t, (route, s), self.robot.last_speed, sensed) else {
            return (None, None);
        };
        let l = &self.env.limits;
        let command = if speed > l.cruise {
            Command::Accelerate(Rate::set(l.max_accel))
        } else {
            Command::Cruise
        };
        let started = (route_kept != Some(obstacle)).then(|| {
            let what = What::Speed {
                command: self.logged(command),
                cause: SpeedCause::RouteSuffices { speed },
            };
            event(t, Some(obstacle), None, what)
        });
        (Some(obstacle), Some((command, started)))
    }
}
