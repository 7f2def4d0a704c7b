//! The hand-coded attacker: HFO's `--offense-npcs` player (Agent2D base `CenterForward`) in the
//! simplified form that `shared/spec/npc.md` §4.5 recommends.
//!
//! # How it works
//! Each cycle:
//! 1. **Not kickable**: intercept if this player reaches the ball within 3 cycles or before the
//!    fastest opponent (+3) and before every teammate; otherwise move to where the ball will be (or,
//!    with a teammate on the ball, to a support point ahead of it).
//! 2. **Kickable, within `shoot_range` (25 m) of the goal centre**: search shot courses: 25 targets
//!    between the inset posts (inset min(1.5, 0.6 + 0.042·d)), at ShootGenerator's speeds (from
//!    `max(0.06·(d + 5), one-kick speed, 1.5)` up by 0.3 to 3.0, the first open one); a course is open when
//!    no defender can reach any point of the ball's path in time (goalie: catch radius 1.30 inside
//!    the box, turn + full-dash reach, no noise allowance). Among open courses, take the one with the
//!    largest angle from the goalie, preferring |y| ≤ 4 m from far out. Shoot it.
//! 3. **Pass** when a teammate is at least 5 m closer to the goal, has an open lane (no opponent
//!    within 2 m of the pass segment) and no shot exists.
//! 4. **Dribble**: short dribbles (kick ahead, chase) toward the goal while far; near the goal
//!    without an open course, diagonally toward the far-post side, away from the goalie.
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
#[derive(Clone, Copy, Debug, PartialEq)]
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
#[derive(Clone, Copy, Debug, Default)]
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
        if !skills::is_kickable(state, cfg, me) || mate_nearer {
            return self.basic_move.command(state, cfg, me);
        }
        // `doPreprocess`'s strict shot.
        let range = std::env::var("HF_RANGE").ok().and_then(|v| v.parse().ok()).unwrap_or(self.config.shoot_range);
        if ball.distance(goal) <= range
            && let Some((t, v)) = best_open_shot(state, cfg, side, me, self.config.shot_speed)
            && let Some((c, _)) = skills::smart_kick(state, cfg, me, t, v)
        {
            return c;
        }
        chain_action(state, cfg, me)
    }
}

/// `SampleFieldEvaluator::evaluate_state` for the ball at `ball` held by player `holder` of
/// `me`'s team: −∞ out of the pitch, else ball x (own frame) + max(0, 40 − distance to their goal)
/// + 10⁶ if `FieldAnalyzer::can_shoot_from` holds at the holder's position (+5·10⁵ more if the
/// holder is `me`; this is what the chain's second action, a shot, is worth).
fn evaluate_state(
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    ball: Vec2,
    holder_pos: Vec2,
    is_self: bool,
) -> f64 {
    let s = if state.players[me].id.side == Side::Left { 1.0 } else { -1.0 };
    if ball.x.abs() > 52.5 || ball.y.abs() > 34.0 {
        return f64::NEG_INFINITY;
    }
    let goal = Vec2::new(52.5 * s, 0.0);
    let mut v = ball.x * s + (40.0 - ball.distance(goal)).max(0.0);
    if skills::can_shoot_from(state, cfg, me, holder_pos, is_self) {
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
                if o_step <= step + kicks - 1 {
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

/// agent2d's `Bhv_ChainAction` for an offense NPC with the ball (HFO `src/chain_action/`), one
/// action deep: `doTurnToForward` first (body more than 110° off (42, 0.5·y), no opponent within
/// 4 m, the ball kickable next cycle: turn toward it); then the best of the strict-check pass
/// ([`best_pass`]) and the short dribble (`ActGen_ShortDribble`, `skills::best_short_dribble`) by
/// `SampleFieldEvaluator`, if it beats the current state's value (the best-first search starts
/// from it), else `defaultHold` (`Body_HoldBall`). The chain's second action, the shot, enters as
/// the evaluator's `can_shoot_from` bonus; the self pass and the cross are left out.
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
    let dribble = skills::best_short_dribble(state, cfg, me);
    let pass = if std::env::var_os("HF_NOPASS").is_some() { None } else { best_pass(state, cfg, me) };
    let dv = dribble.map_or(f64::NEG_INFINITY, |d| d.value);
    let pv = pass.map_or(f64::NEG_INFINITY, |q| q.value);
    if pv > current && pv > dv
        && let Some(q) = pass
        && let Some((c, _)) = skills::smart_kick(state, cfg, me, q.target, q.speed)
    {
        return c;
    }
    if dv > current
        && let Some(d) = dribble
    {
        return d.kick;
    }
    skills::hold_ball(state, cfg, me).unwrap_or(Command::Turn { moment: 0.0 })
}

impl Npc for Attacker {
    fn act(&mut self, state: &MatchState, cfg: &SimConfig, me: usize, _rng: &mut Rng) -> Command {
        self.command(state, cfg, me)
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
