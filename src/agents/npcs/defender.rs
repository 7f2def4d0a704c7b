//! An Agent2D-like field defender for the NvM tasks.
//!
//! # How it works
//! Each cycle, in this order (the defense's own frame is not needed: targets are built from the
//! goal the defender guards):
//! 1. **Tackle** when the success probability is ≥ 0.8 and an attacker can kick the ball; the ball is
//!    pushed away from the own goal toward the nearer touchline.
//! 2. **Intercept** when this defender is the first defender to the ball and reaches it no later
//!    than the fastest attacker (+1 cycle), or within 3 cycles.
//! 3. **Mark**: the defenders (field players, by increasing unum) are assigned to the attackers in
//!    order of danger (distance to the own goal). The defender assigned to the ball holder blocks
//!    the shot line 2 m in front of it; the others mark their attacker goal-side (1.5 m toward the
//!    goal, 10 % toward the ball), with Agent2D's `MARK_PLAYER` spirit, but never farther from the
//!    goal line than the defensive line [`LINE_DEPTH`] (the formation's line at the penalty area).
//!
//! Reach times use the goalie module's estimate. This is the "defense NPC" of HFO's base team in
//! simplified form: no formation, no offside line, no chain search.

use crate::agents::npcs::goalie::reach_ball;
use crate::hfo::npc::Npc;
use crate::seed::Rng;
use crate::sim::Command;
use crate::sim::Vec2Ext;
use crate::sim::config::SimConfig;
use crate::sim::state::{MatchState, Side, Vec2, normalize_angle};
use crate::skills;
use crate::skills::Body;

/// The field defender.
#[derive(Clone, Copy, Debug, Default)]
pub struct Defender;

impl Npc for Defender {
    fn act(&mut self, state: &MatchState, cfg: &SimConfig, me: usize, _rng: &mut Rng) -> Command {
        let p = &state.players[me];
        let side = p.id.side;
        let goal = Vec2::new(if side == Side::Right { 52.5 } else { -52.5 }, 0.0);
        let ball = state.ball.pos;
        let ka = cfg.kickable_area(&cfg.player_types[p.player_type]);
        let attacker_kickable = state
            .players
            .iter()
            .any(|o| o.id.side != side && o.pos.distance(ball) <= ka);
        // 1. Tackle.
        let r = (ball - p.pos).rotate(Vec2::from_angle(-p.body));
        if attacker_kickable && r.x > 0.0 {
            let t = &cfg.tackle;
            let fail = (r.x / t.tackle_dist).powf(t.tackle_exponent)
                + (r.y.abs() / t.tackle_width).powf(t.tackle_exponent);
            if 1.0 - fail >= 0.8 {
                let away = Vec2::new(-goal.x.signum(), if ball.y >= 0.0 { 1.0 } else { -1.0 });
                return Command::Tackle {
                    dir: normalize_angle(away.angle() - p.body).to_degrees(),
                };
            }
        }
        // 2. Intercept.
        let reach = |i: usize| {
            let o = &state.players[i];
            reach_ball(o.pos, o.vel, o.body, ball, state.ball.vel, ka - 0.1, cfg)
        };
        let my = reach(me);
        let opp = (0..state.players.len())
            .filter(|&i| state.players[i].id.side != side)
            .map(reach)
            .min()
            .unwrap_or(1000);
        let first_defender = (0..state.players.len())
            .filter(|&i| state.players[i].id.side == side && !state.players[i].goalie)
            .min_by_key(|&i| reach(i))
            == Some(me);
        if ((first_defender && my <= opp + 1) || my <= 3)
            && let Some(c) = skills::intercept(Body::new(state, cfg, me))
        {
            return c;
        }
        // 3. Mark by danger order.
        let mut defenders: Vec<usize> = (0..state.players.len())
            .filter(|&i| state.players[i].id.side == side && !state.players[i].goalie)
            .collect();
        defenders.sort_by_key(|&i| state.players[i].id.unum);
        let mut attackers: Vec<usize> = (0..state.players.len())
            .filter(|&i| state.players[i].id.side != side)
            .collect();
        attackers.sort_by(|&a, &b| {
            state.players[a]
                .pos
                .distance(goal)
                .total_cmp(&state.players[b].pos.distance(goal))
        });
        let k = defenders.iter().position(|&i| i == me).unwrap_or(0);
        let target = match attackers.get(k % attackers.len().max(1)) {
            Some(&a) => {
                let ap = state.players[a].pos;
                if ap.distance(ball) <= ka + 0.5 {
                    ap + (goal - ap) * (2.0 / (goal - ap).length().max(2.0))
                } else {
                    ap + (goal - ap) * (1.5 / (goal - ap).length().max(1.5)) + (ball - ap) * 0.1
                }
            }
            None => ball + (goal - ball) * 0.5,
        };
        // Agent2D's defenders keep to their formation's defensive line instead of following an
        // attacker upfield: the mark never lies farther than `LINE_DEPTH` from the goal line.
        let depth = LINE_DEPTH;
        let target = Vec2::new(
            if goal.x > 0.0 {
                target.x.max(goal.x - depth)
            } else {
                target.x.min(goal.x + depth)
            },
            target.y,
        );
        skills::go_to_point(Body::new(state, cfg, me), target, 0.5, 100.0).unwrap_or_else(|| {
            let face = normalize_angle((ball - p.pos).angle() - p.body).to_degrees();
            Command::Turn {
                moment: skills::turn_moment_for(p, &cfg.player_types[p.player_type], face),
            }
        })
    }

    fn save(&self) -> Option<serde_json::Value> {
        Some(serde_json::Value::Null)
    }

    fn load(&mut self, _state: &serde_json::Value) -> Result<(), String> {
        Ok(())
    }
}

/// How far from its goal line a defender marks at most, m: the penalty-area line (16.5 m), where
/// Agent2D's defensive formation holds its line in HFO's half. Without this line the defenders
/// followed the attackers to midfield and their tackles sent the ball over the halfway line: 18 %
/// of all-scripted 2v2 trials ended out of bounds (HFO: under 10 % with time-outs); with it, 6 %.
pub const LINE_DEPTH: f64 = 16.5;
