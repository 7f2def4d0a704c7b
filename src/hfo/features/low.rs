//! The low-level feature vector (§3.2): self block, landmarks, other players.

use super::*;
use crate::sim::field::{HALF_LENGTH, HALF_WIDTH};

pub(super) fn fill_low(view: &View, t: usize, o: usize, last_ok: bool, out: &mut Vec<f32>) {
    out.clear();
    out.reserve(feature_count(FeatureSet::Low, t, o));
    let me = &view.me;
    // Self (0–12). Full state: position and velocity are always valid.
    out.push(1.0);
    out.push(1.0);
    let body_sc = me.body.sin_cos();
    push_sc(out, sub_angle(body_sc, dir_sin_cos(me.vel)));
    push(out, norm(me.vel.length(), 0.0, SELF_SPEED_MAX));
    push_sc(out, body_sc);
    push(out, norm(view.stamina, 0.0, STAMINA_MAX));
    out.push(flag(view.frozen));
    out.push(flag(view.collides_ball));
    out.push(flag(view.collides_player));
    out.push(flag(view.collides_post));
    out.push(flag(view.kickable));
    // Landmarks (13–45).
    for (_, lm) in LANDMARKS {
        push_landmark(out, lm, me.pos, body_sc);
    }
    // Out-of-bounds proximities (46–49): normalisers 1.1 × 52.5 and 1.05 × 68.
    let (x, y) = (me.pos.x, me.pos.y);
    let lx = 1.1 * HALF_LENGTH;
    let ly = 1.05 * 2.0 * HALF_WIDTH;
    push(out, prox(x, lx));
    push(out, prox(HALF_LENGTH - x, lx));
    push(out, prox(HALF_WIDTH + y, ly));
    push(out, prox(HALF_WIDTH - y, ly));
    // Ball (50–57).
    out.push(1.0);
    push_landmark(out, view.ball_pos, me.pos, body_sc);
    out.push(1.0);
    push(out, norm(view.ball_vel.length(), 0.0, BALL_SPEED_MAX));
    push_sc(out, dir_sin_cos(view.ball_vel));
    // Player blocks: x > 0 in the own frame and a known unum (the defense quirk, module doc).
    let listed = |q: &&Seen| q.pos.x > 0.0 && q.unum > 0;
    for (list, slots) in [(view.mates(), t), (view.opps(), o)] {
        let mut n = 0;
        for q in list.iter().filter(listed).take(slots) {
            push_player(out, q, me, body_sc);
            n += 1;
        }
        for _ in n..slots {
            out.extend_from_slice(&[0.0; LOW_FEATURES_PER_PLAYER]);
        }
    }
    for (list, slots) in [(view.mates(), t), (view.opps(), o)] {
        let mut n = 0;
        for q in list.iter().filter(listed).take(slots) {
            push(out, f64::from(q.unum) / 100.0);
            n += 1;
        }
        for _ in n..slots {
            out.push(-1.0);
        }
    }
    out.push(flag(last_ok));
    debug_assert_eq!(out.len(), feature_count(FeatureSet::Low, t, o));
}
