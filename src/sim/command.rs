//! Server commands: what a player sends in one cycle (at most one body command, rcssserver rule).
//!
//! # How it works
//! 1. A [`Command`] carries the parameters exactly as they would travel on the wire (power units,
//!    degrees). The sim clamps out-of-range values the way rcssserver does (documented per variant).
//! 2. A command with a NaN or infinite parameter is **rejected** (no effect, an
//!    [`crate::sim::Event::CommandRejected`] is reported): the server's parser accepts only numerals,
//!    so such a command could never reach its physics; we report it rather than guess a value.
//! 3. librcsc's client-side shaping (45° dash steps as sent, conserve-dash-power, turn pre-scaling,
//!    kick only when kickable) is not done here: that is the `hfo` layer's job.

use serde::{Deserialize, Serialize};

/// One player's body command for one cycle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
pub enum Command {
    /// No body command this cycle.
    #[default]
    NoOp,
    /// `(dash power dir)`: power clamped to [min_dash_power, max_dash_power] = [−100, 100];
    /// dir (degrees, relative to the body) clamped to [−180, 180] and rounded to `dash_angle_step`
    /// (45° in 15.2.2, round-half-even).
    Dash {
        /// Power.
        power: f64,
        /// Direction relative to the body, degrees.
        dir: f64,
    },
    /// `(turn moment)`: moment clamped to [−180, 180] degrees, then divided by (1 + inertia·|v|).
    Turn {
        /// Moment, degrees.
        moment: f64,
    },
    /// `(kick power dir)`: power clamped to [−100, 100], dir to [−180, 180] degrees.
    /// No effect unless the ball is within the kickable area.
    Kick {
        /// Power.
        power: f64,
        /// Direction relative to the body, degrees.
        dir: f64,
    },
    /// `(tackle dir off)` (v12+ model, no foul): dir clamped to [−180, 180] degrees.
    Tackle {
        /// Direction relative to the body, degrees.
        dir: f64,
    },
    /// `(catch dir)`: goalie only; dir clamped to [−180, 180] degrees.
    Catch {
        /// Direction relative to the body, degrees.
        dir: f64,
    },
    /// `(move x y)`: only legal before kick-off, so it never acts during HFO play (the server
    /// ignores it in play_on). Trainer placement is [`crate::sim::Match::place_player`].
    Move {
        /// x, m.
        x: f64,
        /// y, m.
        y: f64,
    },
}

impl Command {
    /// `true` when every parameter is finite.
    pub fn is_finite(&self) -> bool {
        match *self {
            Command::NoOp => true,
            Command::Dash { power, dir } | Command::Kick { power, dir } => {
                power.is_finite() && dir.is_finite()
            }
            Command::Turn { moment } => moment.is_finite(),
            Command::Tackle { dir } | Command::Catch { dir } => dir.is_finite(),
            Command::Move { x, y } => x.is_finite() && y.is_finite(),
        }
    }

    /// The command in rcssserver's text protocol, as a `.rcl` log prints it (e.g. `(dash 100 45)`).
    pub fn to_wire(&self) -> String {
        fn num(v: f64) -> String {
            let r = (v * 1000.0).round() / 1000.0;
            let s = format!("{r}");
            if s == "-0" { "0".into() } else { s }
        }
        match *self {
            Command::NoOp => String::new(),
            Command::Dash { power, dir } => {
                if dir == 0.0 {
                    format!("(dash {})", num(power))
                } else {
                    format!("(dash {} {})", num(power), num(dir))
                }
            }
            Command::Turn { moment } => format!("(turn {})", num(moment)),
            Command::Kick { power, dir } => format!("(kick {} {})", num(power), num(dir)),
            Command::Tackle { dir } => format!("(tackle {} off)", num(dir)),
            Command::Catch { dir } => format!("(catch {})", num(dir)),
            Command::Move { x, y } => format!("(move {} {})", num(x), num(y)),
        }
    }

    /// Parses one body command of the `.rcl` notation (`(dash 100 135)`, `(turn 0)`, `(kick 100 0)`,
    /// `(tackle 30 off)`, `(catch 20)`, `(move 1 2)`). Neck, view, say and other non-body commands
    /// inside the same text are skipped; an empty text or only non-body commands give `NoOp`.
    pub fn parse_wire(text: &str) -> Result<Command, String> {
        let mut found = Command::NoOp;
        for part in text
            .split('(')
            .map(|s| s.trim_end_matches(')').trim())
            .filter(|s| !s.is_empty())
        {
            let mut it = part.split_whitespace();
            let name = it.next().unwrap_or("");
            let args: Vec<&str> = it.collect();
            let f = |i: usize| -> Result<f64, String> {
                args.get(i)
                    .ok_or_else(|| format!("`({part})`: missing argument {}", i + 1))?
                    .parse::<f64>()
                    .map_err(|e| format!("`({part})`: {e}"))
            };
            let cmd = match name {
                "dash" => Command::Dash {
                    power: f(0)?,
                    dir: if args.len() > 1 { f(1)? } else { 0.0 },
                },
                "turn" => Command::Turn { moment: f(0)? },
                "kick" => Command::Kick {
                    power: f(0)?,
                    dir: f(1)?,
                },
                "tackle" => Command::Tackle { dir: f(0)? },
                "catch" => Command::Catch { dir: f(0)? },
                "move" => Command::Move { x: f(0)?, y: f(1)? },
                "turn_neck" | "change_view" | "say" | "pointto" | "attentionto" | "done"
                | "sense_body" => continue,
                other => return Err(format!("unknown command `{other}`")),
            };
            if found == Command::NoOp {
                found = cmd; // the first body command wins, as in rcssserver
            }
        }
        Ok(found)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_rcl_notation() {
        assert_eq!(
            Command::parse_wire("(dash 100 135)(turn_neck 0)").unwrap(),
            Command::Dash {
                power: 100.0,
                dir: 135.0
            }
        );
        assert_eq!(
            Command::parse_wire("(dash 100)").unwrap(),
            Command::Dash {
                power: 100.0,
                dir: 0.0
            }
        );
        assert_eq!(
            Command::parse_wire("(turn 0)(turn_neck -174)(change_view normal high)").unwrap(),
            Command::Turn { moment: 0.0 }
        );
        assert_eq!(
            Command::parse_wire("(kick 91.393 -5.20981)").unwrap(),
            Command::Kick {
                power: 91.393,
                dir: -5.20981
            }
        );
        assert_eq!(Command::parse_wire("").unwrap(), Command::NoOp);
        assert!(Command::parse_wire("(dash x)").is_err());
        assert!(Command::parse_wire("(fly 3)").is_err());
    }

    #[test]
    fn wire_roundtrip() {
        for c in [
            Command::Dash {
                power: 100.0,
                dir: 135.0,
            },
            Command::Turn { moment: -12.5 },
            Command::Kick {
                power: 40.0,
                dir: 0.0,
            },
            Command::Tackle { dir: 30.0 },
            Command::Catch { dir: 22.62 },
        ] {
            assert_eq!(Command::parse_wire(&c.to_wire()).unwrap(), c);
        }
    }
}
