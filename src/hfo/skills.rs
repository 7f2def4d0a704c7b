//! Player skills: go to point, intercept, smart kick, dribble, shoot-target search.
//!
//! # How it works
//! Each skill reads the world like a full-state player would (exact positions and velocities of
//! every object) and returns the one body command to send this cycle, plus whether the behaviour
//! considers itself successful (HFO's "last action status"). Skills re-plan every cycle; multi-step
//! plans (a multi-kick, a kick-dash-dash dribble) are therefore executed one command at a time.
//!
//! They follow librcsc's behaviours (`Body_GoToPoint2010`, `Body_Intercept2009`,
//! `Body_SmartKick`, `Body_Dribble2008`, HFO's shoot generator) in their decisions, in simplified
//! form: the differences are listed on each function. The HFO actions of [`crate::hfo::actions`]
//! and the scripted players reuse them.

use std::f64::consts::PI;

use crate::sim::Command;
use crate::sim::config::{PlayerType, SimConfig};
use crate::sim::field::{GOAL_HALF_WIDTH, HALF_LENGTH};
use crate::sim::state::{MatchState, PlayerState, Vec2, normalize_angle};

/// librcsc's safety buffer on the kickable area for a full-state player (kickable_area − 0.055).
pub const KICKABLE_BUFFER: f64 = 0.055;

/// The player type of player `me`.
#[inline]
fn ptype<'a>(cfg: &'a SimConfig, p: &PlayerState) -> &'a PlayerType {
    &cfg.player_types[p.player_type]
}

/// librcsc's `isKickable` for a full-state player: ball within kickable_area − 0.055 (1.03 m).
#[inline]
pub fn is_kickable(state: &MatchState, cfg: &SimConfig, me: usize) -> bool {
    let p = &state.players[me];
    let ka = cfg.kickable_area(ptype(cfg, p)) - KICKABLE_BUFFER;
    p.pos.dist2(state.ball.pos) <= ka * ka
}

/// `true` while a tackle freezes the player (body commands are refused).
#[inline]
pub fn is_frozen(state: &MatchState, me: usize) -> bool {
    state.players[me].tackle_cycles > 0
}

/// The turn moment librcsc sends for a desired actual turn `deg` (degrees): `deg·(1 + inertia·|v|)`
/// clamped to ±180 and rounded to 0.001.
pub fn turn_moment_for(p: &PlayerState, ty: &PlayerType, deg: f64) -> f64 {
    let m = (deg * (1.0 + ty.inertia_moment * p.vel.norm())).clamp(-180.0, 180.0);
    (m * 1000.0).round() / 1000.0
}

/// Where a coasting object ends up after `n` cycles: `pos + vel·(1 − decayⁿ)/(1 − decay)`.
#[inline]
pub fn inertia_point(pos: Vec2, vel: Vec2, decay: f64, n: u32) -> Vec2 {
    pos + vel * ((1.0 - decay.powi(n as i32)) / (1.0 - decay))
}

/// Body_GoToPoint (simplified): turn toward the target if it is off by more than
/// max(15°, asin(dist_thr/dist)), otherwise dash along the body with the power needed to reach the
/// target in about one cycle, at most `max_power`. Returns `None` when already within `dist_thr`
/// (librcsc then sends a dummy `turn 0` and reports failure). No omni-dash or back-dash mode.
pub fn go_to_point(
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    target: Vec2,
    dist_thr: f64,
    max_power: f64,
) -> Option<Command> {
    let p = &state.players[me];
    let ty = ptype(cfg, p);
    let inertia = inertia_point(p.pos, p.vel, ty.player_decay, 100);
    let rel = target - inertia;
    let dist = rel.norm();
    if dist < dist_thr || max_power < 0.1 {
        return None;
    }
    let needed = normalize_angle(rel.angle() - p.body).to_degrees();
    let thr = 15f64.max((dist_thr / dist).min(1.0).asin().to_degrees());
    if needed.abs() > thr {
        return Some(Command::Turn {
            moment: turn_moment_for(p, ty, needed),
        });
    }
    // Accelerate so the next displacement covers the distance (capped at the speed limit).
    let along = Vec2::polar(1.0, p.body);
    let want_speed = (target - p.pos)
        .dot(along)
        .min(ty.player_speed_max)
        .max(0.0);
    let cur = p.vel.dot(along);
    let accel = (want_speed - cur).max(0.0);
    let power = (accel / (p.effort * ty.dash_power_rate)).min(max_power);
    if power < 1.0 {
        return None;
    }
    Some(Command::Dash {
        power: (power * 1000.0).round() / 1000.0,
        dir: 0.0,
    })
}

