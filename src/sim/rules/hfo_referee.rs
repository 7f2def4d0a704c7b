//! The HFO referee (`HFORef`, rcssserver fork `referee.cpp:2993-3315`).
//!
//! # How it works
//! [`analyse`] runs once per cycle after movement and collisions, with the clock already advanced:
//! 1. past `max_trials`/`max_frames` → `HFO_FINISHED` (the server would quit);
//! 2. one cycle after a terminal event → a new trial (`reset_field`), message `IN_GAME-U-1`;
//! 3. otherwise, first match wins: GOAL (the ball crossed the right goal line this cycle),
//!    OUT_OF_BOUNDS (the *previous* ball position was outside the HFO half: one cycle of lag),
//!    CAPTURED_BY_DEFENSE (a defender held the ball ≥ 2 cycles), OUT_OF_TIME (untouched or trial
//!    limit), else the possession update (the goalie within the kickable area captures at once).
//!
//! [`reset_field`] is `HFORef::resetField`: ball at a uniform spot of the configured range, offense
//! players at shuffled offsets around it (clamped), the goalie at (52.5, 0), other defenders in
//! x ∈ [42, 52.5]; velocities zeroed, body angles kept, stamina recovered.
//!
//! One deliberate choice: the referee's "previous ball" is set to the new ball position at a reset
//! (otherwise the first cycle of a trial after an OUT_OF_BOUNDS would test the old, outside position).

use crate::seed::Rng;
use crate::sim::RefereeMessage;
use crate::sim::config::SimConfig;
use crate::sim::field::{HALF_LENGTH, crossed_right_goal_line, in_hfo_area};
use crate::sim::stamina::recover_all;
use crate::sim::state::{Holder, MatchState, Side, Vec2};

/// `TURNOVER_TIME` (`referee.cpp:55`).
pub const TURNOVER_TIME: u32 = 2;

/// The offsets of HFO's offense placement, in units of 10.5 m.
pub const OFFSETS: [(f64, f64); 10] = [
    (-1.0, -1.0),
    (-1.0, 1.0),
    (1.0, 1.0),
    (1.0, -1.0),
    (0.0, 2.0),
    (0.0, -2.0),
    (-2.0, -2.0),
    (-2.0, 2.0),
    (2.0, 2.0),
    (2.0, -2.0),
];

/// What the referee decided this cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Decision {
    /// The message broadcast this cycle.
    pub message: Option<RefereeMessage>,
    /// Start a new trial now (`reset_field`), before the stamina update.
    pub reset: bool,
}

/// One cycle of `HFORef::analyse`. Updates the referee's bookkeeping in `state.referee`.
pub fn analyse(state: &mut MatchState, cfg: &SimConfig) -> Decision {
    let h = &cfg.hfo;
    let now = state.time;
    let ball = state.ball.pos;
    let r = &mut state.referee;
    if r.finished
        || (h.max_trials > 0 && r.trials as i64 > h.max_trials)
        || (h.max_frames > 0 && now as i64 > h.max_frames)
    {
        r.finished = true;
        return Decision {
            message: Some(RefereeMessage::Finished),
            reset: false,
        };
    }
    if let Some(t) = r.over_time {
        if now > t {
            return Decision {
                message: Some(RefereeMessage::InGame(Holder::Nobody)),
                reset: true,
            };
        }
        return Decision {
            message: None,
            reset: false,
        };
    }
    let holder_unum = |r: &crate::sim::state::RefereeState| match r.holder {
        Holder::Nobody => -1,
        Holder::Player(id) => id.unum as i32,
    };
    let message = if crossed_right_goal_line(r.prev_ball, ball, cfg.ball.size) {
        r.over_time = Some(now);
        RefereeMessage::Goal {
            unum: holder_unum(r),
        }
    } else if !in_hfo_area(r.prev_ball) {
        r.over_time = Some(now);
        RefereeMessage::OutOfBounds
    } else if r.take_time >= TURNOVER_TIME {
        r.over_time = Some(now);
        RefereeMessage::CapturedByDefense {
            unum: holder_unum(r),
        }
    } else if (h.max_untouched_time > 0 && r.untouched as i64 > h.max_untouched_time)
        || (h.max_trial_time > 0 && (now - r.trial_start) as i64 > h.max_trial_time)
    {
        r.over_time = Some(now);
        RefereeMessage::OutOfTime
    } else {
        r.untouched += 1;
        let mut offense_poss = false;
        for p in &state.players {
            let ka = cfg.kickable_area(&cfg.player_types[p.player_type]);
            if p.pos.distance_squared(ball) < ka * ka {
                r.holder = Holder::Player(p.id);
                r.untouched = 0;
                if p.id.side == Side::Left {
                    offense_poss = true;
                } else {
                    offense_poss = false;
                    r.take_time += 1;
                    break;
                }
            }
        }
        if offense_poss {
            r.take_time = 0;
        }
        match r.holder {
            Holder::Player(id) if id.side == Side::Right && id.unum == 1 => {
                r.over_time = Some(now);
                RefereeMessage::CapturedByDefense { unum: 1 }
            }
            holder => RefereeMessage::InGame(holder),
        }
    };
    r.prev_ball = ball;
    Decision {
        message: Some(message),
        reset: false,
    }
}

