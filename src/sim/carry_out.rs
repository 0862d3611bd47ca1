//! The decided command carried out (docs/method.md §4.2): a detour asked for becomes a
//! route (or its fallback speed command where none can be driven, or driving on along the
//! route where that keeps the margin), and a change of command is logged.

use super::event::What;

use super::event_data::{SpeedCause, SpeedCommand};
use super::sensing::Perception;
use super::settings::DETOUR_RETRY;
use super::state::Stepper;
use crate::decision::Mover;
use crate::geometry::Pose2;
use crate::local::{Command, Rate};
use crate::path::Route;
use crate::Result;

impl Stepper<'_> {
    /// A speed command as the event log records it (a detour, never logged as a speed
    /// command, as cruise: the speed it is driven at).
    pub(super) fn logged(&self, command: Command) -> SpeedCommand {
        match command {
            Command::EmergencyBrake => SpeedCommand::EmergencyBrake {
                max_decel: self.limits.max_decel,
            },
            Command::Decelerate(r) => SpeedCommand::Decelerate(r),
            Command::Accelerate(r) => SpeedCommand::Accelerate(r),
            Command::Hold => SpeedCommand::Hold {
                speed: self.last_speed,
            },
            Command::Cruise | Command::Detour { .. } => SpeedCommand::Cruise,
        }
    }

    /// Turns a detour command into a new route (or a brake when none can be planned), and
    /// logs a change of command.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn carry_out(
        &mut self,
        command: Command,
        t: f64,
        s: f64,
        pose: &Pose2,
        seen: &Perception,
        route: &mut Route,
        global: &Route,
    ) -> Result<Command> {
        let mut command = command;
        if matches!(command, Command::Detour { .. }) && self.escape.is_some() {
            // an escape is being driven: it keeps clear of every sensed mover already
            command = self.fallback.take().unwrap_or(Command::Cruise);
        }
        if let Some(on_route) = self.kept_on_route(command, t, (route, s), &seen.known) {
            self.last_command = on_route;
            return Ok(on_route);
        }
        if let Command::Detour { obstacle } = command {
            match self.detour(t, s, pose, seen, obstacle, route, global)? {
                Ok(planned) => {
                    self.event(t, Some(obstacle), None, What::Replan(planned));
                    // an escape's policy and lane belong to the route it was checked on
                    self.escape = None;
                    self.lane = None;
                    // the detour is driven at cruise speed
                    command = Command::Cruise;
                    self.last_command = command;
                    return Ok(command);
                }
                Err(why) => {
                    self.memory[obstacle].detour_retry = t + DETOUR_RETRY;
                    command = self.fallback.take().unwrap_or(Command::EmergencyBrake);
                    self.memory[obstacle].held = command == Command::EmergencyBrake;
                    let what = What::Speed {
                        command: self.logged(command),
                        cause: SpeedCause::NoDetour(why),
                    };
                    self.event(t, Some(obstacle), None, what);
                }
            }
        } else if self.logged(command).kind() != self.logged(self.last_command).kind() {
            let what = What::Speed {
                command: self.logged(command),
                cause: SpeedCause::Decision,
            };
            self.event(t, None, None, what);
        }
        self.last_command = command;
        Ok(command)
    }

    /// Where a detour is asked for, or the robot drives on since one was asked for by an
    /// obstacle not yet clear: the command to drive on along the route, where that keeps
    /// clear of every sensed mover (see [`Stepper::route_suffices`]), superseding the
    /// detour and the speed commands; `None` otherwise, and while an escape is driven.
    pub(super) fn kept_on_route(
        &mut self,
        command: Command,
        t: f64,
        (route, s): (&Route, f64),
        sensed: &[(usize, Mover)],
    ) -> Option<Command> {
        self.route_kept = self.route_kept.filter(|&o| self.memory[o].risky);
        let asked = match command {
            Command::Detour { obstacle } => Some(obstacle),
            _ => self.route_kept,
        };
        let obstacle = asked.filter(|_| self.escape.is_none())?;
        let Some(speed) = self.route_suffices(t, (route, s), self.last_speed, sensed) else {
            self.route_kept = None;
            return None;
        };
        let command = if speed > self.limits.cruise {
            Command::Accelerate(Rate::set(self.limits.max_accel))
        } else {
            Command::Cruise
        };
        if self.route_kept != Some(obstacle) {
            self.route_kept = Some(obstacle);
            let what = What::Speed {
                command: self.logged(command),
                cause: SpeedCause::RouteSuffices { speed },
            };
            self.event(t, Some(obstacle), None, what);
        }
        Some(command)
    }
}