/// Cycles a player needs to reach `target` (turn if needed, then run at full speed), a crude version
/// of librcsc's intercept table: one turn cycle when the target is off by more than 15°, then
/// distance/terminal-speed cycles.
pub fn reach_cycles(p: &PlayerState, ty: &PlayerType, target: Vec2, margin: f64) -> u32 {
    let rel = target - p.pos;
    let dist = (rel.norm() - margin).max(0.0);
    if dist <= 0.0 {
        return 0;
    }
    let off = normalize_angle(rel.angle() - p.body).abs().to_degrees();
    let turns = if off > 15.0 { 1 } else { 0 };
    let speed =
        (100.0 * ty.dash_power_rate * p.effort / (1.0 - ty.player_decay)).min(ty.player_speed_max);
    turns + (dist / speed).ceil() as u32
}

/// Body_Intercept (simplified): predict the ball for up to 100 cycles, pick the first cycle at which
/// this player can be there, and go to that point. When nothing is reachable, go to the ball's
/// resting point. Returns `None` when the ball is already kickable.
pub fn intercept(state: &MatchState, cfg: &SimConfig, me: usize) -> Option<Command> {
    if is_kickable(state, cfg, me) {
        return None;
    }
    let p = &state.players[me];
    let ty = ptype(cfg, p);
    let margin = cfg.kickable_area(ty) - KICKABLE_BUFFER - 0.2;
    let (mut bp, mut bv) = (state.ball.pos, state.ball.vel);
    let mut target = None;
    for n in 1..=100u32 {
        bp += bv;
        bv = bv * cfg.ball.decay;
        if reach_cycles(p, ty, bp, margin) <= n {
            target = Some(bp);
            break;
        }
    }
    let target = target
        .unwrap_or_else(|| inertia_point(state.ball.pos, state.ball.vel, cfg.ball.decay, 100));
    go_to_point(state, cfg, me, target, margin.max(0.3), 100.0)
        .or_else(|| go_to_point(state, cfg, me, state.ball.pos, 0.3, 100.0))
}

/// The kick that gives the ball velocity `want` after this cycle, if one kick can do it:
/// `Kick(power, dir)` with the power and direction librcsc would send (power ≤ 100).
/// Returns the best single kick toward `want`'s direction and whether it reaches the speed.
pub fn kick_for_velocity(
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    want: Vec2,
) -> (Command, f64) {
    let p = &state.players[me];
    let ty = ptype(cfg, p);
    let rel = state.ball.pos - p.pos;
    let dir_diff = normalize_angle(rel.angle() - p.body).abs();
    let dist_ball = rel.norm() - ty.player_size - cfg.ball.size;
    let rate =
        ty.kick_power_rate * (1.0 - 0.25 * dir_diff / PI - 0.25 * dist_ball / ty.kickable_margin);
    let max_accel = (100.0 * rate).min(cfg.ball.accel_max);
    let vb = state.ball.vel;
    let need = want - vb;
    if need.norm() <= max_accel {
        let power = (need.norm() / rate).min(100.0);
        let dir = normalize_angle(need.angle() - p.body).to_degrees();
        return (
            Command::Kick {
                power: round3(power),
                dir: round3(dir),
            },
            want.norm(),
        );
    }
    // Fastest ball velocity along want's direction reachable with |a| ≤ max_accel.
    let u = if want.norm() > 0.0 {
        want * (1.0 / want.norm())
    } else {
        Vec2::polar(1.0, p.body)
    };
    let uv = u.dot(vb);
    let disc = max_accel * max_accel - vb.norm2() + uv * uv;
    if disc < 0.0 {
        // Cannot even point the ball that way: stop it as much as possible.
        let a = -vb * (max_accel / vb.norm().max(1e-9));
        let dir = normalize_angle(a.angle() - p.body).to_degrees();
        return (
            Command::Kick {
                power: 100.0,
                dir: round3(dir),
            },
            0.0,
        );
    }
    let s = (uv + disc.sqrt()).min(cfg.ball.speed_max);
    let a = u * s - vb;
    let power = (a.norm() / rate).min(100.0);
    let dir = normalize_angle(a.angle() - p.body).to_degrees();
    (
        Command::Kick {
            power: round3(power),
            dir: round3(dir),
        },
        s,
    )
}

