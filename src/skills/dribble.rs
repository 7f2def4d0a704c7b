//! `Body_Dribble2008`, HFO's `ShortDribbleGenerator` and DRIBBLE / DRIBBLE_TO.

use super::*;
use crate::sim::Vec2Ext;

/// One short-dribble candidate: kick now, then `turns` turns and `dashes` dashes along `dir`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DribblePlan {
    /// Dribble direction (global, radians).
    pub dir: f64,
    /// Turn cycles after the kick.
    pub turns: u32,
    /// Full-power dashes after the turns.
    pub dashes: u32,
    /// Where the ball comes to the player (0.525 m ahead of its final position).
    pub trap: Vec2,
    /// The player's final position.
    pub self_end: Vec2,
    /// The kick to send now.
    pub kick: Command,
    /// `SampleFieldEvaluator` value of the resulting state.
    pub value: f64,
}

/// `FieldAnalyzer::can_shoot_from` (simplified sampling): within 17 m of the goal centre and some
/// direction between the posts inset by 0.5 m (11 evenly spaced samples) is at least 20° (self;
/// 15° for a teammate) clear of every opponent's hide cone (direction to its inertia final point
/// ± asin(control/dist), control 1.2 m for a goalie, the kickable area otherwise).
pub fn can_shoot_from(b: Body<'_>, pos: Vec2, is_self: bool) -> bool {
    let Body { state, cfg, me } = b;
    let s = side_sign(state.players[me].id.side);
    let goal = Vec2::new(s * HALF_LENGTH, 0.0);
    if pos.distance(goal) > 17.0 {
        return false;
    }
    let thr = if is_self { 20.0 * DEG } else { 15.0 * DEG };
    let half = GOAL_HALF_WIDTH - 0.5;
    let a1 = (Vec2::new(s * HALF_LENGTH, -half) - pos).angle();
    let a2 = (Vec2::new(s * HALF_LENGTH, half) - pos).angle();
    let width = normalize_angle(a2 - a1);
    'dirs: for k in 0..=10 {
        let dir = a1 + width * k as f64 / 10.0;
        for o in opponents(state, me) {
            let oty = ptype(cfg, o);
            let q = o.pos + o.vel * (1.0 / (1.0 - oty.player_decay));
            let dist = q.distance(pos).max(1e-6);
            let control = if o.goalie {
                cfg.catch.catchable_area_l
            } else {
                cfg.kickable_area(oty)
            };
            let cone = (control / dist).min(1.0).asin();
            let gap = normalize_angle((q - pos).angle() - dir).abs() - cone;
            if gap < thr {
                continue 'dirs;
            }
        }
        return true;
    }
    false
}

