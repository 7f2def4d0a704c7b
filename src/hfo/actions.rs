//! HFO actions (low, mid and high level) and their translation into server commands.
//!
//! # How it works
//! 1. [`Action`] mirrors HFO's action enumeration with HFO's parameters and units (`common.hpp`):
//!    powers in [−100, 100] / [0, 100], directions in degrees relative to the body, mid-level
//!    targets in HFO's normalised action frame ([−1, 1]²; x = (xn + 1)/2·63 − 5.25,
//!    y = (yn + 1)/2·74.8 − 37.4 for offense), KICK_TO speed in m/cycle.
//! 2. [`Action::validate`] rejects NaN/±inf parameters with a typed [`ActionError`]; out-of-range
//!    values are **clamped** to the ranges in the table below (as librcsc and the server do).
//! 3. [`to_command`] turns the action into the one body command librcsc would send this cycle,
//!    including its shaping: dash direction to 45° steps, `conserve_dash_power`, turn pre-scaling by
//!    (1 + inertia·|v|), kicks sent only when the ball is kickable (1.03 m), catch aimed 22.62° past
//!    the ball, nothing while frozen. It also returns HFO's *last action status* (§5.6 of the spec).
//!
//! | action | parameters (clamped to) |
//! |---|---|
//! | `Dash` | power [−100, 100], direction [−180, 180]° |
//! | `Turn` | direction [−180, 180]° |
//! | `Kick` | power [0, 100], direction [−180, 180]° |
//! | `Tackle` | direction [−180, 180]° |
//! | `KickTo` | x, y [−1, 1]; speed [0, 3] m/cycle |
//! | `MoveTo`, `DribbleTo` | x, y [−1, 1] |
//! | `Pass`, `MarkPlayer` | uniform number 1–11 (others: action fails) |

use crate::sim::Vec2Ext;
use crate::skills::Body;
use serde::{Deserialize, Serialize};

use crate::sim::Command;
use crate::sim::config::SimConfig;
use crate::sim::state::{MatchState, Side, Vec2, normalize_angle};
use crate::skills;

/// One HFO action with its parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
pub enum Action {
    /// DASH(power, direction).
    Dash {
        /// Power, [−100, 100] (negative = backward at double cost).
        power: f64,
        /// Direction relative to the body, degrees.
        direction: f64,
    },
    /// TURN(direction): the desired actual turn, degrees.
    Turn {
        /// Degrees.
        direction: f64,
    },
    /// TACKLE(direction).
    Tackle {
        /// Degrees relative to the body.
        direction: f64,
    },
    /// KICK(power, direction).
    Kick {
        /// Power, [0, 100].
        power: f64,
        /// Direction relative to the body, degrees.
        direction: f64,
    },
    /// KICK_TO(x, y, speed).
    KickTo {
        /// Normalised target x, [−1, 1].
        x: f64,
        /// Normalised target y, [−1, 1].
        y: f64,
        /// Ball speed, m/cycle, [0, 3].
        speed: f64,
    },
    /// MOVE_TO(x, y).
    MoveTo {
        /// Normalised x.
        x: f64,
        /// Normalised y.
        y: f64,
    },
    /// DRIBBLE_TO(x, y).
    DribbleTo {
        /// Normalised x.
        x: f64,
        /// Normalised y.
        y: f64,
    },
    /// INTERCEPT.
    Intercept,
    /// MOVE (formation move; a lone attacker intercepts).
    Move,
    /// SHOOT.
    Shoot,
    /// PASS(teammate unum).
    Pass {
        /// Teammate's uniform number.
        unum: f64,
    },
    /// DRIBBLE.
    Dribble,
    /// CATCH (goalie only).
    Catch,
    /// NOOP.
    #[default]
    NoOp,
    /// QUIT.
    Quit,
    /// REDUCE_ANGLE_TO_GOAL.
    ReduceAngleToGoal,
    /// MARK_PLAYER(opponent unum).
    MarkPlayer {
        /// Opponent's uniform number.
        unum: f64,
    },
    /// DEFEND_GOAL.
    DefendGoal,
    /// GO_TO_BALL.
    GoToBall,
    /// REORIENT.
    Reorient,
}