#[inline]
fn round3(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

/// Body_SmartKick (one kick per cycle): kick toward `target` so the ball leaves at `speed`
/// (capped at 3.0). Succeeds when this kick alone reaches at least `0.99·speed`; otherwise it still
/// kicks the fastest ball it can in that direction (librcsc would plan up to 3 kicks; this is the
/// documented simplification). `None` if the ball is not kickable.
pub fn smart_kick(
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    target: Vec2,
    speed: f64,
) -> Option<(Command, bool)> {
    if !is_kickable(state, cfg, me) {
        return None;
    }
    let speed = speed.clamp(0.0, cfg.ball.speed_max);
    let dir = target - state.ball.pos;
    let want = if dir.norm() > 0.0 {
        dir * (speed / dir.norm())
    } else {
        Vec2::ZERO
    };
    let (cmd, got) = kick_for_velocity(state, cfg, me, want);
    Some((cmd, got >= 0.99 * speed))
}

/// Stops the ball near the body (hold).
pub fn hold_ball(state: &MatchState, cfg: &SimConfig, me: usize) -> Option<Command> {
    if !is_kickable(state, cfg, me) {
        return None;
    }
    Some(kick_for_velocity(state, cfg, me, Vec2::ZERO).0)
}

/// The shot target HFO's shoot generator would pick, simplified: 25 targets between the posts
/// (inset as in `shoot_generator.cpp`), each scored by its angular clearance from every opponent
/// between the ball and the goal line; the best-clear target wins, ties to the one nearest the
/// goal centre. Returns the target.
pub fn best_shot_target(state: &MatchState, from: Vec2, my_side_left: bool) -> Vec2 {
    let sign = if my_side_left { 1.0 } else { -1.0 };
    let gx = sign * HALF_LENGTH;
    let inset = |p: Vec2| (0.6 + 0.042 * p.dist(from)).min(1.5);
    let lo = -GOAL_HALF_WIDTH + inset(Vec2::new(gx, -GOAL_HALF_WIDTH));
    let hi = GOAL_HALF_WIDTH - inset(Vec2::new(gx, GOAL_HALF_WIDTH));
    let mut best = (f64::NEG_INFINITY, Vec2::new(gx, 0.0));
    for k in 0..25 {
        let y = lo + (hi - lo) * k as f64 / 24.0;
        let t = Vec2::new(gx, y);
        let dir = (t - from).angle();
        let mut clearance = PI;
        for o in &state.players {
            let is_opp = (o.id.side == crate::sim::Side::Right) == my_side_left;
            if !is_opp || (o.pos.x - from.x) * sign < -1.0 {
                continue;
            }
            let c = normalize_angle((o.pos - from).angle() - dir).abs();
            clearance = clearance.min(c);
        }
        let score = clearance - 1e-3 * y.abs();
        if score > best.0 {
            best = (score, t);
        }
    }
    best.1
}

/// Dribble toward `target` (Body_Dribble2008, simplified): not kickable → intercept; within 1 m of
/// the target → hold; body off by more than 30° → turn; otherwise kick the ball ahead so that it
/// rolls about 2.6 m (where the player will be after one kick and two dashes) along the target line.
pub fn dribble_to(state: &MatchState, cfg: &SimConfig, me: usize, target: Vec2) -> (Command, bool) {
    if !is_kickable(state, cfg, me) {
        return (
            intercept(state, cfg, me).unwrap_or(Command::Turn { moment: 0.0 }),
            true,
        );
    }
    let p = &state.players[me];
    let ty = ptype(cfg, p);
    let rel = target - p.pos;
    if rel.norm() < 1.0 {
        return (hold_ball(state, cfg, me).unwrap_or_default(), true);
    }
    let off = normalize_angle(rel.angle() - p.body).to_degrees();
    if off.abs() > 30.0 {
        // Keep the ball while turning: hold it if it moves, else turn.
        if state.ball.vel.norm() > 0.1 {
            return (hold_ball(state, cfg, me).unwrap_or_default(), true);
        }
        return (
            Command::Turn {
                moment: turn_moment_for(p, ty, off),
            },
            true,
        );
    }
    let ahead = p.pos + Vec2::polar(2.6, rel.angle());
    let travel = ahead - state.ball.pos;
    let n = 3; // one kick + two dashes
    let speed = travel.norm() * (1.0 - cfg.ball.decay) / (1.0 - cfg.ball.decay.powi(n));
    match smart_kick(state, cfg, me, ahead, speed) {
        Some((c, ok)) => (c, ok),
        None => (Command::NoOp, false),
    }
}
