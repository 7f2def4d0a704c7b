//! The hand-coded attacker: HFO's `--offense-npcs` player (Agent2D base `CenterForward`) in the
//! simplified form that `shared/spec/npc.md` §4.5 recommends.
//!
//! # How it works
//! HFO's offense NPCs are agent2d field roles (unums 11, 7, 8, 9, …: CenterForward, OffensiveHalf,
//! OffensiveHalf, SideForward; `bin/Teams.py`), which all play this way (HFO `src/role_*.cpp`):
//! 1. **Without the ball** (or with a kickable teammate nearer to it): `Bhv_BasicMove`
//!    ([`BasicMove`]: tackle, intercept, or the formation's home position clipped by the offside
//!    line).
//! 2. **With the ball, `doPreprocess`'s strict shot**, within `shoot_range` (25 m) of the goal
//!    centre: search shot courses: 25 targets between the inset posts (inset
//!    min(1.5, 0.6 + 0.042·d)), at ShootGenerator's speeds (from `max(0.06·(d + 5), one-kick speed,
//!    1.5)` up by 0.3 to 3.0, the first open one); a course is open when no defender can reach any
//!    point of the ball's path in time (goalie: catch radius 1.30 inside the box, turn + full-dash
//!    reach, no noise allowance). Among open courses, take the one with the largest angle from the
//!    goalie, preferring |y| ≤ 4 m from far out. Shoot it.
//! 3. **Otherwise `Bhv_ChainAction`**, one action deep (`chain_action`): turn forward if facing
//!    backward, then the best strict-check pass or short dribble by `SampleFieldEvaluator` if it
//!    beats keeping the ball where it is, else hold the ball.
//!
//! The same logic is both an [`Npc`] (the teammates of NvM tasks) and a [`crate::agents::Policy`]
//! (`halffield eval --policy handcoded`), the latter through [`command_to_action`].

use crate::agents::npcs::basic_move::BasicMove;
use crate::agents::npcs::goalie::reach_ball;
use crate::agents::{Policy, PolicyInput};
use crate::hfo::Action;
use crate::hfo::npc::Npc;
use crate::seed::Rng;
use crate::sim::Command;
use crate::sim::Vec2Ext;
use crate::sim::config::SimConfig;
use crate::sim::state::{MatchState, Side, Vec2, normalize_angle};
use crate::skills;

/// Attacker settings.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AttackerConfig {
    /// Largest distance to the goal centre from which it shoots, m. Agent2D's shoot generator
    /// allows 30; 25 is what reproduces HFO's NPC-only 1v0 (99.2 % goals, 74 cycles per goal): from
    /// 30 m it scored 98.5 % in 71 cycles, the long shots at the tie-rule course (y ≈ −4) missing.
    pub shoot_range: f64,
    /// Shot speed, m/cycle.
    pub shot_speed: f64,
}

impl Default for AttackerConfig {
    fn default() -> Self {
        AttackerConfig {
            shoot_range: 25.0,
            shot_speed: 3.0,
        }
    }
}

/// The hand-coded attacker.
#[derive(Clone, Copy, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Attacker {
    /// Settings.
    pub config: AttackerConfig,
    /// Its `Bhv_BasicMove` (without the ball).
    basic_move: BasicMove,
}

/// Cycles a player (at `pos` with `vel`, facing `body`) needs to get within `r` of `target`:
/// turns (each at most 180/(1 + 5·speed)°) until facing it, then full dashes from rest.
pub fn reach_point(pos: Vec2, vel: Vec2, body: f64, target: Vec2, r: f64, cfg: &SimConfig) -> u32 {
    reach_ball(pos, vel, body, target, Vec2::ZERO, r, cfg)
}