/// An action could not be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ActionError {
    /// A parameter is NaN or infinite.
    #[error("action {action}: parameter `{param}` is {value} (must be finite)")]
    NonFinite {
        /// Action name.
        action: &'static str,
        /// Parameter name.
        param: &'static str,
        /// The value.
        value: f64,
    },
    /// The action text does not parse.
    #[error("cannot parse action `{0}`")]
    Parse(String),
}

impl Action {
    /// HFO's name of the action (`DASH`, `KICK_TO`, …).
    pub fn name(&self) -> &'static str {
        match self {
            Action::Dash { .. } => "DASH",
            Action::Turn { .. } => "TURN",
            Action::Tackle { .. } => "TACKLE",
            Action::Kick { .. } => "KICK",
            Action::KickTo { .. } => "KICK_TO",
            Action::MoveTo { .. } => "MOVE_TO",
            Action::DribbleTo { .. } => "DRIBBLE_TO",
            Action::Intercept => "INTERCEPT",
            Action::Move => "MOVE",
            Action::Shoot => "SHOOT",
            Action::Pass { .. } => "PASS",
            Action::Dribble => "DRIBBLE",
            Action::Catch => "CATCH",
            Action::NoOp => "NOOP",
            Action::Quit => "QUIT",
            Action::ReduceAngleToGoal => "REDUCE_ANGLE_TO_GOAL",
            Action::MarkPlayer { .. } => "MARK_PLAYER",
            Action::DefendGoal => "DEFEND_GOAL",
            Action::GoToBall => "GO_TO_BALL",
            Action::Reorient => "REORIENT",
        }
    }

    /// The parameters as (name, value), at most 3, padded with `("", 0.0)`.
    pub fn params(&self) -> [(&'static str, f64); 3] {
        const NONE: (&str, f64) = ("", 0.0);
        match *self {
            Action::Dash { power, direction } | Action::Kick { power, direction } => {
                [("power", power), ("direction", direction), NONE]
            }
            Action::Turn { direction } | Action::Tackle { direction } => {
                [("direction", direction), NONE, NONE]
            }
            Action::KickTo { x, y, speed } => [("x", x), ("y", y), ("speed", speed)],
            Action::MoveTo { x, y } | Action::DribbleTo { x, y } => [("x", x), ("y", y), NONE],
            Action::Pass { unum } | Action::MarkPlayer { unum } => [("unum", unum), NONE, NONE],
            _ => [NONE; 3],
        }
    }

    /// Rejects NaN/inf parameters and clamps the others to their documented ranges.
    pub fn validate(self) -> Result<Action, ActionError> {
        for (param, value) in self.params() {
            if !value.is_finite() {
                return Err(ActionError::NonFinite {
                    action: self.name(),
                    param,
                    value,
                });
            }
        }
        let c = |v: f64, lo: f64, hi: f64| v.clamp(lo, hi);
        Ok(match self {
            Action::Dash { power, direction } => Action::Dash {
                power: c(power, -100.0, 100.0),
                direction: c(direction, -180.0, 180.0),
            },
            Action::Turn { direction } => Action::Turn {
                direction: c(direction, -180.0, 180.0),
            },
            Action::Tackle { direction } => Action::Tackle {
                direction: c(direction, -180.0, 180.0),
            },
            Action::Kick { power, direction } => Action::Kick {
                power: c(power, 0.0, 100.0),
                direction: c(direction, -180.0, 180.0),
            },
            Action::KickTo { x, y, speed } => Action::KickTo {
                x: c(x, -1.0, 1.0),
                y: c(y, -1.0, 1.0),
                speed: c(speed, 0.0, 3.0),
            },
            Action::MoveTo { x, y } => Action::MoveTo {
                x: c(x, -1.0, 1.0),
                y: c(y, -1.0, 1.0),
            },
            Action::DribbleTo { x, y } => Action::DribbleTo {
                x: c(x, -1.0, 1.0),
                y: c(y, -1.0, 1.0),
            },
            other => other,
        })
    }

    /// Parses HFO's API-call notation as the oracle traces' `agent_action` column writes it:
    /// `Dash(100,142.881)`, `Turn(90)`, `Kick(50,45)`, `No-op()`, `Kick_To(0.8,0,2.5)`, `Move()`,
    /// `Pass(7)`, … (names case-insensitive; `_`/`-` ignored).
    pub fn parse(text: &str) -> Result<Action, ActionError> {
        let t = text.trim();
        let err = || ActionError::Parse(t.to_string());
        // A call is `Name` or `Name(args)` with exactly one closing parenthesis at the end: a
        // line cut short (`Dash(100,14`) is an error, not `Dash(100,14)` (found by the
        // corruption tests of issue 16).
        let (name, args) = match t.find('(') {
            Some(i) => match t[i + 1..].strip_suffix(')') {
                Some(a) if !a.contains(['(', ')']) => (&t[..i], a),
                _ => return Err(err()),
            },
            None if t.contains(')') => return Err(err()),
            None => (t, ""),
        };
        let key: String = name
            .chars()
            .filter(|c| c.is_ascii_alphanumeric())
            .collect::<String>()
            .to_ascii_lowercase();
        let nums: Vec<f64> = if args.trim().is_empty() {
            vec![]
        } else {
            args.split(',')
                .map(|s| s.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| err())?
        };
        let n = |i: usize| nums.get(i).copied().ok_or_else(err);
        Ok(match key.as_str() {
            "dash" => Action::Dash {
                power: n(0)?,
                direction: nums.get(1).copied().unwrap_or(0.0),
            },
            "turn" => Action::Turn { direction: n(0)? },
            "tackle" => Action::Tackle { direction: n(0)? },
            "kick" => Action::Kick {
                power: n(0)?,
                direction: nums.get(1).copied().unwrap_or(0.0),
            },
            "kickto" => Action::KickTo {
                x: n(0)?,
                y: n(1)?,
                speed: n(2)?,
            },
            "moveto" => Action::MoveTo { x: n(0)?, y: n(1)? },
            "dribbleto" => Action::DribbleTo { x: n(0)?, y: n(1)? },
            "intercept" => Action::Intercept,
            "move" => Action::Move,
            "shoot" => Action::Shoot,
            "pass" => Action::Pass { unum: n(0)? },
            "dribble" => Action::Dribble,
            "catch" => Action::Catch,
            "noop" | "hiddennoop" => Action::NoOp,
            "quit" => Action::Quit,
            "reduceangletogoal" => Action::ReduceAngleToGoal,
            "markplayer" => Action::MarkPlayer { unum: n(0)? },
            "defendgoal" => Action::DefendGoal,
            "gotoball" => Action::GoToBall,
            "reorient" => Action::Reorient,
            _ => return Err(err()),
        })
    }
}

