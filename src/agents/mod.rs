//! `agents`: policies that act in an [`crate::hfo::Env`] — built-in baselines and scripted players.
//!
//! # How it works
//! A [`Policy`] gets the agent's observation and, for scripted baselines that HFO's example agents
//! compute from full-state features, read-only access to the match state; it returns an HFO
//! [`Action`]. Randomness comes from the `&mut Rng` it is handed (the `Policy` stream), never from a
//! global generator. [`builtin`] makes the policies `halffield eval` knows by name.

mod eval;
pub mod npcs;
mod rollout;

pub use eval::{EvalReport, evaluate};
pub use npcs::Agent2dNpcs;
pub use rollout::{Controls, Rollout, StepView, rollout};

use crate::hfo::{Action, Env, EnvError};
use crate::sim::Vec2Ext;
use crate::skills::Body;

use crate::seed::Rng;
use crate::sim::config::SimConfig;
use crate::sim::state::{MatchState, Side, Vec2, normalize_angle};
use crate::skills;

/// What a policy sees each step.
pub struct PolicyInput<'a> {
    /// The agent's observation.
    pub obs: &'a [f32],
    /// The full match state (read-only).
    pub state: &'a MatchState,
    /// The server parameters.
    pub config: &'a SimConfig,
    /// The agent's index in `state.players`.
    pub me: usize,
}

impl<'a> PolicyInput<'a> {
    /// The input of `env`'s controlled agent `k`, whose observation is `obs`.
    pub fn for_agent(env: &'a Env, k: usize, obs: &'a [f32]) -> Result<PolicyInput<'a>, EnvError> {
        let m = env.sim().ok_or(EnvError::NeedsReset)?;
        Ok(PolicyInput {
            obs,
            state: m.state(),
            config: m.config(),
            me: env.agent_index(k).ok_or(EnvError::NeedsReset)?,
        })
    }
}