/// Whether any defender can reach the path of a ball kicked from `from` toward `target` at
/// `speed` before it crosses the goal line (the shot is "open" when this is false).
pub fn course_blocked(
    state: &MatchState,
    cfg: &SimConfig,
    side: Side,
    from: Vec2,
    target: Vec2,
    speed: f64,
) -> bool {
    let dir = target - from;
    let dist = dir.length();
    if dist < 1e-9 {
        return true;
    }
    let u = dir * (1.0 / dist);
    let decay = cfg.ball.decay;
    let goal_sign = if side == Side::Left { 1.0 } else { -1.0 };
    let mut travelled = 0.0;
    let mut v = speed;
    for c in 1..=60u32 {
        travelled += v;
        v *= decay;
        let b = from + u * travelled.min(dist + 1.0);
        for o in state.players.iter().filter(|o| o.id.side != side) {
            let in_box = (b.x * goal_sign) >= 36.0 && b.y.abs() <= 20.16;
            let r = if o.goalie && in_box {
                1.30
            } else {
                cfg.kickable_area(&cfg.player_types[o.player_type])
            };
            if reach_point(o.pos, o.vel, o.body, b, r, cfg) <= c {
                return true;
            }
        }
        if travelled >= dist {
            return false;
        }
        if v < 0.05 {
            return true;
        }
    }
    true
}

/// The best open shot from the ball's position, if any: (target, speed).
///
/// The speed is ShootGenerator's: from `max(0.06·(distance + 5), max(one-kick speed, 1.5))` up in
/// 0.3 m/cycle steps to `max_speed`, the first the defenders cannot reach (a slower kick is a more
/// accurate one: the kick noise grows with the power).
pub fn best_open_shot(
    state: &MatchState,
    cfg: &SimConfig,
    side: Side,
    kicker: usize,
    max_speed: f64,
) -> Option<(Vec2, f64)> {
    let from = state.ball.pos;
    let gx = if side == Side::Left { 52.5 } else { -52.5 };
    let inset = |py: f64| (0.6 + 0.042 * Vec2::new(gx, py).distance(from)).min(1.5);
    let lo = -7.01 + inset(-7.01);
    let hi = 7.01 - inset(7.01);
    let goalie = state
        .players
        .iter()
        .find(|p| p.goalie && p.id.side != side)
        .map(|g| g.pos);
    let kp = &state.players[kicker];
    let rate = skills::kick_rate(
        cfg,
        &cfg.player_types[kp.player_type],
        kp.pos,
        kp.body,
        from,
    );
    let accel = (cfg.kick.max_power * rate).clamp(0.0, cfg.ball.accel_max);
    let mut best: Option<(f64, Vec2, f64)> = None;
    for k in 0..25 {
        let t = Vec2::new(gx, lo + (hi - lo) * k as f64 / 24.0);
        // The fastest one-kick ball speed along the course.
        let u = (t - from) * (1.0 / (t - from).length().max(1e-9));
        let v = state.ball.vel;
        let cross = v.x * u.y - v.y * u.x;
        let one_kick = if accel * accel >= cross * cross {
            v.dot(u) + (accel * accel - cross * cross).sqrt()
        } else {
            0.0
        };
        // A course closed to the fastest ball is closed to every slower one: one test for most.
        if course_blocked(state, cfg, side, from, t, max_speed) {
            continue;
        }
        let mut speed = (0.06 * ((t - from).length() + 5.0))
            .max(one_kick.max(1.5))
            .min(max_speed);
        while speed < max_speed && course_blocked(state, cfg, side, from, t, speed) {
            speed = (speed + 0.3).min(max_speed);
        }
        let dtheta = goalie.map_or(std::f64::consts::PI, |g| {
            normalize_angle((t - from).angle() - (g - from).angle()).abs()
        });
        let mut score = dtheta;
        if (t - from).length() > 8.0 {
            let e = (t.y.abs() - 4.0).max(0.0);
            score *= (-(e * e) / (2.0 * 5.51 * 5.51)).exp();
        }
        if best.is_none_or(|(s, _, _)| score > s) {
            best = Some((score, t, speed));
        }
    }
    best.map(|(_, t, v)| (t, v))
}

