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
    if !may_shoot_from(b, pos) {
        return false;
    }
    let thr = if is_self { 20.0 * DEG } else { 15.0 * DEG };
    let half = GOAL_HALF_WIDTH - 0.5;
    let a1 = (Vec2::new(s * HALF_LENGTH, -half) - pos).angle();
    let a2 = (Vec2::new(s * HALF_LENGTH, half) - pos).angle();
    let width = normalize_angle(a2 - a1);
    // An opponent's hide cone (the direction to its inertia final point and the cone's half
    // width) depends on `pos` and the opponent only, not on the sampled direction: it is computed
    // the first time a direction reaches that opponent and reused by the later directions (the
    // same values tested in the same order, so the same answer, with one atan2 and one asin per
    // opponent instead of per opponent and direction).
    let cone_of = |o: &PlayerState| {
        let oty = ptype(cfg, o);
        let q = inertia_final_point(o.pos, o.vel, oty.player_decay);
        let dist = q.distance(pos).max(1e-6);
        let control = if o.goalie {
            cfg.catch.catchable_area_l
        } else {
            cfg.kickable_area(oty)
        };
        ((q - pos).angle(), (control / dist).min(1.0).asin())
    };
    let mut cones = [(0.0f64, 0.0f64); CAN_SHOOT_CACHED];
    let mut known = 0usize;
    'dirs: for k in 0..=10 {
        let dir = a1 + width * k as f64 / 10.0;
        for (j, o) in opponents(state, me).enumerate() {
            let (angle, cone) = if j < known {
                cones[j]
            } else if j < CAN_SHOOT_CACHED {
                cones[j] = cone_of(o);
                known = j + 1;
                cones[j]
            } else {
                cone_of(o)
            };
            let gap = normalize_angle(angle - dir).abs() - cone;
            if gap < thr {
                continue 'dirs;
            }
        }
        return true;
    }
    false
}

/// Opponents whose hide cones [`can_shoot_from`] keeps between its directions (a team has at
/// most 11 players; any beyond are recomputed per direction).
const CAN_SHOOT_CACHED: usize = 11;

/// The distance test of [`can_shoot_from`]: `pos` is within 17 m of their goal centre. Where
/// it fails, `can_shoot_from` is `false` without looking at the opponents.
pub fn may_shoot_from(b: Body<'_>, pos: Vec2) -> bool {
    let s = side_sign(b.state.players[b.me].id.side);
    let goal = Vec2::new(s * HALF_LENGTH, 0.0);
    !(pos.distance(goal) > 17.0)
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
    best_short_dribble_on_beliefs(b, &[])
}