/// `HFORef::resetField`: placement of a new trial and the referee's counters.
pub fn reset_field(state: &mut MatchState, cfg: &SimConfig, rng: &mut Rng) {
    let h = &cfg.hfo;
    let bx_lo = h.ball_x_min.clamp(0.0, 1.0);
    let bx_hi = h.ball_x_max.clamp(0.0, 1.0).max(bx_lo);
    let by_lo = h.ball_y_min.clamp(-1.0, 1.0);
    let by_hi = h.ball_y_max.clamp(-1.0, 1.0).max(by_lo);
    let uni = |rng: &mut Rng, lo: f64, hi: f64| {
        if hi - lo < 1e-10 {
            0.5 * (lo + hi)
        } else {
            rng.uniform(lo, hi)
        }
    };
    let bx = uni(rng, bx_lo * HALF_LENGTH, bx_hi * HALF_LENGTH);
    let by = uni(rng, by_lo * 34.0, by_hi * 34.0);
    state.ball.pos = Vec2::new(bx, by);
    state.ball.vel = Vec2::ZERO;
    let mut offsets = OFFSETS;
    rng.shuffle(&mut offsets);
    let n_off = state
        .players
        .iter()
        .filter(|p| p.id.side == Side::Left)
        .count();
    let holder = match h.offense_on_ball {
        0 => None,
        k if k as usize > n_off => Some(rng.below(n_off as u64) as usize),
        k => Some(k as usize - 1),
    };
    let mut i = 0;
    for p in state.players.iter_mut() {
        match p.id.side {
            Side::Left => {
                p.pos = if Some(i) == holder {
                    Vec2::new(bx - 0.1, by)
                } else {
                    let (ox, oy) = offsets[i % offsets.len()];
                    let x = bx + 10.5 * (rng.uniform(0.0, 1.0) + ox);
                    let y = by + 10.5 * (rng.uniform(0.0, 1.0) + oy);
                    Vec2::new(x.clamp(-0.1, HALF_LENGTH), y.clamp(-27.2, 27.2))
                };
                i += 1;
            }
            Side::Right => {
                p.pos = if p.goalie && p.id.unum == 1 {
                    Vec2::new(HALF_LENGTH, 0.0)
                } else {
                    Vec2::new(rng.uniform(42.0, HALF_LENGTH), rng.uniform(-27.2, 27.2))
                };
            }
        }
        p.vel = Vec2::ZERO;
        recover_all(p, cfg);
    }
    let r = &mut state.referee;
    r.take_time = 0;
    r.untouched = 0;
    r.holder = Holder::Nobody;
    r.trial_start = state.time;
    r.over_time = None;
    r.trials += 1;
    r.prev_ball = state.ball.pos;
}
