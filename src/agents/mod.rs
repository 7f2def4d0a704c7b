//! `agents`: policies that act in an [`crate::hfo::Env`] — built-in baselines and scripted players.
//!
//! # How it works
//! A [`Policy`] gets the agent's observation and, for scripted baselines that HFO's example agents
//! compute from full-state features, read-only access to the match state; it returns an HFO
//! [`Action`]. Randomness comes from the `&mut Rng` it is handed (the `Policy` stream), never from a
//! global generator. [`builtin`] makes the policies `halffield eval` knows by name.

use crate::hfo::Action;
pub mod attacker;
pub mod defender;
pub mod goalie;
pub mod perception;

use crate::hfo::skills;
use crate::seed::Rng;
use crate::sim::config::SimConfig;
use crate::sim::state::{MatchState, Side, Vec2, normalize_angle};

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

/// A policy.
pub trait Policy: Send {
    /// The action for this step.
    fn act(&mut self, input: &PolicyInput<'_>, rng: &mut Rng) -> Action;
}

/// The scripted players of HFO's "base" team for an [`crate::hfo::Env`]: the Agent2D-like
/// [`goalie::Goalie`] (with the task's no-op probability), [`defender::Defender`]s and
/// [`attacker::Attacker`] teammates. With the task's `fullstate` on they decide on the exact state
/// (HFO's `--fullstate`); off, each is wrapped in [`perception::Perceiving`] and decides on what
/// HFO's NPC would perceive through see messages.
#[derive(Clone, Copy, Debug, Default)]
pub struct Agent2dNpcs;

impl crate::hfo::npc::NpcFactory for Agent2dNpcs {
    fn make(
        &self,
        role: crate::hfo::npc::NpcRole,
        task: &crate::hfo::TaskConfig,
    ) -> Box<dyn crate::hfo::npc::Npc> {
        use crate::hfo::npc::NpcRole;
        use perception::Perceiving;
        let params = &task.npc;
        let goalie = || {
            goalie::Goalie::new(goalie::GoalieConfig {
                noop: if params.goalie_noop_seed_code {
                    goalie::NoopRule::SeedCode
                } else {
                    goalie::NoopRule::Probability(params.goalie_noop_prob)
                },
                ball_noise: params.goalie_ball_noise,
            })
        };
        match (role, task.fullstate) {
            (NpcRole::Goalie, true) => Box::new(goalie()),
            (NpcRole::Goalie, false) => Box::new(Perceiving::new(goalie())),
            (NpcRole::Defender, true) => Box::new(defender::Defender),
            (NpcRole::Defender, false) => Box::new(Perceiving::new(defender::Defender)),
            (NpcRole::Attacker, true) => Box::new(attacker::Attacker::default()),
            (NpcRole::Attacker, false) => Box::new(Perceiving::new(attacker::Attacker::default())),
        }
    }
}

/// An env of `task` with the Agent2D-like scripted players: what the CLI and the evaluation use.
pub fn make_env(task: crate::hfo::TaskConfig) -> Result<crate::hfo::Env, crate::hfo::EnvError> {
    crate::hfo::Env::with_npcs(task, Box::new(Agent2dNpcs))
}

/// A [`crate::hfo::VecEnv`] of `n` envs of `task` on `threads` threads with the Agent2D-like
/// scripted players (what `bench` and `train` use).
pub fn make_vec_env(
    task: &crate::hfo::TaskConfig,
    n: usize,
    threads: usize,
) -> Result<crate::hfo::VecEnv, crate::hfo::EnvError> {
    crate::hfo::VecEnv::with_npcs(task, n, threads, std::sync::Arc::new(Agent2dNpcs))
}

/// Names of the built-in policies.
pub const BUILTIN: [&str; 6] = [
    "random",
    "noop",
    "chase",
    "shoot-move",
    "dribble-shoot",
    "dribbleto-kickto",
];

/// A built-in policy by name, or `None`.
pub fn builtin(name: &str) -> Option<Box<dyn Policy>> {
    Some(match name {
        "random" => Box::new(RandomLowLevel),
        "noop" => Box::new(NoOp),
        "chase" => Box::new(Chase),
        "chase-corner" => Box::new(ChaseCorner),
        "handcoded" => Box::new(attacker::Attacker::default()),
        "shoot-move" => Box::new(ShootMove),
        "dribble-shoot" => Box::new(DribbleShoot),
        "dribbleto-kickto" => Box::new(DribbleToKickTo),
        _ => return None,
    })
}

/// Uniformly random low-level actions (DASH/TURN/KICK with uniform parameters).
pub struct RandomLowLevel;

impl Policy for RandomLowLevel {
    fn act(&mut self, _input: &PolicyInput<'_>, rng: &mut Rng) -> Action {
        match rng.below(3) {
            0 => Action::Dash {
                power: rng.uniform(0.0, 100.0),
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
        if skills::is_kickable(i.state, i.config, i.me) {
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

/// As [`Chase`], but the kick goes at full power to the inset goal corner (52.5, ±6.5) farther from
/// the goalie (the upper corner when there is none).
pub struct ChaseCorner;

impl Policy for ChaseCorner {
    fn act(&mut self, i: &PolicyInput<'_>, _rng: &mut Rng) -> Action {
        if !skills::is_kickable(i.state, i.config, i.me) {
            return Action::Dash {
                power: 100.0,
                direction: bearing_deg(i.state, i.me, i.state.ball.pos),
            };
        }
        let me = &i.state.players[i.me];
        let g = attack_goal(i.state, i.me);
        let goalie_y = i
            .state
            .players
            .iter()
            .find(|p| p.goalie && p.id.side != me.id.side)
            .map(|p| p.pos.y);
        let y = match goalie_y {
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
        if skills::is_kickable(i.state, i.config, i.me) {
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
        if !skills::is_kickable(i.state, i.config, i.me) {
            return Action::Move;
        }
        if i.state.players[i.me].pos.dist(attack_goal(i.state, i.me)) > 20.0 {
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
        if !skills::is_kickable(i.state, i.config, i.me) {
            return Action::Intercept;
        }
        let norm = |x: f64, y: f64| ((x + 5.25) / 63.0 * 2.0 - 1.0, (y + 37.4) / 74.8 * 2.0 - 1.0);
        let me = &i.state.players[i.me];
        if me.pos.dist(Vec2::new(45.0, 0.0)) > 8.0 {
            let (x, y) = norm(45.0, 0.0);
            return Action::DribbleTo { x, y };
        }
        let goalie_y = i
            .state
            .players
            .iter()
            .find(|p| p.goalie && p.id.side != me.id.side)
            .map(|g| g.pos.y)
            .unwrap_or(0.0);
        let (x, y) = norm(52.5, if goalie_y > 0.0 { -6.0 } else { 6.0 });
        Action::KickTo { x, y, speed: 3.0 }
    }
}
