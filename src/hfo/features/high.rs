//! The high-level feature vector (§4): positions, open angles, teammates, opponents.

use crate::sim::Vec2Ext;
use std::f64::consts::{FRAC_PI_4, PI};

use super::*;
use crate::sim::field::{GOAL_HALF_WIDTH, HALF_LENGTH, HALF_WIDTH};
use crate::sim::state::Vec2;

/// The widest gap left in the window `[lo, hi]` (radians, no wrap-around) seen from `from` after
/// every opponent nearer than `max_dist` removed its angular width (`feature_extractor.cpp`
/// `calcLargestOpenAngle` semantics; gaps of width ≤ 0 are dropped, which cannot change the result).
pub(super) fn largest_open_angle(
    from: Vec2,
    lo: f64,
    hi: f64,
    max_dist: f64,
    opps: &[Seen],
    half_width: f64,
) -> f64 {
    let mut gaps = [(0.0f64, 0.0f64); MAX_GAPS];
    let mut n = 0;
    if hi > lo {
        gaps[0] = (lo, hi);
        n = 1;
    }
    for q in opps {
        let d = q.pos - from;
        let dist = d.length();
        // HFO splits only for `dist < max_dist` (a NaN distance splits nothing).
        if dist.partial_cmp(&max_dist) != Some(std::cmp::Ordering::Less) {
            continue;
        }
        let c = d.angle();
        let h = half_width.atan2(dist);
        let (bottom, top) = (c - h, c + h);
        let mut next = [(0.0f64, 0.0f64); MAX_GAPS];
        let mut m = 0;
        for &(first, second) in &gaps[..n] {
            if top < first || bottom > second {
                next[m] = (first, second);
                m += 1;
            } else {
                if bottom > first {
                    next[m] = (first, bottom);
                    m += 1;
                }
                if second > top {
                    next[m] = (top, second);
                    m += 1;
                }
            }
        }
        gaps = next;
        n = m;
    }
    gaps[..n].iter().map(|&(a, b)| b - a).fold(0.0, f64::max)
}

/// Open angle between the posts of the goal at x = +52.5 of the own frame (§4).
pub(super) fn goal_open_angle(from: Vec2, opps: &[Seen], half_width: f64) -> f64 {
    let bottom = (Vec2::new(HALF_LENGTH, -GOAL_HALF_WIDTH) - from).angle();
    let top = (Vec2::new(HALF_LENGTH, GOAL_HALF_WIDTH) - from).angle();
    largest_open_angle(from, bottom, top, GOAL_ANGLE_MAX_DIST, opps, half_width)
}

/// Open angle of a pass from `from` to `mate`: a ±45° window around its direction, narrowed by
/// the opponents nearer than the teammate.
pub(super) fn pass_open_angle(from: Vec2, mate: Vec2, opps: &[Seen], half_width: f64) -> f64 {
    let d = mate - from;
    let c = d.angle();
    largest_open_angle(
        from,
        c - FRAC_PI_4,
        c + FRAC_PI_4,
        d.length(),
        opps,
        half_width,
    )
}

/// Distance from `from` to the nearest opponent; `f64::MAX` if there is none (HFO starts from the
/// largest float, so the normalisation then gives +1).
pub(super) fn nearest_opponent(from: Vec2, opps: &[Seen]) -> f64 {
    opps.iter()
        .map(|q| q.pos.distance(from))
        .fold(f64::MAX, f64::min)
}

pub(super) fn fill_high(view: &View, t: usize, o: usize, last_ok: bool, out: &mut Vec<f32>) {
    out.clear();
    out.reserve(feature_count(FeatureSet::High, t, o));
    let me = &view.me;
    let tol_x = 0.1 * HALF_LENGTH;
    let tol_y = 0.1 * HALF_WIDTH;
    let (x_lo, x_hi) = if view.offense {
        (-tol_x, HALF_LENGTH + tol_x)
    } else {
        (-HALF_LENGTH - tol_x, tol_x)
    };
    let (y_lo, y_hi) = (-HALF_WIDTH - tol_y, HALF_WIDTH + tol_y);
    let hw = view.opp_half_width;
    let opps = view.opps();
    // 0–9: self, ball, goal.
    push(out, norm(me.pos.x, x_lo, x_hi));
    push(out, norm(me.pos.y, y_lo, y_hi));
    push(out, norm(me.body, -PI, PI));
    push(out, norm(view.ball_pos.x, x_lo, x_hi));
    push(out, norm(view.ball_pos.y, y_lo, y_hi));
    out.push(flag(view.kickable));
    let goal = Vec2::new(
        if view.offense {
            HALF_LENGTH
        } else {
            -HALF_LENGTH
        },
        0.0,
    );
    let to_goal = goal - me.pos;
    push(out, norm(to_goal.length(), 0.0, MAX_HFO_DIST));
    push(out, norm(to_goal.angle(), -PI, PI));
    push(out, norm(goal_open_angle(me.pos, opps, hw), 0.0, PI));
    if o > 0 {
        push(out, norm(nearest_opponent(me.pos, opps), 0.0, MAX_HFO_DIST));
    } else {
        out.push(FEAT_INVALID);
    }
    // Teammate slots: every present teammate with a known unum, nearest first.
    let mut mates = [Seen::default(); MAX_PLAYERS];
    let mut nm = 0;
    for q in view.mates().iter().filter(|q| q.unum > 0).take(t) {
        mates[nm] = *q;
        nm += 1;
    }
    let mates = &mates[..nm];
    let pad = |out: &mut Vec<f32>, n: usize| {
        for _ in n..t {
            out.push(FEAT_INVALID);
        }
    };
    for q in mates {
        push(out, norm(goal_open_angle(q.pos, opps, hw), 0.0, PI));
    }
    pad(out, nm);
    if o > 0 {
        for q in mates {
            push(out, norm(nearest_opponent(q.pos, opps), 0.0, MAX_HFO_DIST));
        }
        pad(out, nm);
    } else {
        pad(out, 0);
    }
    for q in mates {
        push(out, norm(pass_open_angle(me.pos, q.pos, opps, hw), 0.0, PI));
    }
    pad(out, nm);
    for q in mates {
        push(out, norm(q.pos.x, x_lo, x_hi));
        push(out, norm(q.pos.y, y_lo, y_hi));
        out.push(f32::from(q.unum));
    }
    for _ in nm..t {
        out.extend_from_slice(&[FEAT_INVALID; 3]);
    }
    // Opponent slots.
    let mut n = 0;
    for q in opps.iter().filter(|q| q.unum > 0).take(o) {
        push(out, norm(q.pos.x, x_lo, x_hi));
        push(out, norm(q.pos.y, y_lo, y_hi));
        out.push(f32::from(q.unum));
        n += 1;
    }
    for _ in n..o {
        out.extend_from_slice(&[FEAT_INVALID; 3]);
    }
    out.push(flag(last_ok));
    push(out, norm(view.stamina, 0.0, STAMINA_MAX));
    debug_assert_eq!(out.len(), feature_count(FeatureSet::High, t, o));
}
