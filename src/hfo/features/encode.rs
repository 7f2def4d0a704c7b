//! The encodings of §3.1: normalisation, proximity, flags, angles as sine/cosine pairs.

use super::*;
use crate::sim::state::Vec2;

/// `clamp(v, lo, hi)` mapped linearly onto [−1, 1].
#[inline]
pub(super) fn norm(v: f64, lo: f64, hi: f64) -> f64 {
    (v.clamp(lo, hi) - lo) / (hi - lo) * 2.0 - 1.0
}

/// `2·(1 − clamp(d/dmax, 0, 1)) − 1`: +1 at distance 0, −1 at `dmax` and beyond.
#[inline]
pub(super) fn prox(d: f64, dmax: f64) -> f64 {
    2.0 * (1.0 - (d / dmax).clamp(0.0, 1.0)) - 1.0
}

#[inline]
pub(super) fn flag(b: bool) -> f32 {
    if b { 1.0 } else { -1.0 }
}

#[inline]
pub(super) fn push(out: &mut Vec<f32>, v: f64) {
    out.push(v as f32);
}

#[inline]
pub(super) fn push_angle(out: &mut Vec<f32>, a: f64) {
    let (s, c) = a.sin_cos();
    out.push(s as f32);
    out.push(c as f32);
}

/// (sin, cos) of a vector's direction; the zero vector has direction 0 (HFO, §3.4).
///
/// HFO takes the direction with `atan2`, which is exact for any magnitude. Here `|v|` comes
/// from `x² + y²`, which underflows for components below ~1e-154 (a velocity left to decay by
/// 0.4 per cycle gets there in ~400 cycles): the quotient then left [−1, 1] (found by
/// `halffield fuzz`: a sine of 1.09). Such vectors are first scaled by 2^600, exactly; every
/// other vector gives the same bits as before.
#[inline]
pub(super) fn dir_sin_cos(v: Vec2) -> (f64, f64) {
    let mut r = v.length();
    let mut v = v;
    if r > 0.0 && r < 1e-140 {
        v *= 2f64.powi(600);
        r = v.length();
    }
    if r > 0.0 {
        ((v.y / r).clamp(-1.0, 1.0), (v.x / r).clamp(-1.0, 1.0))
    } else {
        (0.0, 1.0)
    }
}

/// (sin, cos) of `a − b` from the (sin, cos) of each: no trigonometric call.
#[inline]
pub(super) fn sub_angle((sa, ca): (f64, f64), (sb, cb): (f64, f64)) -> (f64, f64) {
    (sa * cb - ca * sb, ca * cb + sa * sb)
}

#[inline]
pub(super) fn push_sc(out: &mut Vec<f32>, (s, c): (f64, f64)) {
    out.push(s as f32);
    out.push(c as f32);
}

/// Bearing of `p` relative to the body (sin, cos) and its proximity. `body_sc` is the (sin, cos) of
/// the body angle; the bearing is the direction of `p − self` rotated by −body, computed from the
/// vector itself rather than through atan2 and sin/cos (same values to rounding, far cheaper).
#[inline]
pub(super) fn push_landmark(out: &mut Vec<f32>, p: Vec2, self_pos: Vec2, body_sc: (f64, f64)) {
    let d = p - self_pos;
    push_sc(out, sub_angle(dir_sin_cos(d), body_sc));
    push(out, prox(d.length(), MAX_HFO_DIST));
}

/// The 8-value low-level block of another player.
pub(super) fn push_player(out: &mut Vec<f32>, q: &Seen, me: &Seen, body_sc: (f64, f64)) {
    push_landmark(out, q.pos, me.pos, body_sc);
    push_angle(out, q.body);
    push(out, norm(q.vel.length(), 0.0, PLAYER_SPEED_MAX));
    push_sc(out, dir_sin_cos(q.vel));
}
