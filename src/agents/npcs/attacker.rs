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
use crate::skills::Body;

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
    pub fn command(&self, state: &MatchState, cfg: &SimConfig, me: usize) -> Command {
        let p = &state.players[me];
        let side = p.id.side;
        let goal = Vec2::new(if side == Side::Left { 52.5 } else { -52.5 }, 0.0);
        let ka = cfg.kickable_area(&cfg.player_types[p.player_type]);
        if !skills::is_kickable(Body::new(state, cfg, me)) {
            let ball = state.ball.pos;
            let bv = state.ball.vel;
            let reach = |i: usize| {
                let o = &state.players[i];
                reach_ball(o.pos, o.vel, o.body, ball, bv, ka - 0.1, cfg)
            };
            let my = reach(me);
            let mates =
                (0..state.players.len()).filter(|&i| i != me && state.players[i].id.side == side);
            let mate_min = mates.clone().map(reach).min().unwrap_or(1000);
            let mate_has_ball = mates
                .clone()
                .any(|i| state.players[i].pos.distance(ball) <= ka);
            let opp_min = (0..state.players.len())
                .filter(|&i| state.players[i].id.side != side)
                .map(reach)
                .min()
                .unwrap_or(1000);
            if !mate_has_ball && (my <= 3 || (my <= mate_min && my < opp_min + 3)) {
                return skills::intercept(Body::new(state, cfg, me))
                    .unwrap_or(Command::Turn { moment: 0.0 });
            }
            // Support: a point ahead of the ball toward the goal, offset to this player's side.
            let off = if p.pos.y >= ball.y { 8.0 } else { -8.0 };
            let target = ball
                + (goal - ball) * (10.0 / (goal - ball).length().max(10.0))
                + Vec2::new(0.0, off);
            return skills::go_to_point(Body::new(state, cfg, me), target, 1.0, 70.0)
                .unwrap_or(Command::Turn { moment: 0.0 });
        }
        // Kickable.
        let ball = state.ball.pos;
        if ball.distance(goal) <= self.config.shoot_range
            && let Some((t, v)) = best_open_shot(state, cfg, side, me, self.config.shot_speed)
            && let Some((c, _)) = skills::smart_kick(Body::new(state, cfg, me), t, v)
        {
            return c;
        }
        // Pass to a teammate clearly closer to the goal with an open lane.
        let my_d = ball.distance(goal);
        let lane_open = |to: Vec2| {
            state.players.iter().filter(|o| o.id.side != side).all(|o| {
                let d = to - ball;
                let t = ((o.pos - ball).dot(d) / d.length_squared().max(1e-9)).clamp(0.0, 1.0);
                (ball + d * t).distance(o.pos) > 2.0
            })
        };
        if let Some(m) = state
            .players
            .iter()
            .filter(|o| {
                o.id.side == side
                    && o.id != p.id
                    && o.pos.distance(goal) + 5.0 < my_d
                    && lane_open(o.pos)
            })
            .min_by(|a, b| a.pos.distance(goal).total_cmp(&b.pos.distance(goal)))
        {
            let d = m.pos.distance(ball);
            let speed = ((d + 3.0) * (1.0 - cfg.ball.decay) + 0.5).clamp(1.0, 3.0);
            if let Some((c, _)) = skills::smart_kick(Body::new(state, cfg, me), m.pos, speed) {
                return c;
            }
        }
        // Dribble: toward the goal when far, diagonally to the far-post side when close.
        let goalie_y = state
            .players
            .iter()
            .find(|g| g.goalie && g.id.side != side)
            .map_or(0.0, |g| g.pos.y);
        let target = if my_d > 18.0 {
            goal
        } else {
            Vec2::new(goal.x, if goalie_y > 0.0 { -4.0 } else { 4.0 })
        };
        skills::dribble_to(Body::new(state, cfg, me), target).0
    }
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
