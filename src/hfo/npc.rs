//! Scripted players (NPCs) as the environment sees them: a trait, and minimal built-in players.
//!
//! # How it works
//! 1. An [`Npc`] reads the full state and returns its body command each cycle, drawing any
//!    randomness from the `Npc` stream the env hands it (one stream per NPC slot).
//! 2. [`NpcFactory`] builds the NPC for a slot (offense teammate, goalie, field defender); an
//!    [`crate::hfo::Env`] takes one at construction, so the `agents` module (which depends on `hfo`)
//!    can supply its Agent2D-like players without `hfo` depending on it.
//! 3. [`BasicNpcs`] is the built-in factory: a goalie that stays between the ball and the goal centre
//!    on its line, steps out to a loose ball near the goal and catches, with the `goalie_noop_prob`
//!    weakening checked first every cycle; field players that intercept and then shoot. These are the
//!    placeholders the scripted-agents work replaces with the Agent2D-like goalie, defenders and
//!    attacker; they are simple on purpose and documented as such.

use crate::hfo::skills;
use crate::hfo::tasks::TaskConfig;
use crate::seed::Rng;
use crate::sim::Command;
use crate::sim::config::SimConfig;
use crate::sim::state::{MatchState, Side, Vec2, normalize_angle};

/// The role of an NPC slot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NpcRole {
    /// Offense teammate.
    Attacker,
    /// The defense goalie (right unum 1).
    Goalie,
    /// A defense field player.
    Defender,
}

/// A scripted player.
pub trait Npc: Send {
    /// The body command for this cycle. `me` is the NPC's index in `state.players`.
    fn act(&mut self, state: &MatchState, cfg: &SimConfig, me: usize, rng: &mut Rng) -> Command;
    /// Called when a new trial starts.
    fn reset(&mut self) {}
}

/// Builds the NPC of a slot from the task (its NPC settings `task.npc` and HFO's `--fullstate`
/// switch `task.fullstate`).
pub trait NpcFactory: Send + Sync {
    /// A new NPC for `role`.
    fn make(&self, role: NpcRole, task: &TaskConfig) -> Box<dyn Npc>;
}

/// A shared factory builds like the one it points to (so that `VecEnv` can hand one factory to
/// every env on every thread).
impl<F: NpcFactory + ?Sized> NpcFactory for std::sync::Arc<F> {
    fn make(&self, role: NpcRole, task: &TaskConfig) -> Box<dyn Npc> {
        (**self).make(role, task)
    }
}

/// The built-in placeholder NPCs (see the module doc).
#[derive(Clone, Copy, Debug, Default)]
pub struct BasicNpcs;

impl NpcFactory for BasicNpcs {
    fn make(&self, role: NpcRole, task: &TaskConfig) -> Box<dyn Npc> {
        match role {
            NpcRole::Goalie => Box::new(LineGoalie {
                noop_prob: task.npc.goalie_noop_prob,
            }),
            NpcRole::Attacker => Box::new(ChaseShooter),
            NpcRole::Defender => Box::new(BallChaser),
        }
    }
}

/// Placeholder goalie: guards the line, catches, goes for loose balls near goal.
#[derive(Clone, Copy, Debug)]
pub struct LineGoalie {
    /// Probability of a no-op cycle.
    pub noop_prob: f64,
}

impl Npc for LineGoalie {
    fn act(&mut self, state: &MatchState, cfg: &SimConfig, me: usize, rng: &mut Rng) -> Command {
        if self.noop_prob > 0.0 && rng.bernoulli(self.noop_prob) {
            return Command::Dash {
                power: 0.0,
                dir: 0.0,
            };
        }
        let p = &state.players[me];
        let ball = state.ball.pos;
        let goal_x = if p.id.side == Side::Right {
            52.5
        } else {
            -52.5
        };
        let to_ball = ball - p.pos;
        if p.catch_ban == 0 && to_ball.norm() < 1.25 && p.goalie {
            let bearing = normalize_angle(to_ball.angle() - p.body).to_degrees();
            return Command::Catch {
                dir: bearing + 0.5f64.atan2(1.2).to_degrees(),
            };
        }
        let near_goal = (ball.x - goal_x).abs() < 16.0 && ball.y.abs() < 20.0;
        let target = if near_goal && state.ball.vel.norm() < 1.0 {
            ball
        } else {
            let g = Vec2::new(goal_x, 0.0);
            let d = (ball - g).norm().max(1e-6);
            g + (ball - g) * (2.5f64.min(d) / d)
        };
        skills::go_to_point(state, cfg, me, target, 0.5, 100.0).unwrap_or_else(|| {
            let face = normalize_angle(to_ball.angle() - p.body).to_degrees();
            Command::Turn {
                moment: skills::turn_moment_for(p, &cfg.player_types[p.player_type], face),
            }
        })
    }
}

/// Placeholder attacker: intercepts, then shoots along the shoot generator's best course (or at
/// the best-clear target when there is none).
#[derive(Clone, Copy, Debug)]
pub struct ChaseShooter;

impl Npc for ChaseShooter {
    fn act(&mut self, state: &MatchState, cfg: &SimConfig, me: usize, _rng: &mut Rng) -> Command {
        if skills::is_kickable(state, cfg, me) {
            if let Some(c) = skills::best_shot_course(state, cfg, me, false) {
                return skills::smart_kick(state, cfg, me, c.target, c.speed)
                    .map(|(c, _)| c)
                    .unwrap_or_default();
            }
            let left = state.players[me].id.side == Side::Left;
            let target = skills::best_shot_target(state, state.ball.pos, left);
            return skills::smart_kick(state, cfg, me, target, 3.0)
                .map(|(c, _)| c)
                .unwrap_or_default();
        }
        skills::intercept(state, cfg, me).unwrap_or_default()
    }
}

/// Placeholder defender: goes for the ball and tackles when close.
#[derive(Clone, Copy, Debug)]
pub struct BallChaser;

impl Npc for BallChaser {
    fn act(&mut self, state: &MatchState, cfg: &SimConfig, me: usize, _rng: &mut Rng) -> Command {
        let p = &state.players[me];
        let rel = (state.ball.pos - p.pos).rotate(-p.body);
        if rel.x > 0.0 && rel.x < 1.5 && rel.y.abs() < 0.8 {
            return Command::Tackle { dir: 0.0 };
        }
        skills::intercept(state, cfg, me).unwrap_or_default()
    }
}