/// HFO's short-dribble generator (`hfo.md` §5.4, `npc.md` §4.4): the best of 16 directions
/// (body + 22.5°·k; not backward beyond 100° before x = 16, restricted near the own goal) × 4, 3,
/// 2 full-power dashes (power keeping stamina above the recovery threshold + 300) after ≤ 2 turns
/// (to within 10°), with the ball kicked once now to the trap point 0.525 m ahead of the player's
/// final position (inside the pitch minus 1 m; power ≤ 100, accel ≤ 2.7, speed ≤ 3; the ball
/// never overlapping the player on the way), no opponent within 20 m reaching the trap first
/// (dashes for d − 0.5·control − 0.2, turns, bonuses for x < 30 and x < 0), scored by
/// ball x + max(0, 40 − ball-to-goal distance) + 1.5·10⁶ if a shot is possible from the end point.
/// `None` when not kickable, frozen or without candidates.
pub fn best_short_dribble(b: Body<'_>) -> Option<DribblePlan> {
    let Body { state, cfg, me } = b;
    if !is_kickable(b) || is_frozen(state, me) {
        return None;
    }
    let p = &state.players[me];
    let ty = ptype(cfg, p);
    let s = side_sign(p.id.side);
    let d = ty.player_decay;
    let bd = cfg.ball.decay;
    let (b0, vb0) = (state.ball.pos, state.ball.vel);
    let rate0 = kick_rate(cfg, ty, p.pos, p.body, b0);
    if rate0 <= 0.0 {
        return None;
    }
    let a0 = max_kick_accel(cfg, rate0);
    let own = p.pos * s;
    let goal = Vec2::new(s * HALF_LENGTH, 0.0);
    let power = cfg
        .dash
        .max_dash_power
        .min((p.stamina - recover_thr_value(cfg) - 300.0).max(0.0));
    if power < 1.0 {
        return None;
    }
    let accel = (power * p.effort * ty.dash_power_rate).min(cfg.player.player_accel_max);
    let trap_ahead = ty.player_size + 0.2 * ty.kickable_margin + cfg.ball.size;
    let clear = ty.player_size + cfg.ball.size;
    let mut tables = DashTables::new();
    let mut best: Option<DribblePlan> = None;
    for k in 0..16 {
        let rel = k as f64 * 22.5 * DEG;
        let dir = normalize_angle(p.body + rel);
        let own_dir = own_angle(dir, p.id.side).abs() / DEG;
        if own.x < 16.0 && own_dir > 100.0 {
            continue;
        }
        if own.x < -36.0 && own.y.abs() < 20.0 && own_dir > 45.0 {
            continue;
        }
        // Turns after the kick cycle, to within 10° of the direction.
        let mut rem = normalize_angle(rel).abs() / DEG;
        let mut sp = p.vel.length() * d;
        let mut turns = 0u32;
        while rem > 10.0 && turns < 3 {
            rem -= max_turn_deg(cfg, ty, sp);
            sp *= d;
            turns += 1;
        }
        if turns > 2 {
            continue;
        }
        // The player's path: kick cycle, turn cycles, then 4 dashes along `dir`.
        let u = Vec2::polar(1.0, dir);
        let mut path = [Vec2::ZERO; 8];
        let (mut pos, mut vel) = (p.pos, p.vel);
        let last = 1 + turns as usize + 4;
        for (c, slot) in path.iter_mut().enumerate().take(last + 1).skip(1) {
            if c > 1 + turns as usize {
                vel += u * accel;
                let n = vel.length();
                if n > ty.player_speed_max {
                    vel *= ty.player_speed_max / n;
                }
            }
            pos += vel;
            vel *= d;
            *slot = pos;
        }
        for dashes in [4u32, 3, 2] {
            let total = 1 + turns + dashes;
            let end = path[total as usize];
            let trap = end + u * trap_ahead;
            if trap.x.abs() > HALF_LENGTH - 1.0
                || trap.y.abs() > crate::sim::field::HALF_WIDTH - 1.0
            {
                continue;
            }
            let v0 = (trap - b0) * ((1.0 - bd) / (1.0 - bd.powi(total as i32)));
            let kick = v0 - vb0;
            if v0.length() > cfg.ball.speed_max || kick.length() > a0 {
                continue;
            }
            let mut bp = b0;
            let mut bv = v0;
            let mut hits = false;
            for pc in path.iter().take(total as usize + 1).skip(1) {
                bp += bv;
                bv *= bd;
                if bp.distance(*pc) <= clear {
                    hits = true;
                    break;
                }
            }
            if hits || dribble_opponent_reaches(b, &mut tables, b0, trap, total) {
                continue;
            }
            let mut value = (trap * s).x + (40.0 - trap.distance(goal)).max(0.0);
            if can_shoot_from(b, end, true) {
                value += 1.0e6 + 5.0e5;
            }
            if best.is_none_or(|b| value > b.value) {
                best = Some(DribblePlan {
                    dir,
                    turns,
                    dashes,
                    trap,
                    self_end: end,
                    kick: kick_command(p, kick, rate0),
                    value,
                });
            }
        }
    }
    best
}