/// HFO's normalised action frame → metres (`feature_extractor.cpp:266-294`), in the agent's own
/// frame, returned in the server's global frame.
pub fn denormalize_target(x: f64, y: f64, side: Side) -> Vec2 {
    let x = x.clamp(-1.0, 1.0);
    let y = y.clamp(-1.0, 1.0);
    match side {
        Side::Left => Vec2::new((x + 1.0) / 2.0 * 63.0 - 5.25, (y + 1.0) / 2.0 * 74.8 - 37.4),
        // Defense: own frame x = (x+1)/2·63 − 57.75, rotated back by 180°.
        Side::Right => {
            let own = Vec2::new(
                (x + 1.0) / 2.0 * 63.0 - 57.75,
                (y + 1.0) / 2.0 * 74.8 - 37.4,
            );
            -own
        }
    }
}

/// The command player `me` sends for `action` this cycle and HFO's last-action status.
///
/// `action` must be validated ([`Action::validate`]). While frozen by a tackle every action sends
/// nothing and reports failure.
pub fn to_command(
    action: Action,
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
) -> (Command, bool) {
    let frozen = skills::is_frozen(state, me);
    if frozen {
        return (Command::NoOp, false);
    }
    let p = &state.players[me];
    let ty = &cfg.player_types[p.player_type];
    let side = p.id.side;
    let move_to = |target: Vec2, thr: f64| match skills::go_to_point(
        Body::new(state, cfg, me),
        target,
        thr,
        100.0,
    ) {
        Some(c) => (c, true),
        None => (Command::Turn { moment: 0.0 }, p.flags.post_collision),
    };
    match action {
        Action::NoOp => (Command::Turn { moment: 0.0 }, false),
        Action::Quit => (Command::NoOp, false),
        Action::Dash { power, direction } => {
            let power = skills::conserve_dash_power(Body::new(state, cfg, me), power, direction);
            let dir = 45.0 * (direction / 45.0).round_ties_even();
            (Command::Dash { power, dir }, true)
        }
        Action::Turn { direction } => (
            Command::Turn {
                moment: skills::turn_moment_for(p, ty, direction),
            },
            true,
        ),
        Action::Kick { power, direction } => {
            if !skills::is_kickable(Body::new(state, cfg, me)) {
                return (Command::NoOp, false);
            }
            let power = (power.clamp(0.0, 100.0) * 1000.0).round() / 1000.0;
            (
                Command::Kick {
                    power,
                    dir: (direction * 1000.0).round() / 1000.0,
                },
                true,
            )
        }
        Action::Tackle { direction } => {
            let d = normalize_angle(direction.to_radians()).to_degrees();
            (
                Command::Tackle {
                    dir: (d * 1000.0).round() / 1000.0,
                },
                true,
            )
        }
        Action::Catch => {
            if !p.goalie {
                return (Command::NoOp, false);
            }
            let bearing = normalize_angle((state.ball.pos - p.pos).angle() - p.body).to_degrees();
            let off = (0.5f64).atan2(1.2).to_degrees();
            let d = normalize_angle((bearing + off).to_radians()).to_degrees();
            (
                Command::Catch {
                    dir: (d * 1000.0).round() / 1000.0,
                },
                true,
            )
        }
        Action::KickTo { x, y, speed } => {
            let target = denormalize_target(x, y, side);
            match skills::smart_kick(Body::new(state, cfg, me), target, speed) {
                Some((c, ok)) => (c, ok),
                None => (Command::NoOp, false),
            }
        }
        Action::MoveTo { x, y } => move_to(denormalize_target(x, y, side), 0.25),
        Action::DribbleTo { x, y } => {
            let (c, ok) =
                skills::dribble_to(Body::new(state, cfg, me), denormalize_target(x, y, side));
            (c, ok || p.flags.post_collision)
        }
        Action::Intercept | Action::Move => match skills::intercept(Body::new(state, cfg, me)) {
            Some(c) => (c, true),
            None => (
                Command::Turn { moment: 0.0 },
                action == Action::Move || p.flags.post_collision,
            ),
        },
        Action::GoToBall => move_to(state.ball.pos, 0.25),
        Action::Shoot => skills::shoot(Body::new(state, cfg, me)),
        Action::Dribble => skills::dribble(Body::new(state, cfg, me)),
        Action::Pass { unum } => {
            let u = unum.trunc() as i64;
            let mate = state
                .players
                .iter()
                .find(|o| o.id.side == side && o.id.unum as i64 == u && o.id != p.id);
            match (mate, skills::is_kickable(Body::new(state, cfg, me))) {
                (Some(m), true) => {
                    let d = m.pos.distance(state.ball.pos);
                    // Ball arrives with about 1 m/cycle left (direct pass).
                    let speed = ((d + 5.0) * (1.0 - cfg.ball.decay)).clamp(1.0, cfg.ball.speed_max);
                    match skills::smart_kick(Body::new(state, cfg, me), m.pos, speed) {
                        Some((c, _)) => (c, true),
                        None => (Command::NoOp, false),
                    }
                }
                _ => (Command::NoOp, p.flags.ball_collision),
            }
        }
        Action::DefendGoal => {
            let s = if side == Side::Left { -1.0 } else { 1.0 };
            let q1 = Vec2::new(s * 47.0, 7.01);
            let q2 = Vec2::new(s * 47.0, -7.01);
            let b = state.ball.pos;
            let w = q2.distance_squared(b)
                / (q1.distance_squared(b) + q2.distance_squared(b)).max(1e-9);
            move_to(q1 * w + q2 * (1.0 - w), 0.25)
        }
        Action::ReduceAngleToGoal => {
            let s = if side == Side::Left { -1.0 } else { 1.0 };
            let b = state.ball.pos;
            let a = Vec2::new(s * 52.5, 7.01) * 0.1 + b * 0.9;
            let c = Vec2::new(s * 52.5, -7.01) * 0.1 + b * 0.9;
            let w =
                c.distance_squared(b) / (a.distance_squared(b) + c.distance_squared(b)).max(1e-9);
            move_to(a * w + c * (1.0 - w), 0.25)
        }
        Action::MarkPlayer { unum } => {
            let u = unum.trunc() as i64;
            let target = state
                .players
                .iter()
                .find(|o| o.id.side != side && o.id.unum as i64 == u);
            let kicker = state
                .players
                .iter()
                .filter(|o| o.id.side != side && o.pos.distance(state.ball.pos) < 5.0)
                .min_by(|a, b| {
                    a.pos
                        .distance_squared(state.ball.pos)
                        .total_cmp(&b.pos.distance_squared(state.ball.pos))
                });
            match (target, kicker) {
                (Some(t), Some(k)) if t.id != k.id => move_to(t.pos + (k.pos - t.pos) * 0.1, 0.25),
                _ => (Command::Turn { moment: 0.0 }, false),
            }
        }
        Action::Reorient => (Command::Turn { moment: 0.0 }, false),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_trace_notation() {
        assert_eq!(
            Action::parse("Dash(100,142.881)").unwrap(),
            Action::Dash {
                power: 100.0,
                direction: 142.881
            }
        );
        assert_eq!(Action::parse("No-op()").unwrap(), Action::NoOp);
        assert_eq!(
            Action::parse("Kick_To(0.8333,0,2.5)").unwrap(),
            Action::KickTo {
                x: 0.8333,
                y: 0.0,
                speed: 2.5
            }
        );
        assert_eq!(
            Action::parse("Reduce_Angle_To_Goal()").unwrap(),
            Action::ReduceAngleToGoal
        );
        assert!(Action::parse("Fly(1)").is_err());
        assert!(Action::parse("Dash(a,b)").is_err());
    }

    #[test]
    fn nan_is_an_error_and_ranges_clamp() {
        assert!(matches!(
            Action::Dash {
                power: f64::NAN,
                direction: 0.0
            }
            .validate(),
            Err(ActionError::NonFinite { .. })
        ));
        assert!(
            Action::Turn {
                direction: f64::INFINITY
            }
            .validate()
            .is_err()
        );
        assert_eq!(
            Action::Kick {
                power: 150.0,
                direction: -400.0
            }
            .validate()
            .unwrap(),
            Action::Kick {
                power: 100.0,
                direction: -180.0
            }
        );
        assert_eq!(
            Action::KickTo {
                x: 2.0,
                y: -3.0,
                speed: 9.0
            }
            .validate()
            .unwrap(),
            Action::KickTo {
                x: 1.0,
                y: -1.0,
                speed: 3.0
            }
        );
    }

    #[test]
    fn action_frame_matches_hfo() {
        let t = denormalize_target(0.8333333333, 0.0, Side::Left);
        assert!((t.x - 52.5).abs() < 1e-6 && t.y.abs() < 1e-9);
        let t = denormalize_target(-1.0, -1.0, Side::Left);
        assert_eq!(t, Vec2::new(-5.25, -37.4));
    }
}