impl Attacker {
    /// The command for this cycle.
    pub fn command(&mut self, state: &MatchState, cfg: &SimConfig, me: usize) -> Command {
        let p = &state.players[me];
        let side = p.id.side;
        let goal = Vec2::new(if side == Side::Left { 52.5 } else { -52.5 }, 0.0);
        let ball = state.ball.pos;
        // `RoleCenterForward::execute`: kickable, unless a kickable teammate is nearer the ball.
        let my_d = p.pos.distance(ball);
        let mate_nearer = state.players.iter().enumerate().any(|(i, o)| {
            i != me
                && o.id.side == side
                && o.pos.distance(ball) <= cfg.kickable_area(&cfg.player_types[o.player_type])
                && o.pos.distance(ball) < my_d
        });
        if !skills::is_kickable(skills::Body::new(state, cfg, me)) || mate_nearer {
            return self.basic_move.command(state, cfg, me);
        }
        // `doPreprocess`'s strict shot.
        if ball.distance(goal) <= self.config.shoot_range
            && let Some((t, v)) = best_open_shot(state, cfg, side, me, self.config.shot_speed)
            && let Some((c, _)) = skills::smart_kick(skills::Body::new(state, cfg, me), t, v)
        {
            return c;
        }
        chain_action(state, cfg, me)
    }
}

/// `SampleFieldEvaluator::evaluate_state` for the ball at `ball` held by the player at
/// `holder_pos` of `me`'s team: −∞ out of the pitch, else ball x (own frame) plus
/// max(0, 40 − distance to their goal), plus 10⁶ if `FieldAnalyzer::can_shoot_from` holds at the
/// holder's position (5·10⁵ more if the holder is `me`; this is what the chain's second action, a
/// shot, is worth).
fn evaluate_state(
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    ball: Vec2,
    holder_pos: Vec2,
    is_self: bool,
) -> f64 {
    let s = if state.players[me].id.side == Side::Left {
        1.0
    } else {
        -1.0
    };
    if ball.x.abs() > 52.5 || ball.y.abs() > 34.0 {
        return f64::NEG_INFINITY;
    }
    let goal = Vec2::new(52.5 * s, 0.0);
    let mut v = ball.x * s + (40.0 - ball.distance(goal)).max(0.0);
    if skills::can_shoot_from(skills::Body::new(state, cfg, me), holder_pos, is_self) {
        v += if is_self { 1.5e6 } else { 1.0e6 };
    }
    v
}

/// One strict-check pass: kick toward `target` at `speed` (`kicks` kicks), worth `value`.
#[derive(Clone, Copy, Debug)]
struct PassPlan {
    target: Vec2,
    speed: f64,
    value: f64,
}

/// The first cycle (≤ `max_cycle`) at which an opponent reaches the ball kicked from `from` with
/// velocity `vel` (`StrictCheckPassGenerator::predictOpponentReachStep`, simplified: control
/// area — the catchable area for a goalie with the ball in its box — plus 0.15 m reached at once;
/// otherwise turns then full dashes for the distance less the control area and 0.5 m (0.2 m when
/// the receive point is beyond x = 25)), 1000 if none does.
fn opponents_reach_step(
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    from: Vec2,
    vel: Vec2,
    receive: Vec2,
    max_cycle: u32,
) -> u32 {
    let side = state.players[me].id.side;
    let s = if side == Side::Left { 1.0 } else { -1.0 };
    let margin = if receive.x * s < 25.0 { 0.5 } else { 0.2 };
    let decay = cfg.ball.decay;
    let mut best: u32 = 1000;
    for o in state.players.iter().filter(|o| o.id.side != side) {
        let ka = cfg.kickable_area(&cfg.player_types[o.player_type]);
        let (mut b, mut v) = (from, vel);
        let (mut op, mut ov) = (o.pos, o.vel);
        for c in 1..=max_cycle.min(best.saturating_sub(1)) {
            b += v;
            v *= decay;
            op += ov;
            ov *= 0.4;
            let own = b * s;
            let control = if o.goalie && own.x >= 36.0 && own.y.abs() <= 20.16 {
                1.30
            } else {
                ka
            };
            if op.distance(b) - control - 0.15 < 0.001
                || reach_point(o.pos, o.vel, o.body, b, control + margin, cfg) <= c
            {
                best = best.min(c);
                break;
            }
        }
    }
    best
}