/// The short dribble's opponent check: some opponent within 20 m of the ball (and not more than
/// 4 m behind it) reaches the trap within the dribble's cycles.
fn dribble_opponent_reaches(
    b: Body<'_>,
    tables: &mut DashTables,
    ball: Vec2,
    trap: Vec2,
    total: u32,
) -> bool {
    let Body { state, cfg, me } = b;
    let s = side_sign(state.players[me].id.side);
    let trap_own = trap * s;
    let side = state.players[me].id.side;
    state.players.iter().any(|o| {
        if o.id.side == side || o.pos.distance(ball) > 20.0 || (o.pos.x - ball.x) * s < -4.0 {
            return false;
        }
        let oty = ptype(cfg, o);
        let control = if o.goalie && in_their_penalty_area(trap_own) {
            catchable_area(cfg)
        } else {
            cfg.kickable_area(oty)
        };
        let od = o.pos.distance(trap);
        let n_dash = tables
            .get(cfg, o.player_type)
            .cycles(od - 0.5 * control - 0.2);
        let n_turn = predict_turn_cycles(
            cfg,
            oty,
            o.body,
            o.vel.length(),
            od,
            (trap - o.pos).angle(),
            control,
            true,
        );
        let steps = (n_dash + n_turn + u32::from(n_turn > 0)) as i64;
        let mut bonus = 0i64;
        if trap_own.x < 30.0 {
            bonus += 1;
        }
        if trap_own.x < 0.0 {
            bonus += 1;
        }
        if o.tackle_cycles > 0 {
            bonus -= 5;
        }
        steps - bonus <= total as i64
    })
}

/// HFO's DRIBBLE (`hfo.md` §5.4): one command per cycle.
///
/// * Not kickable: if this player kicked last cycle or held the ball within the last 8 cycles
///   (the referee's last holder) and can get it back within 8 cycles, the dribble intention continues by
///   re-planning (intercept: the queued turns and dashes), status `true`; otherwise `turn 0` and
///   `false` (HFO's DRIBBLE does nothing without the ball, §5.1b).
/// * Kickable with a short-dribble candidate: first turn toward (42, 0.5·y) if the body faces more
///   than 110° away from it, no opponent is within 4 m and the ball stays kickable; else the
///   dribble kick. Status `true`.
/// * No candidate: the preprocess strict shot (≤ 30 m) if one exists, else hold the ball
///   (`false`).
pub fn dribble(b: Body<'_>) -> (Command, bool) {
    let Body { state, cfg, me } = b;
    let p = &state.players[me];
    let ty = ptype(cfg, p);
    if !is_kickable(b) {
        let mine = p.flags.kicked
            || (state.referee.holder == Holder::Player(p.id) && state.referee.untouched <= 8);
        let soon = || {
            InterceptTable::compute(b, false)
                .first()
                .is_some_and(|e| e.cycle <= 8)
        };
        if mine
            && soon()
            && let Some(c) = intercept(b)
        {
            return (c, true);
        }
        return (Command::Turn { moment: 0.0 }, false);
    }
    if let Some(plan) = best_short_dribble(b) {
        let s = side_sign(p.id.side);
        let face = Vec2::new(s * 42.0, 0.5 * p.pos.y);
        let off = normalize_angle((face - p.pos).angle() - p.body).abs();
        if off > 110.0 * DEG
            && !opponents(state, me).any(|o| o.pos.distance(p.pos) < 4.0)
            && ball_stays_kickable(b)
        {
            return (turn_to_point(p, ty, face), true);
        }
        return (plan.kick, true);
    }
    if let Some(r) = best_shot_course(b, true)
        .and_then(|c| smart_kick_with(b, c.target, c.speed, 0.99 * c.speed, 3))
    {
        return r;
    }
    (hold_ball(b).unwrap_or(Command::Turn { moment: 0.0 }), false)
}

/// The ball is kickable next cycle (and clear of the body) if nobody kicks it now.
fn ball_stays_kickable(b: Body<'_>) -> bool {
    let Body { state, cfg, me } = b;
    let p = &state.players[me];
    let ty = ptype(cfg, p);
    let b1 = state.ball.pos + state.ball.vel;
    let d1 = b1.distance(p.pos + p.vel);
    d1 > ty.player_size + cfg.ball.size + 0.05
        && d1 < cfg.kickable_area(ty) - KICKABLE_BUFFER - 0.05
}

