//! Reward functions of the HFO literature, as named terms.
//!
//! # How it works
//! 1. [`Potentials::of`] reads the quantities the rewards are built from off the state, for one
//!    agent: ball proximity `pb`, kickable `k`, agent–ball and ball–goal distances. Distances are in
//!    HFO's *feature units* (1 unit = 85.9084/2 m, so 1 m changes `pb` by 0.02328) or metres.
//! 2. [`reward`] is a pure function of (previous potentials, current potentials, status, episode
//!    flags) and returns [`RewardTerms`]: every term by name, plus their sum.
//! 3. The choice of function is [`RewardKind`], part of the task config.
//!
//! | kind | source | formula |
//! |---|---|---|
//! | `sparse` | gym-soccer `Soccer-v0` | 1 on GOAL |
//! | `empty-goal` | gym-soccer `SoccerEmptyGoal` | Δpb + 1·\[first kickable\] − 0.6·Δd_bg + 5·\[GOAL\] |
//! | `score-goal` | cycraig `SoccerScoreGoal` (MP-DQN) | MTB + 3·KTG + 5·\[GOAL\] (§6.3) |
//! | `hausknecht-stone` | dqn-hfo / PA-DDPG (seed 000) | as score-goal, Δ terms 0 on the terminal step, EOT 5 own goal / 1 teammate |
//! | `thesis-go-to-ball` | seed 004 eq. 3.1 | 1 if kickable else 100·(d_{t−1} − d_t) (metres) |
//! | `thesis-ball-to-goal` | seed 004 eq. 3.2 | 1000 on GOAL else 100·Δ(−d_rb) + 1000·Δ(−d_bg) |
//! | `thesis-penalty` | seed 004 eq. 3.4 | as 3.2, −1000 when the opponent takes the ball |
//!
//! HFO's own step semantics make the gym-soccer rewards see the *next* episode's features on the
//! terminal step (hfo.md §6.3 quirk). `score-goal` keeps that quirk only when the env runs in `hfo`
//! step mode and the caller asks for it (`terminal_quirk`); the Hausknecht–Stone reward zeroes Δ terms
//! on the terminal step instead.

use crate::skills::Body;
use serde::{Deserialize, Serialize};

use crate::hfo::Status;
use crate::sim::config::SimConfig;
use crate::sim::state::{Holder, MatchState, Side, Vec2};
use crate::skills;

/// HFO's `maxHFODist`, m: √(52.5² + 68²).
pub const MAX_HFO_DIST: f64 = 85.908_404_246_417_3;

/// Which reward function a task uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum RewardKind {
    /// 1 on GOAL, else 0.
    Sparse,
    /// gym-soccer SoccerEmptyGoal.
    EmptyGoal,
    /// cycraig SoccerScoreGoal (MP-DQN).
    ScoreGoal,
    /// Hausknecht & Stone's dqn-hfo reward (the PA-DDPG reward seed 000 uses).
    #[default]
    HausknechtStone,
    /// Seed 004 eq. 3.1.
    ThesisGoToBall,
    /// Seed 004 eq. 3.2.
    ThesisBallToGoal,
    /// Seed 004 eq. 3.4.
    ThesisPenalty,
}

/// The named reward terms of one step for one agent.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RewardTerms {
    /// Move-to-ball term (Δ ball proximity, or the thesis' metre-distance gradient).
    pub move_to_ball: f64,
    /// First-kickable bonus.
    pub kickable_bonus: f64,
    /// Kick-to-goal term (−Δ ball–goal distance, weighted as the reward defines).
    pub kick_to_goal: f64,
    /// End-of-trial term (goal bonus, capture penalty).
    pub end_of_trial: f64,
    /// Sum of the terms: the reward.
    pub total: f64,
}

/// The quantities rewards are built from, for one agent at one cycle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Potentials {
    /// Ball proximity (low-level feature 53).
    pub pb: f64,
    /// Kickable (librcsc's 1.03 m test).
    pub kickable: bool,
    /// Agent–ball distance, m.
    pub d_ab: f64,
    /// Ball–goal-centre distance, feature units (2·d/85.908, clamped at 2).
    pub dbg: f64,
    /// Ball–goal-centre distance, m.
    pub d_bg: f64,
    /// This agent was the referee's last holder.
    pub i_hold: bool,
    /// Nobody has held the ball yet this trial.
    pub nobody_held: bool,
}