/// `StrictCheckPassGenerator` (HFO `src/chain_action/strict_check_pass_generator.cpp`), the
/// direct and leading passes: to each teammate within 40 m and not beyond the offside line, the
/// receive point is its inertia point (direct) or one of 24 directions × 1.1, 2.2, 3.3, 4.4 m
/// around it (leading, not within 16 m of our goal); ball travel 2.2·kickable–40 m (direct) or
/// 3–40 m (leading); receive steps from max(3 (4), the ball's fastest step, the receiver's reach)
/// for 3 (4) steps, first ball speed ≤ 3 and ≥ 1 (direct; breaks the loop), arrival speed within
/// [1.0, min(2.49, ka + 1.08)] (direct) or ≤ min(2.34, ka + 1.08) (leading); the first step whose
/// ball no opponent reaches before it (`o_step > step + kicks − 1`) is the pass. Through passes are
/// left out.
fn best_pass(state: &MatchState, cfg: &SimConfig, me: usize) -> Option<PassPlan> {
    let p = &state.players[me];
    let side = p.id.side;
    let s = if side == Side::Left { 1.0 } else { -1.0 };
    let ty = &cfg.player_types[p.player_type];
    let from = state.ball.pos;
    let decay = cfg.ball.decay;
    let offside = {
        let (mut first, mut second) = (0.0f64, 0.0f64);
        for o in state.players.iter().filter(|o| o.id.side != side) {
            let x = o.pos.x * s;
            if x > second {
                second = x;
                if second > first {
                    std::mem::swap(&mut first, &mut second);
                }
            }
        }
        second.max(0.0).max((from.x + state.ball.vel.x) * s)
    };
    let rate = skills::kick_rate(cfg, ty, p.pos, p.body, from);
    let one_kick = (cfg.kick.max_power * rate).clamp(0.0, cfg.ball.accel_max);
    let ka = cfg.kickable_area(ty);
    let max_recv = ka + cfg.dash.max_dash_power * ty.dash_power_rate * ty.effort_max * 1.8;
    let mut best: Option<PassPlan> = None;
    for (j, r) in state.players.iter().enumerate() {
        if j == me || r.id.side != side || r.goalie || r.tackle_cycles > 0 {
            continue;
        }
        if r.pos.x * s > offside || r.pos.distance(from) > 40.0 {
            continue;
        }
        let rty = &cfg.player_types[r.player_type];
        let inertia = r.pos + r.vel * (1.0 / (1.0 - rty.player_decay));
        // (receive point, min step, extra steps, min ball travel, min / max arrival speed)
        let mut try_point = |point: Vec2, leading: bool| {
            let own = point * s;
            if own.x > 52.5 - 1.5 || own.x < -52.5 + 5.0 || own.y.abs() > 34.0 - 1.5 {
                return;
            }
            let dist = point.distance(from);
            let (min_step, extra, min_dist, min_recv, max_recv) = if leading {
                (4u32, 3u32, 3.0, 0.001, max_recv.min(3.0 * decay.powi(4)))
            } else {
                (3, 2, 2.2 * ka, 1.0, max_recv.min(3.0 * decay.powi(3)))
            };
            if dist < min_dist || dist > 40.0 {
                return;
            }
            let ball_step = ball_steps(3.0, dist, decay);
            let recv_step = if leading {
                reach_point(r.pos, r.vel, r.body, point, rty_kickable(cfg, r), cfg)
            } else {
                0
            };
            let start = min_step.max(ball_step).max(recv_step);
            for step in start..=start + extra {
                let first = dist * (1.0 - decay) / (1.0 - decay.powi(step as i32));
                if !leading && first < 1.0 {
                    break;
                }
                if first > 3.0 {
                    continue;
                }
                let recv_speed = first * decay.powi(step as i32);
                if recv_speed < min_recv {
                    break;
                }
                if recv_speed > max_recv {
                    continue;
                }
                let kicks = if first <= one_kick { 1 } else { 2 };
                let vel = (point - from) * (first / dist);
                let o_step =
                    opponents_reach_step(state, cfg, me, from, vel, point, step + kicks + 4);
                if o_step < step + kicks {
                    break;
                }
                let value = evaluate_state(state, cfg, me, point, point, false);
                if best.is_none_or(|b| value > b.value) {
                    best = Some(PassPlan {
                        target: point,
                        speed: first,
                        value,
                    });
                }
                break;
            }
        };
        try_point(inertia, false);
        let own_goal = Vec2::new(-52.5 * s, 0.0);
        for d in 1..=4 {
            for a in 0..24 {
                let ang = (a as f64 * 15.0).to_radians();
                let point = inertia + Vec2::new(ang.cos(), ang.sin()) * (1.1 * d as f64);
                if point.distance(own_goal) < 16.0 {
                    continue;
                }
                try_point(point, true);
            }
        }
    }
    best
}