/// DRIBBLE_TO: `Body_Dribble2008(target, dist_thr 1.0, dash power 100, 2 dashes, dodge)`
/// (simplified, `hfo.md` §5.3). Returns the command and the behaviour result.
///
/// * Not kickable: INTERCEPT.
/// * An opponent within 4 m ahead (within 60° of the target direction) and near the line: aim 45°
///   away from it (dodge).
/// * Within 1 m of the target: hold the ball.
/// * Body off the target direction by more than max(15°, asin(1/dist)): turn if the ball stays
///   kickable next cycle, else hold it first.
/// * A full dash keeps the ball kickable (and clear of the body): dash.
/// * Otherwise kick the ball to 0.525 m ahead of where the player will be after this kick and two
///   full dashes along the body (through Body_SmartKick when one kick cannot do it).
pub fn dribble_to(b: Body<'_>, target: Vec2) -> (Command, bool) {
    let Body { state, cfg, me } = b;
    if !is_kickable(b) {
        return match intercept(b) {
            Some(c) => (c, true),
            None => (Command::Turn { moment: 0.0 }, false),
        };
    }
    let p = &state.players[me];
    let ty = ptype(cfg, p);
    let mut rel = target - p.pos;
    let dist = rel.length();
    if !target.is_finite() || dist < 1.0 {
        return (
            hold_ball_facing(b, target).unwrap_or(Command::Turn { moment: 0.0 }),
            true,
        );
    }
    // Dodge an opponent in the way.
    let dir = rel.angle();
    if let Some(o) = opponents(state, me)
        .filter(|o| {
            let v = o.pos - p.pos;
            v.length() < 4.0f64.min(dist) && normalize_angle(v.angle() - dir).abs() < 60.0 * DEG
        })
        .min_by(|a, b| {
            a.pos
                .distance_squared(p.pos)
                .total_cmp(&b.pos.distance_squared(p.pos))
        })
    {
        let side = normalize_angle((o.pos - p.pos).angle() - dir);
        let dodge = if side > 0.0 { -45.0 * DEG } else { 45.0 * DEG };
        rel = Vec2::polar(dist.min(5.0), dir + dodge);
    }
    let dir = rel.angle();
    let off = normalize_angle(dir - p.body) / DEG;
    let thr = (1.0 / dist.max(1.0)).asin().max(15.0 * DEG) / DEG;
    if off.abs() > thr {
        if ball_stays_kickable(b) {
            return (turn_command(p, ty, off), true);
        }
        return (
            hold_ball_facing(b, p.pos + rel).unwrap_or(Command::Turn { moment: 0.0 }),
            true,
        );
    }
    let d = ty.player_decay;
    let bd = cfg.ball.decay;
    let clear = ty.player_size + cfg.ball.size + 0.05;
    let keep = cfg.kickable_area(ty) - KICKABLE_BUFFER - 0.1;
    let body_u = Vec2::polar(1.0, p.body);
    let power = safety_dash_power(p, cfg, 100.0);
    let accel = (power * p.effort * ty.dash_power_rate).min(cfg.player.player_accel_max);
    // One dash that keeps the ball?
    let mut v1 = p.vel + body_u * accel;
    if v1.length() > ty.player_speed_max {
        v1 = v1 * (ty.player_speed_max / v1.length());
    }
    let p1 = p.pos + v1;
    let b1 = state.ball.pos + state.ball.vel;
    let d1 = b1.distance(p1);
    if power >= 1.0 && d1 > clear && d1 < keep && (b1 - p1).dot(body_u) > 0.0 {
        return (dash_command(b, power, 0.0), true);
    }
    // Kick – dash – dash.
    let mut pos = p.pos + p.vel;
    let mut vel = p.vel * d;
    for _ in 0..2 {
        vel += body_u * accel;
        if vel.length() > ty.player_speed_max {
            vel = vel * (ty.player_speed_max / vel.length());
        }
        pos += vel;
        vel *= d;
    }
    let trap = pos + body_u * (ty.player_size + 0.2 * ty.kickable_margin + cfg.ball.size);
    let v0 = (trap - state.ball.pos) * ((1.0 - bd) / (1.0 - bd.powi(3)));
    match smart_kick_with(b, trap, v0.length(), 0.95 * v0.length(), 3) {
        Some(r) => r,
        None => (Command::Turn { moment: 0.0 }, false),
    }
}