impl Potentials {
    /// Reads the potentials of player `me` off the state.
    pub fn of(state: &MatchState, cfg: &SimConfig, me: usize) -> Potentials {
        let p = &state.players[me];
        let goal = match p.id.side {
            Side::Left => Vec2::new(52.5, 0.0),
            Side::Right => Vec2::new(-52.5, 0.0),
        };
        let d_ab = p.pos.distance(state.ball.pos);
        let d_bg = state.ball.pos.distance(goal);
        let prox = |d: f64| 1.0 - 2.0 * (d / MAX_HFO_DIST).clamp(0.0, 1.0);
        Potentials {
            pb: prox(d_ab),
            kickable: skills::is_kickable(Body::new(state, cfg, me)),
            d_ab,
            dbg: 1.0 - prox(d_bg),
            d_bg,
            i_hold: state.referee.holder == Holder::Player(p.id),
            nobody_held: state.referee.holder == Holder::Nobody,
        }
    }
}

/// Per-episode reward memory (reset with the episode).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RewardMemory {
    /// The first-kickable bonus was given.
    pub bonus_given: bool,
}

/// One agent's transition as the reward sees it: plain data, so [`reward`] is a pure function.
#[derive(Clone, Copy, Debug)]
pub struct Transition<'a> {
    /// The task's reward.
    pub kind: RewardKind,
    /// Potentials before the step (`None` on the first step of an episode: the reward is 0, as
    /// in gym-soccer).
    pub prev: Option<&'a Potentials>,
    /// Potentials after the step.
    pub now: &'a Potentials,
    /// The step's status.
    pub status: Status,
    /// On GOAL: this agent scored.
    pub scorer_is_me: bool,
    /// On GOAL: a teammate scored.
    pub scorer_is_mate: bool,
    /// The thesis' "ball with opponent".
    pub opponent_has_ball: bool,
    /// The episode's reward memory before the step.
    pub memory: RewardMemory,
}

impl<'a> Transition<'a> {
    /// An in-game step from `prev` to `now`, nobody scoring, with fresh memory.
    pub fn new(kind: RewardKind, prev: Option<&'a Potentials>, now: &'a Potentials) -> Self {
        Transition {
            kind,
            prev,
            now,
            status: Status::InGame,
            scorer_is_me: false,
            scorer_is_mate: false,
            opponent_has_ball: false,
            memory: RewardMemory::default(),
        }
    }
}