/// The kickable area of player `r`'s type.
fn rty_kickable(cfg: &SimConfig, r: &crate::sim::state::PlayerState) -> f64 {
    cfg.kickable_area(&cfg.player_types[r.player_type])
}

/// Cycles a ball leaving at `speed` needs to travel `dist` (librcsc `ballMoveStep`), 1000 if it
/// stops short.
fn ball_steps(speed: f64, dist: f64, decay: f64) -> u32 {
    let rem = 1.0 - dist * (1.0 - decay) / speed;
    if rem <= 0.0 {
        return 1000;
    }
    (rem.ln() / decay.ln()).ceil().max(0.0) as u32
}

/// The ball is kickable next cycle (and clear of the body) if nobody kicks it now.
fn ball_stays_kickable(state: &MatchState, cfg: &SimConfig, me: usize) -> bool {
    let p = &state.players[me];
    let ty = &cfg.player_types[p.player_type];
    let b1 = state.ball.pos + state.ball.vel;
    let d1 = b1.distance(p.pos + p.vel);
    d1 > ty.player_size + cfg.ball.size + 0.05 && d1 < cfg.kickable_area(ty) - 0.15
}

/// A self pass: kick now toward `target` with the ball velocity `vel`, then run after it.
#[derive(Clone, Copy, Debug)]
struct SelfPassPlan {
    kick: Command,
    value: f64,
}