/// A policy.
pub trait Policy: Send {
    /// The action for this step.
    fn act(&mut self, input: &PolicyInput<'_>, rng: &mut Rng) -> Action;
}

/// A built-in policy: the name `halffield eval --policy` and the viewer know it by, what it does,
/// and how to make one.
pub struct BuiltinPolicy {
    /// The name.
    pub name: &'static str,
    /// One line on what it does.
    pub about: &'static str,
    /// A fresh instance.
    pub make: fn() -> Box<dyn Policy>,
}

/// The one registry of built-in policies (every list of names and every lookup reads it).
pub const BUILTIN: &[BuiltinPolicy] = &[
    BuiltinPolicy {
        name: "random",
        about: "uniformly random DASH / TURN / KICK",
        make: || Box::new(RandomLowLevel),
    },
    BuiltinPolicy {
        name: "noop",
        about: "always NOOP",
        make: || Box::new(NoOp),
    },
    BuiltinPolicy {
        name: "chase",
        about: "dash at the ball, kick 100 at the goal centre",
        make: || Box::new(Chase),
    },
    BuiltinPolicy {
        name: "chase-corner",
        about: "dash at the ball, kick 100 at the goal corner away from the goalie",
        make: || Box::new(ChaseCorner),
    },
    BuiltinPolicy {
        name: "handcoded",
        about: "the Agent2D-like hand-coded attacker (HFO's offense NPC)",
        make: || Box::new(npcs::Attacker::default()),
    },
    BuiltinPolicy {
        name: "shoot-move",
        about: "high level: SHOOT when kickable, else MOVE",
        make: || Box::new(ShootMove),
    },
    BuiltinPolicy {
        name: "dribble-shoot",
        about: "high level: SHOOT in range, DRIBBLE when kickable, else MOVE",
        make: || Box::new(DribbleShoot),
    },
    BuiltinPolicy {
        name: "dribbleto-kickto",
        about: "mid level: DRIBBLE_TO / KICK_TO the far corner, else INTERCEPT",
        make: || Box::new(DribbleToKickTo),
    },
];

/// The names of the built-in policies, comma-separated (for error messages and help).
pub fn builtin_names() -> String {
    BUILTIN
        .iter()
        .map(|p| p.name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// A built-in policy by name, or `None`.
pub fn builtin(name: &str) -> Option<Box<dyn Policy>> {
    BUILTIN.iter().find(|p| p.name == name).map(|p| (p.make)())
}

/// A uniformly random low-level action: DASH (power uniform in `min_dash_power..100`), TURN or
/// KICK (power 0..100), each direction −180..180. The draws: the kind (`below(3)`), then the
/// power, then the direction.
pub fn random_low_level(rng: &mut Rng, min_dash_power: f64) -> Action {
    match rng.below(3) {
        0 => Action::Dash {
            power: rng.uniform(min_dash_power, 100.0),
            direction: rng.uniform(-180.0, 180.0),
        },
        1 => Action::Turn {
            direction: rng.uniform(-180.0, 180.0),
        },
        _ => Action::Kick {
            power: rng.uniform(0.0, 100.0),
            direction: rng.uniform(-180.0, 180.0),
        },
    }
}

/// Uniformly random low-level actions ([`random_low_level`], forward dashes only).
pub struct RandomLowLevel;

impl Policy for RandomLowLevel {
    fn act(&mut self, _input: &PolicyInput<'_>, rng: &mut Rng) -> Action {
        random_low_level(rng, 0.0)
    }
}

/// Always NOOP.
pub struct NoOp;

impl Policy for NoOp {
    fn act(&mut self, _input: &PolicyInput<'_>, _rng: &mut Rng) -> Action {
        Action::NoOp
    }
}

fn bearing_deg(state: &MatchState, me: usize, target: Vec2) -> f64 {
    let p = &state.players[me];
    normalize_angle((target - p.pos).angle() - p.body).to_degrees()
}

fn attack_goal(state: &MatchState, me: usize) -> Vec2 {
    match state.players[me].id.side {
        Side::Left => Vec2::new(52.5, 0.0),
        Side::Right => Vec2::new(-52.5, 0.0),
    }
}

/// Dash toward the ball at full power; once kickable, kick at full power toward the goal centre.
pub struct Chase;

impl Policy for Chase {
    fn act(&mut self, i: &PolicyInput<'_>, _rng: &mut Rng) -> Action {
        if kickable(i) {
            Action::Kick {
                power: 100.0,
                direction: bearing_deg(i.state, i.me, attack_goal(i.state, i.me)),
            }
        } else {
            Action::Dash {
                power: 100.0,
                direction: bearing_deg(i.state, i.me, i.state.ball.pos),
            }
        }
    }
}

/// Whether the controlled player can kick the ball ([`skills::is_kickable`]).
fn kickable(i: &PolicyInput<'_>) -> bool {
    skills::is_kickable(Body::new(i.state, i.config, i.me))
}

/// The y of the other side's goalie (the first one listed), if it has one.
fn opponent_goalie_y(i: &PolicyInput<'_>) -> Option<f64> {
    let side = i.state.players[i.me].id.side;
    i.state
        .players
        .iter()
        .find(|p| p.goalie && p.id.side != side)
        .map(|p| p.pos.y)
}

/// As [`Chase`], but the kick goes at full power to the inset goal corner (52.5, ±6.5) farther from
/// the goalie (the upper corner when there is none).
pub struct ChaseCorner;

impl Policy for ChaseCorner {
    fn act(&mut self, i: &PolicyInput<'_>, _rng: &mut Rng) -> Action {
        if !kickable(i) {
            return Action::Dash {
                power: 100.0,
                direction: bearing_deg(i.state, i.me, i.state.ball.pos),
            };
        }
        let g = attack_goal(i.state, i.me);
        let y = match opponent_goalie_y(i) {
            Some(gy) if gy < 0.0 => 6.5,
            _ => -6.5,
        };
        Action::Kick {
            power: 100.0,
            direction: bearing_deg(i.state, i.me, Vec2::new(g.x, y)),
        }
    }
}

/// High level: SHOOT when kickable, else MOVE.
pub struct ShootMove;

impl Policy for ShootMove {
    fn act(&mut self, i: &PolicyInput<'_>, _rng: &mut Rng) -> Action {
        if kickable(i) {
            Action::Shoot
        } else {
            Action::Move
        }
    }
}

/// High level: when kickable, DRIBBLE while farther than 20 m from the goal centre, else SHOOT;
/// otherwise MOVE.
pub struct DribbleShoot;

impl Policy for DribbleShoot {
    fn act(&mut self, i: &PolicyInput<'_>, _rng: &mut Rng) -> Action {
        if !kickable(i) {
            return Action::Move;
        }
        if i.state.players[i.me]
            .pos
            .distance(attack_goal(i.state, i.me))
            > 20.0
        {
            Action::Dribble
        } else {
            Action::Shoot
        }
    }
}

/// Mid level: when kickable, DRIBBLE_TO (45, 0) until within 8 m of it, then KICK_TO the goal corner
/// (52.5, ±6) away from the goalie at speed 3.0; otherwise INTERCEPT.
pub struct DribbleToKickTo;

impl Policy for DribbleToKickTo {
    fn act(&mut self, i: &PolicyInput<'_>, _rng: &mut Rng) -> Action {
        if !kickable(i) {
            return Action::Intercept;
        }
        let norm = |x: f64, y: f64| ((x + 5.25) / 63.0 * 2.0 - 1.0, (y + 37.4) / 74.8 * 2.0 - 1.0);
        let me = &i.state.players[i.me];
        if me.pos.distance(Vec2::new(45.0, 0.0)) > 8.0 {
            let (x, y) = norm(45.0, 0.0);
            return Action::DribbleTo { x, y };
        }
        let goalie_y = opponent_goalie_y(i).unwrap_or(0.0);
        let (x, y) = norm(52.5, if goalie_y > 0.0 { -6.0 } else { 6.0 });
        Action::KickTo { x, y, speed: 3.0 }
    }
}