/// The reward terms of one transition for one agent, and the episode's reward memory after it.
pub fn reward(tr: &Transition<'_>) -> (RewardTerms, RewardMemory) {
    let Transition {
        kind,
        prev,
        now,
        status,
        scorer_is_me,
        scorer_is_mate,
        opponent_has_ball,
        memory,
    } = *tr;
    let mut memory = memory;
    let goal = status == Status::Goal;
    let mut t = RewardTerms::default();
    match kind {
        RewardKind::Sparse => t.end_of_trial = if goal { 1.0 } else { 0.0 },
        RewardKind::EmptyGoal => {
            if let Some(prev) = prev {
                t.move_to_ball = now.pb - prev.pb;
                if now.kickable && !prev.kickable && !memory.bonus_given {
                    memory.bonus_given = true;
                    t.kickable_bonus = 1.0;
                }
                t.kick_to_goal = -0.6 * (now.dbg - prev.dbg);
                t.end_of_trial = if goal { 5.0 } else { 0.0 };
            }
        }
        RewardKind::ScoreGoal | RewardKind::HausknechtStone => {
            if let Some(prev) = prev {
                let terminal = status.is_terminal();
                let zero_deltas = kind == RewardKind::HausknechtStone && terminal;
                if !zero_deltas {
                    if now.nobody_held || now.i_hold {
                        t.move_to_ball = now.pb - prev.pb;
                    }
                    if now.kickable && !prev.kickable && !memory.bonus_given {
                        memory.bonus_given = true;
                        t.kickable_bonus = 1.0;
                    }
                    let dbg = now.dbg - prev.dbg;
                    t.kick_to_goal = 3.0
                        * if now.i_hold {
                            -dbg
                        } else if memory.bonus_given {
                            -0.2 * dbg
                        } else {
                            0.0
                        };
                }
                t.end_of_trial = match kind {
                    RewardKind::HausknechtStone if goal && scorer_is_me => 5.0,
                    RewardKind::HausknechtStone if goal && scorer_is_mate => 1.0,
                    RewardKind::ScoreGoal if goal => 5.0,
                    _ => 0.0,
                };
            }
        }
        RewardKind::ThesisGoToBall => {
            if now.kickable {
                t.kickable_bonus = 1.0;
            } else if let Some(prev) = prev {
                t.move_to_ball = 100.0 * (prev.d_ab - now.d_ab);
            }
        }
        RewardKind::ThesisBallToGoal | RewardKind::ThesisPenalty => {
            if goal {
                t.end_of_trial = 1000.0;
            } else if kind == RewardKind::ThesisPenalty && opponent_has_ball {
                t.end_of_trial = -1000.0;
            } else if let Some(prev) = prev {
                t.move_to_ball = 100.0 * (prev.d_ab - now.d_ab);
                t.kick_to_goal = 1000.0 * (prev.d_bg - now.d_bg);
            }
        }
    }
    t.total = t.move_to_ball + t.kickable_bonus + t.kick_to_goal + t.end_of_trial;
    (t, memory)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`reward`] with the memory carried from step to step, as the env carries it.
    fn rw(m: &mut RewardMemory, t: Transition<'_>) -> RewardTerms {
        let (r, next) = reward(&Transition { memory: *m, ..t });
        *m = next;
        r
    }

    fn pot(pb: f64, kickable: bool, dbg: f64, i_hold: bool) -> Potentials {
        Potentials {
            pb,
            kickable,
            d_ab: 0.0,
            dbg,
            d_bg: 0.0,
            i_hold,
            nobody_held: !i_hold,
        }
    }

    #[test]
    fn hausknecht_stone_by_hand() {
        let mut m = RewardMemory::default();
        let hs = |prev, now| Transition::new(RewardKind::HausknechtStone, Some(prev), now);
        // approach the ball by 1 m: Δpb = 0.02328
        let a = pot(0.5, false, 0.9, false);
        let b = pot(0.5 + 2.0 / MAX_HFO_DIST, false, 0.9, false);
        let r = rw(&mut m, hs(&a, &b));
        assert!((r.total - 0.023_281).abs() < 1e-5, "{r:?}");
        // become kickable: bonus once
        let c = pot(0.97, true, 0.9, true);
        let r = rw(&mut m, hs(&b, &c));
        assert_eq!(r.kickable_bonus, 1.0);
        let r2 = rw(&mut m, hs(&a, &c));
        assert_eq!(r2.kickable_bonus, 0.0);
        // kick the ball 0.1 feature units closer to the goal while holding: +0.3
        let d = pot(0.97, true, 0.8, true);
        let r = rw(&mut m, hs(&c, &d));
        assert!((r.kick_to_goal - 0.3).abs() < 1e-12);
        // terminal goal: Δ terms zeroed, +5 for the scorer, +1 for a teammate's goal, 0 for a
        // capture
        let e = pot(0.1, false, 0.1, true);
        let end = |status, scorer_is_me, scorer_is_mate| Transition {
            status,
            scorer_is_me,
            scorer_is_mate,
            ..hs(&d, &e)
        };
        let r = rw(&mut m, end(Status::Goal, true, false));
        assert_eq!((r.move_to_ball, r.kick_to_goal, r.total), (0.0, 0.0, 5.0));
        let r = rw(&mut m, end(Status::Goal, false, true));
        assert_eq!(r.total, 1.0);
        let r = rw(&mut m, end(Status::CapturedByDefense, false, false));
        assert_eq!(r.total, 0.0);
    }

    #[test]
    fn first_step_is_zero_and_thesis_constants() {
        let mut m = RewardMemory::default();
        let a = pot(0.5, false, 0.9, false);
        assert_eq!(
            rw(&mut m, Transition::new(RewardKind::ScoreGoal, None, &a)).total,
            0.0
        );
        let p = Potentials {
            d_ab: 10.0,
            d_bg: 30.0,
            ..a
        };
        let q = Potentials {
            d_ab: 9.0,
            d_bg: 29.5,
            ..a
        };
        let r = rw(
            &mut m,
            Transition::new(RewardKind::ThesisBallToGoal, Some(&p), &q),
        );
        assert!((r.total - (100.0 + 500.0)).abs() < 1e-9);
        let r = rw(
            &mut m,
            Transition {
                status: Status::CapturedByDefense,
                opponent_has_ball: true,
                ..Transition::new(RewardKind::ThesisPenalty, Some(&p), &q)
            },
        );
        assert_eq!(r.total, -1000.0);
        let r = rw(
            &mut m,
            Transition::new(RewardKind::ThesisGoToBall, Some(&p), &q),
        );
        assert!((r.total - 100.0).abs() < 1e-9);
    }
}