/// `SelfPassGenerator` (HFO `src/chain_action/self_pass_generator.cpp`), the long dribble: 60
/// directions (6° steps) reachable with at most one turn (only within 85° of straight ahead
/// while the ball is short of their penalty line + 5 m), then from `max_dash` (20 beyond x = 20,
/// 15 / 13 / 7 / 6 nearer our goal) down to 5 full dashes (by 2 above 10), at most 10 per
/// direction: the receive point is the player's own position after the kick cycle, the turn and
/// the dashes (not within 18 m of our goal, inside the pitch less 1 m); one kick must give the ball
/// the speed that brings it there in the same cycles (≤ 3.0 m/cycle, within the kick's
/// acceleration), and no opponent may reach the ball's path by then
/// ([`opponents_reach_step`], a simplified `checkOpponent`). Scored by `SampleFieldEvaluator`.
fn best_self_pass(state: &MatchState, cfg: &SimConfig, me: usize) -> Option<SelfPassPlan> {
    let p = &state.players[me];
    let ty = &cfg.player_types[p.player_type];
    let s = if p.id.side == Side::Left { 1.0 } else { -1.0 };
    let b0 = state.ball.pos;
    let own_ball = b0 * s;
    let max_dash: u32 = if own_ball.x < -20.0 {
        6
    } else if own_ball.x < 0.0 {
        7
    } else if own_ball.x < 10.0 {
        13
    } else if own_ball.x < 20.0 {
        15
    } else {
        20
    };
    let decay = ty.player_decay;
    let bd = cfg.ball.decay;
    let rate = skills::kick_rate(cfg, ty, p.pos, p.body, b0);
    let max_accel = (cfg.kick.max_power * rate).clamp(0.0, cfg.ball.accel_max);
    if max_accel <= 0.0 {
        return None;
    }
    let max_turn = 180.0 / (1.0 + ty.inertia_moment * p.vel.length() * decay);
    let accel =
        (cfg.dash.max_dash_power * p.effort * ty.dash_power_rate).min(cfg.player.player_accel_max);
    let own_goal = Vec2::new(-52.5 * s, 0.0);
    let mut best: Option<SelfPassPlan> = None;
    for a in 0..60 {
        let add = a as f64 * 6.0;
        let add = if add > 180.0 { add - 360.0 } else { add };
        let n_turn = u32::from(a != 0);
        if add.abs() > max_turn {
            continue;
        }
        let dir = p.body + add.to_radians();
        let own_dir = normalize_angle(dir + if s < 0.0 { std::f64::consts::PI } else { 0.0 });
        if own_ball.x < 36.0 + 5.0 && own_dir.abs().to_degrees() > 85.0 {
            continue;
        }
        let u = Vec2::from_angle(dir);
        // The player's path: the kick cycle, the turn, then the dashes.
        let mut path = [Vec2::ZERO; 23];
        let (mut pos, mut vel) = (p.pos, p.vel);
        let mut len = 0usize;
        for c in 0..(1 + n_turn + max_dash) {
            if c > n_turn {
                vel += u * accel;
                let n = vel.length();
                if n > ty.player_speed_max {
                    vel *= ty.player_speed_max / n;
                }
            }
            pos += vel;
            vel *= decay;
            path[c as usize] = pos;
            len = c as usize + 1;
        }
        let mut count = 0;
        let mut n_dash = max_dash;
        while n_dash >= 5 && count < 10 {
            let total = 1 + n_turn + n_dash;
            let recv = path[(total as usize - 1).min(len - 1)];
            let step_down = if n_dash > 10 { 2 } else { 1 };
            let ok_area = recv.x.abs() <= 52.5 - 1.0
                && recv.y.abs() <= 34.0 - 1.0
                && recv.distance(own_goal) >= 18.0;
            if ok_area {
                let dist = recv.distance(b0);
                let first = dist * (1.0 - bd) / (1.0 - bd.powi(total as i32));
                let v0 = (recv - b0) * (first / dist.max(1e-9));
                let kick = v0 - state.ball.vel;
                if first <= cfg.ball.speed_max && kick.length() <= max_accel {
                    let o = opponents_reach_step(state, cfg, me, b0, v0, recv, total);
                    if o > total {
                        count += 1;
                        let value = evaluate_state(state, cfg, me, recv, recv, true);
                        if best.is_none_or(|b| value > b.value) {
                            let power = (kick.length() / rate).min(cfg.kick.max_power);
                            best = Some(SelfPassPlan {
                                kick: Command::Kick {
                                    power: (power * 1000.0).round() / 1000.0,
                                    dir: normalize_angle(kick.angle() - p.body).to_degrees(),
                                },
                                value,
                            });
                        }
                    }
                }
            }
            n_dash -= step_down;
        }
    }
    best
}

