//! `Body_HoldBall2008`, reduced to a one-kick keep-point search.

use super::*;
use crate::sim::Vec2Ext;

/// Keeps the ball near the body, facing the attacked goal. See [`hold_ball_facing`].
pub fn hold_ball(b: Body<'_>) -> Option<Command> {
    let Body { state, me, .. } = b;
    let s = side_sign(state.players[me].id.side);
    hold_ball_facing(b, Vec2::new(s * HALF_LENGTH, 0.0))
}

/// Keeps the ball near the body (a simplified `Body_HoldBall2008`). `None` if not kickable.
///
/// 1. If the ball stays kickable next cycle without a kick (clear of the body, out of opponents'
///    reach), turn toward `face`.
/// 2. Otherwise kick it to the best keep point among the kick table's positions around the
///    player's next position that one kick reaches: far from opponents, still kickable the cycle
///    after, slow, in front of the body.
/// 3. Otherwise slow the ball down as much as one kick can.
pub fn hold_ball_facing(b: Body<'_>, face: Vec2) -> Option<Command> {
    let Body { state, cfg, me } = b;
    if !is_kickable(b) {
        return None;
    }
    let p = &state.players[me];
    let ty = ptype(cfg, p);
    let (b0, vb0) = (state.ball.pos, state.ball.vel);
    let d = ty.player_decay;
    let bd = cfg.ball.decay;
    let clear = ty.player_size + cfg.ball.size + 0.05;
    let keep = cfg.kickable_area(ty) - KICKABLE_BUFFER - 0.05;
    let p1 = p.pos + p.vel;
    let p2 = p1 + p.vel * d;
    let b1 = b0 + vb0;
    let d1 = b1.distance(p1);
    if d1 > clear && d1 < keep && !state_threatened(b, b1, 1) {
        return Some(
            if face.is_finite() && face.distance_squared(p.pos) > 1e-12 {
                turn_to_point(p, ty, face)
            } else {
                Command::Turn { moment: 0.0 }
            },
        );
    }
    let rate0 = kick_rate(cfg, ty, p.pos, p.body, b0);
    let a0 = max_kick_accel(cfg, rate0);
    let ks = KickStates::new(cfg, ty, p.body);
    let mut best: Option<(f64, Vec2)> = None;
    for i in 0..KICK_STATES {
        let x1 = p1 + ks.off[i];
        let v1 = x1 - b0;
        let a = v1 - vb0;
        if a.length() > a0 || out_of_pitch(x1) {
            continue;
        }
        let opp = opponents(state, me)
            .map(|o| inertia_point(o.pos, o.vel, ptype(cfg, o).player_decay, 1).distance(x1))
            .fold(10.0f64, f64::min);
        let x2 = x1 + v1 * bd;
        let d2 = x2.distance(p2);
        let still = if d2 > clear && d2 < keep { 3.0 } else { 0.0 };
        let front = (ks.off[i].angle() - p.body).cos();
        let score = 4.0 * opp.min(5.0) + still - 2.0 * v1.length() + 0.5 * front;
        if best.is_none_or(|(bs, _)| score > bs) {
            best = Some((score, a));
        }
    }
    if let Some((_, a)) = best {
        return Some(kick_command(p, a, rate0));
    }
    let a = unit(-vb0).map_or(Vec2::ZERO, |u| u * a0.min(vb0.length()));
    Some(kick_command(p, a, rate0))
}

// ---------------------------------------------------------------------------------------------
// SHOOT: HFO's ShootGenerator
// ---------------------------------------------------------------------------------------------