/// [`best_short_dribble`] on a perceived state whose players were last seen `ages[i]` cycles ago
/// (librcsc's `posCount`; missing entries are 0): `ShortDribbleGenerator::checkOpponent` counts an
/// opponent unseen for `n` cycles as up to `n` steps nearer (at most 8 when it is ahead of the
/// ball along the dribble, 4 otherwise) and, when its body was not seen last cycle, as needing
/// one turn.
pub fn best_short_dribble_on_beliefs(b: Body<'_>, ages: &[u32]) -> Option<DribblePlan> {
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
    let mut tables = ReachCache::new();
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
            if hits || dribble_opponent_reaches(b, ages, &mut tables, b0, trap, total) {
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
    ages: &[u32],
    tables: &mut ReachCache,
    ball: Vec2,
    trap: Vec2,
    total: u32,
) -> bool {
    let Body { state, cfg, me } = b;
    let s = side_sign(state.players[me].id.side);
    let trap_own = trap * s;
    let side = state.players[me].id.side;
    let along = Vec2::from_angle(-(trap - ball).angle());
    state.players.iter().enumerate().any(|(i, o)| {
        if o.id.side == side || o.pos.distance(ball) > 20.0 || (o.pos.x - ball.x) * s < -4.0 {
            return false;
        }
        let age = ages.get(i).copied().unwrap_or(0);
        let oty = ptype(cfg, o);
        let control = if o.goalie && in_their_penalty_area(trap_own) {
            catchable_area(cfg)
        } else {
            cfg.kickable_area(oty)
        };
        let od = o.pos.distance(trap);
        let n_dash = tables
            .get(cfg, o.player_type)
            .dash_cycles(od - 0.5 * control - 0.2);
        let n_turn = if age > 1 {
            1
        } else {
            predict_turn_cycles(
                cfg,
                oty,
                o.body,
                o.vel.length(),
                od,
                (trap - o.pos).angle(),
                control,
                true,
            )
        };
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
        let ahead = (o.pos - ball).rotate(along).x > 0.5;
        bonus += i64::from(age.min(if ahead { 8 } else { 4 }));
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

/// DRIBBLE_TO: librcsc's `Body_Dribble2008(target, dist_thr 1.0, dash power 100, dash_count 2,
/// dodge on)` (`rcsc/action/body_dribble2008.cpp`, `execute` → `doAction`), as HFO's agent calls
/// it every cycle (`agent.cpp`, `DRIBBLE_TO`: the intention it registers is never run, because
/// the agent calls the body behaviour directly each cycle, not `doIntention`). Returns the
/// command and the behaviour result.
///
/// * Not kickable: INTERCEPT (`Body_Intercept`).
/// * An opponent within 4 m ahead (within 60° of the target direction): aim 45° away from it
///   (simplified `doDodge`).
/// * The player's inertia final point within 1 m of the target: hold the ball.
/// * Body off the target direction (from the inertia final point) by more than
///   max(15°, atan(1/dist)) (`doTurn`): turn if the ball stays kickable next cycle
///   (`doTurnOnly`), else hold it first (librcsc tries `doKickTurnsDash`, a kick before the turn,
///   instead; not modelled).
/// * `canKickAfterDash`: one dash at the (speed-capped) power keeps the ball kickable → dash.
///   This is what makes HFO's dribble mostly `(dash 100)`.
/// * `doKickDashesWithBall` ([`keep_dribble_kick`]): a kick that keeps the ball kickable through
///   as many of the next (up to 12) full dashes as possible.
/// * Otherwise (`doKickDashes`, simplified): kick the ball to 0.525 m ahead of where the player
///   will be after this kick and two full dashes along the body (through Body_SmartKick when one
///   kick cannot do it).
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
    let d = ty.player_decay;
    // `inertiaFinalPoint`: where the player coasts to.
    let final_pos = inertia_final_point(p.pos, p.vel, d);
    let mut rel = target - final_pos;
    let dist = rel.length();
    if !target.is_finite() || dist < 1.0 {
        return (
            hold_ball_facing(b, target).unwrap_or(Command::Turn { moment: 0.0 }),
            true,
        );
    }
    // Dodge an opponent in the way.
    let dir = (target - p.pos).angle();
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
    let thr = (1.0f64).atan2(dist).max(15.0 * DEG) / DEG;
    if off.abs() >= thr {
        if ball_stays_kickable(b) {
            return (turn_command(p, ty, off), true);
        }
        return (
            hold_ball_facing(b, p.pos + rel).unwrap_or(Command::Turn { moment: 0.0 }),
            true,
        );
    }
    let power = safety_dash_power(p, cfg, 100.0);
    if power >= 1.0 {
        if let Some(used) = can_kick_after_dash(b, power) {
            return (dash_command(b, used, 0.0), true);
        }
        if let Some(kick) = keep_dribble_kick(b, power, 2) {
            return (kick, true);
        }
    }
    let bd = cfg.ball.decay;
    let body_u = Vec2::polar(1.0, p.body);
    let accel = (power * p.effort * ty.dash_power_rate).min(cfg.player.player_accel_max);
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

/// librcsc's `PlayerType::normalizeAccel`: the dash acceleration magnitude along `angle` cut so
/// that the next speed does not exceed the type's maximum (with librcsc's 1e-4 tolerance on the
/// squared speed).
fn normalize_accel(ty: &PlayerType, vel: Vec2, angle: f64, accel: f64) -> f64 {
    let next = vel + Vec2::polar(accel, angle);
    let max2 = ty.player_speed_max * ty.player_speed_max;
    if next.length_squared() > max2 + 0.0001 {
        let (s, c) = angle.sin_cos();
        // `vel` rotated by −angle.
        let rx = vel.x * c + vel.y * s;
        let ry = -vel.x * s + vel.y * c;
        (max2 - ry * ry).max(0.0).sqrt() - rx
    } else {
        accel
    }
}

/// `Body_Dribble2008::canKickAfterDash`: the power of a forward dash after which the ball (moving
/// freely) is still kickable, or `None`. The dash power is cut by `normalizeAccel`; the ball must
/// then lie within 150° of the dash direction, closer than kickable_area − noise − 0.2 and farther
/// than the player's and ball's radii + noise (noise = half the movement noise of both), the next
/// ball inside the pitch less 0.2 m, and no opponent (within 8 m) able to tackle it (success
/// probability above 0.6) or to reach it with one full dash. librcsc first asks whether an opponent reaches the
/// ball within one cycle (`opponentReachCycle() <= 1`); that is approximated here by an opponent
/// whose next position is within its control area + one full dash of the next ball.
pub fn can_kick_after_dash(b: Body<'_>, power: f64) -> Option<f64> {
    let Body { state, cfg, me } = b;
    let p = &state.players[me];
    let ty = ptype(cfg, p);
    let ball_next = state.ball.pos + state.ball.vel;
    if ball_next.x.abs() > HALF_LENGTH - 0.2
        || ball_next.y.abs() > crate::sim::field::HALF_WIDTH - 0.2
    {
        return None;
    }
    let s = side_sign(p.id.side);
    let in_penalty = |q: Vec2| in_their_penalty_area(q * s);
    for o in opponents(state, me) {
        let oty = ptype(cfg, o);
        let control = if o.goalie && in_penalty(o.pos) && in_penalty(ball_next) {
            catchable_area(cfg)
        } else {
            cfg.kickable_area(oty)
        };
        let one_dash = cfg.dash.max_dash_power * oty.dash_power_rate * oty.effort_max;
        if (o.pos + o.vel).distance(ball_next) < control + one_dash {
            return None;
        }
    }
    let angle = if power < 0.0 { p.body + PI } else { p.body };
    let max_accel = power.abs() * ty.dash_power_rate * p.effort;
    let accel = normalize_accel(ty, p.vel, angle, max_accel);
    let used = if accel < max_accel && max_accel > 0.0 {
        power * accel / max_accel
    } else {
        power
    };
    let my_vel = p.vel + Vec2::polar(accel, angle);
    let my_pos = p.pos + my_vel;
    let ball_dist = my_pos.distance(ball_next);
    let noise =
        my_vel.length() * cfg.player_rand() * 0.5 + state.ball.vel.length() * cfg.ball_rand() * 0.5;
    let ka = cfg.kickable_area(ty);
    if !(normalize_angle((ball_next - my_pos).angle() - angle).abs() < 150.0 * DEG
        && ball_dist < ka - noise - 0.2
        && ball_dist - noise > ty.player_size + cfg.ball.size)
    {
        return None;
    }
    for o in opponents(state, me) {
        if o.pos.distance(p.pos) > 8.0 || o.tackle_cycles > 0 {
            continue;
        }
        let oty = ptype(cfg, o);
        let control = if o.goalie && in_penalty(o.pos) && in_penalty(ball_next) {
            catchable_area(cfg)
        } else {
            cfg.kickable_area(oty)
        };
        let opp_next = o.pos + o.vel;
        let (sn, cs) = o.body.sin_cos();
        let v = ball_next - opp_next;
        let (rx, ry) = (v.x * cs + v.y * sn, -v.x * sn + v.y * cs);
        let tackle_dist = if rx > 0.0 {
            cfg.tackle.tackle_dist
        } else {
            cfg.tackle.tackle_back_dist
        };
        if tackle_dist > 1e-5 {
            let e = cfg.tackle.tackle_exponent;
            let fail =
                (rx.abs() / tackle_dist).powf(e) + (ry.abs() / cfg.tackle.tackle_width).powf(e);
            if fail < 1.0 && 1.0 - fail > 0.6 {
                return None;
            }
        }
        let max_accel = cfg.dash.max_dash_power * oty.dash_power_rate * oty.effort_max;
        let r = Vec2::new(rx, ry);
        if ry.abs() < control + 0.1
            && (rx.abs() < max_accel
                || (r + Vec2::new(max_accel, 0.0)).length() < control + 0.1
                || (r - Vec2::new(max_accel, 0.0)).length() < control + 0.1)
        {
            return None;
        }
        if ry.abs() < cfg.tackle.tackle_width
            && rx > 0.0
            && rx - max_accel < cfg.tackle.tackle_dist + 0.1
        {
            return None;
        }
    }
    Some(used)
}

/// The keep-dribble search's horizon: `doKickDashesWithBall` simulates max(12, dash_count) dashes.
const KEEP_DRIBBLE_DASHES: usize = 12;

/// `Body_Dribble2008::doKickDashesWithBall`: the kick after which the ball stays under control
/// for the most of the next full-power dashes along the body.
///
/// The player's path is simulated for the kick cycle and 12 dashes (`createSelfCache`: dash power
/// limited to the stamina above the recovery threshold + 300, speed-capped by `normalizeAccel`;
/// stamina recovers by recovery·stamina_inc_max a cycle). The ball's position after the kick is
/// sampled on 10 rings around the player's position after the kick (0.535 m to
/// kickable_area + 0.2), every 0.1 m of arc over ±120° of the dash direction (±80° on the
/// outer rings), and each sample is followed (`simulateKickDashes`) while the ball stays inside
/// the pitch less 0.2 m, clear of the body, within kickable_area − 0.2 (− 0.25 on the last
/// requested dash when in front), not too far in front or to the side, and out of every
/// opponent's reach (`existKickableOpponent`: default kickable area + 0.2, the catchable area for
/// a goalie in its penalty area). The kick must be possible (speed ≤ ball_speed_max, accel ≤
/// ball_accel_max and ≤ kick rate·max power). The best sample has the most dashes, then (both
/// opponents more than 5 m away) the farthest ball travel along the dash, else the largest
/// opponent distance; the first such sample wins ties. `None` without a sample.
pub fn keep_dribble_kick(b: Body<'_>, dash_power: f64, dash_count: usize) -> Option<Command> {
    let Body { state, cfg, me } = b;
    let p = &state.players[me];
    let ty = ptype(cfg, p);
    let d = ty.player_decay;
    let n = KEEP_DRIBBLE_DASHES.max(dash_count);
    let accel_angle = if dash_power > 0.0 {
        p.body
    } else {
        p.body + PI
    };
    // createSelfCache.
    let mut path = [Vec2::ZERO; KEEP_DRIBBLE_DASHES + 1];
    let n = n.min(KEEP_DRIBBLE_DASHES);
    let mut pos = p.pos + p.vel;
    let mut vel = p.vel * d;
    path[0] = pos;
    let thr = recover_thr_value(cfg);
    let inc = p.recovery * ty.stamina_inc_max;
    let mut stamina = (p.stamina + inc).min(cfg.stamina.stamina_max);
    for slot in path.iter_mut().take(n + 1).skip(1) {
        let available = (stamina - thr - 300.0).max(0.0);
        let consumed = if dash_power > 0.0 {
            dash_power
        } else {
            -2.0 * dash_power
        }
        .min(available);
        let mut used = if dash_power > 0.0 {
            consumed
        } else {
            -0.5 * consumed
        };
        let max_accel = used.abs() * ty.dash_power_rate * p.effort;
        let accel = normalize_accel(ty, vel, accel_angle, max_accel);
        if accel < max_accel && max_accel > 0.0 {
            used *= accel / max_accel;
        }
        vel += Vec2::polar(used.abs() * p.effort * ty.dash_power_rate, accel_angle);
        pos += vel;
        *slot = pos;
        vel *= d;
        stamina = (stamina - if used > 0.0 { used } else { -2.0 * used } + inc)
            .min(cfg.stamina.stamina_max);
    }
    let path = &path[..n + 1];
    let ka = cfg.kickable_area(ty);
    let rate = kick_rate(cfg, ty, p.pos, p.body, state.ball.pos);
    if rate <= 0.0 {
        return None;
    }
    const DIST_DIVS: usize = 10;
    let opps = KeepOpponents::new(state, me);
    let max_dist = ka + 0.2;
    let first_dist = ty.player_size + cfg.ball.size + 0.15;
    let dist_step = (max_dist - first_dist) / (DIST_DIVS - 1) as f64;
    // (dash count, forward travel, min opponent distance, first ball velocity)
    let mut best: Option<(usize, f64, f64, Vec2)> = None;
    let mut ring = first_dist;
    for _ in 0..DIST_DIVS {
        let step_deg = (0.1 * 360.0) / (2.0 * ring * PI);
        let range = if ring < ka - 0.1 { 240.0 } else { 160.0 };
        let divs = (range / step_deg).ceil() as usize + 1;
        let mut a = accel_angle / DEG - step_deg * (divs / 2) as f64;
        for _ in 0..divs {
            let first_pos = path[0] + Vec2::polar(ring, a * DEG);
            let first_vel = first_pos - state.ball.pos;
            if let Some(info) = simulate_kick_dashes(
                state,
                cfg,
                me,
                &opps,
                path,
                dash_count,
                accel_angle,
                first_pos,
                first_vel,
                rate,
            ) {
                let better = match best {
                    None => true,
                    Some(b) => {
                        info.0 > b.0
                            || (info.0 == b.0
                                && if info.2 > 5.0 && b.2 > 5.0 {
                                    info.1 > b.1
                                } else {
                                    info.2 > b.2
                                })
                    }
                };
                if better {
                    best = Some(info);
                }
            }
            a += step_deg;
        }
        ring += dist_step;
    }
    let (_, _, _, first_vel) = best?;
    Some(kick_command(p, first_vel - state.ball.vel, rate))
}

/// The opponents `existKickableOpponent` looks at: those within 30 m of the player (position,
/// goalie), gathered once per keep-dribble search.
struct KeepOpponents {
    opp: [(Vec2, bool); 11],
    n: usize,
}

impl KeepOpponents {
    fn new(state: &MatchState, me: usize) -> KeepOpponents {
        let p = &state.players[me];
        let mut k = KeepOpponents {
            opp: [(Vec2::ZERO, false); 11],
            n: 0,
        };
        for o in opponents(state, me) {
            if o.pos.distance(p.pos) > 30.0 || k.n == k.opp.len() {
                continue;
            }
            k.opp[k.n] = (o.pos, o.goalie);
            k.n += 1;
        }
        k
    }
}

/// `Body_Dribble2008::existKickableOpponent`: some opponent within 30 m of the player could
/// control a ball at `ball` (default kickable area + 0.2; a goalie the catchable area when the
/// ball is in its penalty area); also lowers `min_dist` to the nearest such opponent's margin.
fn keep_opponent_kickable(
    cfg: &SimConfig,
    side: Side,
    opps: &KeepOpponents,
    ball: Vec2,
    min_dist: &mut f64,
) -> bool {
    let s = side_sign(side);
    let area = cfg.kickable_area(&cfg.player_types[0]) + 0.2;
    let own = ball * s;
    let in_box =
        own.x > HALF_LENGTH - PENALTY_AREA_LENGTH && own.y.abs() < PENALTY_AREA_WIDTH * 0.5;
    for &(pos, goalie) in &opps.opp[..opps.n] {
        let dd = pos.distance(ball);
        if goalie && in_box {
            if dd < catchable_area(cfg) {
                return true;
            }
            *min_dist = min_dist.min(dd - catchable_area(cfg));
        }
        if dd < area {
            return true;
        }
        *min_dist = min_dist.min(dd);
    }
    false
}

/// `Body_Dribble2008::simulateKickDashes` for one kicked-ball sample: (dashes under control,
/// ball travel along the dash, nearest opponent margin, first ball velocity), or `None`.
#[expect(
    clippy::too_many_arguments,
    reason = "librcsc's simulateKickDashes signature, one sample"
)]
fn simulate_kick_dashes(
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    opps: &KeepOpponents,
    path: &[Vec2],
    dash_count: usize,
    accel_angle: f64,
    first_pos: Vec2,
    first_vel: Vec2,
    rate: f64,
) -> Option<(usize, f64, f64, Vec2)> {
    let hl = HALF_LENGTH - 0.2;
    let hw = crate::sim::field::HALF_WIDTH - 0.2;
    let inside = |q: Vec2| q.x.abs() <= hl && q.y.abs() <= hw;
    if !inside(first_pos) {
        return None;
    }
    let p = &state.players[me];
    let ty = ptype(cfg, p);
    let collide = ty.player_size + cfg.ball.size;
    let ka = cfg.kickable_area(ty);
    let accel = (first_vel - state.ball.vel).length();
    if first_vel.length() > cfg.ball.speed_max
        || accel > cfg.ball.accel_max
        || accel > rate * cfg.kick.max_power
    {
        return None;
    }
    let mut min_opp = 1000.0;
    if keep_opponent_kickable(cfg, p.id.side, opps, first_pos, &mut min_opp) {
        return None;
    }
    let (sn, cs) = accel_angle.sin_cos();
    let mut ball = first_pos;
    let mut bvel = first_vel * cfg.ball.decay;
    let mut count = 0usize;
    let mut moved = Vec2::ZERO;
    for my in &path[1..] {
        ball += bvel;
        if !inside(ball) {
            break;
        }
        let v = ball - *my;
        let (rx, ry) = (v.x * cs + v.y * sn, -v.x * sn + v.y * cs);
        let dist = v.length();
        let ball_travel = ball.distance(state.ball.pos);
        let my_travel = my.distance(p.pos);
        let buf = (0.02 * ball_travel + 0.03 * my_travel).min(0.1);
        if dist < collide - buf + 0.2 {
            break;
        }
        if count + 1 == dash_count && rx > 0.0 && dist > ka - 0.25 {
            break;
        }
        if dist > ka - 0.2 {
            break;
        }
        let buf = (0.02 * ball_travel + 0.04 * my_travel).min(0.2);
        if rx > ka - buf - 0.2 {
            break;
        }
        // librcsc adds the player's travel itself here (`0.055 + my_travel`), kept as written.
        let buf = (0.02 * ball_travel + 0.055 + my_travel).min(0.35);
        if ry.abs() > ka - buf - 0.15 {
            break;
        }
        if keep_opponent_kickable(cfg, p.id.side, opps, ball, &mut min_opp) {
            break;
        }
        moved = ball - state.ball.pos;
        count += 1;
        bvel *= cfg.ball.decay;
    }
    (count > 0).then_some((count, moved.x * cs + moved.y * sn, min_opp, first_vel))
}