/// agent2d's `Bhv_ChainAction` for an offense NPC with the ball (HFO `src/chain_action/`), one
/// action deep: `doTurnToForward` first (body more than 110° off (42, 0.5·y), no opponent within
/// 4 m, the ball kickable next cycle: turn toward it); then the best of the strict-check pass
/// ([`best_pass`]) and the short dribble (`ActGen_ShortDribble`, `skills::best_short_dribble`) by
/// `SampleFieldEvaluator`, and the self pass ([`best_self_pass`]), if it beats the current state's value (the best-first search starts
/// from it), else `defaultHold` (`Body_HoldBall`). The chain's second action, the shot, enters as
/// the evaluator's `can_shoot_from` bonus; the cross and the through pass are left out.
fn chain_action(state: &MatchState, cfg: &SimConfig, me: usize) -> Command {
    let p = &state.players[me];
    let ty = &cfg.player_types[p.player_type];
    let s = if p.id.side == Side::Left { 1.0 } else { -1.0 };
    let face = Vec2::new(42.0 * s, 0.5 * p.pos.y);
    let off = normalize_angle((face - p.pos).angle() - p.body).abs();
    if off > 110f64.to_radians()
        && !state
            .players
            .iter()
            .any(|o| o.id.side != p.id.side && o.pos.distance(p.pos) < 4.0)
        && ball_stays_kickable(state, cfg, me)
    {
        let deg = normalize_angle((face - p.pos).angle() - p.body).to_degrees();
        return Command::Turn {
            moment: skills::turn_moment_for(p, ty, deg),
        };
    }
    let current = evaluate_state(state, cfg, me, state.ball.pos, p.pos, true);
    let dribble = skills::best_short_dribble(skills::Body::new(state, cfg, me));
    let pass = best_pass(state, cfg, me);
    let dv = dribble.map_or(f64::NEG_INFINITY, |d| d.value);
    let pv = pass.map_or(f64::NEG_INFINITY, |q| q.value);
    let self_pass = best_self_pass(state, cfg, me);
    let sv = self_pass.map_or(f64::NEG_INFINITY, |q| q.value);
    if sv > current
        && sv > pv
        && sv > dv
        && let Some(q) = self_pass
    {
        return q.kick;
    }
    if pv > current
        && pv > dv
        && let Some(q) = pass
        && let Some((c, _)) =
            skills::smart_kick(skills::Body::new(state, cfg, me), q.target, q.speed)
    {
        return c;
    }
    if dv > current
        && let Some(d) = dribble
    {
        return d.kick;
    }
    skills::hold_ball(skills::Body::new(state, cfg, me)).unwrap_or(Command::Turn { moment: 0.0 })
}

impl Npc for Attacker {
    fn act(&mut self, state: &MatchState, cfg: &SimConfig, me: usize, _rng: &mut Rng) -> Command {
        self.command(state, cfg, me)
    }

    fn save(&self) -> Option<serde_json::Value> {
        crate::hfo::npc::save_serde(self)
    }

    fn load(&mut self, state: &serde_json::Value) -> Result<(), String> {
        crate::hfo::npc::load_serde(self, state)
    }
}

/// The HFO action that makes `to_command` send `c` again (librcsc's shaping is idempotent on
/// these: dash directions are already 45° multiples, turn moments are divided back by the inertia).
pub fn command_to_action(c: Command, state: &MatchState, cfg: &SimConfig, me: usize) -> Action {
    let p = &state.players[me];
    let ty = &cfg.player_types[p.player_type];
    match c {
        Command::Dash { power, dir } => Action::Dash {
            power,
            direction: dir,
        },
        Command::Turn { moment } => Action::Turn {
            direction: moment / (1.0 + ty.inertia_moment * p.vel.length()),
        },
        Command::Kick { power, dir } => Action::Kick {
            power,
            direction: dir,
        },
        Command::Tackle { dir } => Action::Tackle { direction: dir },
        Command::Catch { .. } => Action::Catch,
        Command::NoOp | Command::Move { .. } => Action::NoOp,
    }
}

/// `halffield eval --policy handcoded`.
impl Policy for Attacker {
    fn act(&mut self, i: &PolicyInput<'_>, _rng: &mut Rng) -> Action {
        let c = self.command(i.state, i.config, i.me);
        command_to_action(c, i.state, i.config, i.me)
    }
}
