//! Player skills: go to point, intercept, smart kick, hold, shoot, dribble.
//!
//! # How it works
//! Each skill reads the world like a full-state player would (exact positions and velocities of
//! every object, no noise in its predictions) and returns the one body command to send this
//! cycle, plus — where HFO reports one — whether the behaviour considers itself successful (HFO's
//! "last action status", `shared/spec/hfo.md` §5.6). Skills keep no memory between cycles:
//! multi-step plans (a three-kick shot, a kick–turn–dash dribble) are re-planned every cycle and
//! executed one command at a time.
//!
//! They follow librcsc's and HFO's behaviours (`Body_GoToPoint2010`, `Body_Intercept2009` with its
//! self-intercept table, `Body_SmartKick` with its kick table, `Body_HoldBall2008`,
//! `Body_Dribble2008`, HFO's `ShootGenerator` and `ShortDribbleGenerator`) as `hfo.md` §5.3–5.5 and
//! `npc.md` §2.10, §4.2–4.4 describe them. The code is our own; what it leaves out or simplifies
//! is listed in each item's documentation and summarised here:
//!
//! * **Intercept** picks the *fastest* reachable cycle (librcsc scores several candidates with
//!   attacker heuristics); the defender's "charge the opponent's next position" rule and the
//!   goalie-mode control radius are not modelled. The dash model is exact for the forward, back
//!   (negative power) and 45°/90° dashes as long as the speed and acceleration caps do not bind,
//!   which holds for the default player type at full effort.
//! * **Smart kick** uses a 47-state kick table (3 rings × 12/15/20 directions) with the ball's path
//!   assumed noise-free; librcsc additionally scores states by opponent tackle risk.
//! * **Hold ball** is a one-kick keep-point search, not `Body_HoldBall2008`'s full evaluation.
//! * **Dribble to** (`Body_Dribble2008`) uses a simple dodge (turn the heading 45° away from an
//!   opponent in the way) and places the kicked ball 0.525 m ahead of where the player will be
//!   after the kick and two dashes (HFO places it at that point).
//! * **DRIBBLE** executes the queued turns/dashes of HFO's dribble intention by re-planning: when
//!   the ball is no longer kickable but this player was its last holder a few cycles ago, it
//!   intercepts (which turns and dashes after the ball); otherwise it does nothing, as HFO does.
//! * **SHOOT** with no shot course returns a `turn 0` and status `false` (HFO dereferences an
//!   empty list there, `hfo.md` §5.1b).
//!
//! Everything here is allocation-free: tables are fixed-size arrays on the stack.

use std::f64::consts::PI;

use crate::hfo::actions::conserve_dash_power;
use crate::sim::Command;
use crate::sim::config::{PlayerType, SimConfig};
use crate::sim::field::{
    GOAL_HALF_WIDTH, GOAL_POST_RADIUS, HALF_LENGTH, PENALTY_AREA_LENGTH, PENALTY_AREA_WIDTH,
};
use crate::sim::state::{Holder, MatchState, PlayerState, Side, Vec2, normalize_angle};

/// librcsc's safety buffer on the kickable area for a full-state player (kickable_area − 0.055).
pub const KICKABLE_BUFFER: f64 = 0.055;

/// Extra buffer of the self-intercept table: the table brings the ball within
/// kickable_area − [`KICKABLE_BUFFER`] − this (0.93 m for the default type), so that the ball is
/// safely kickable when the plan completes.
pub const INTERCEPT_BUFFER: f64 = 0.1;

/// Horizon of the self-intercept table, cycles.
pub const INTERCEPT_MAX_CYCLE: usize = 100;

const DEG: f64 = PI / 180.0;

/// The player type of a player.
#[inline]
fn ptype<'a>(cfg: &'a SimConfig, p: &PlayerState) -> &'a PlayerType {
    &cfg.player_types[p.player_type]
}

/// +1 for the left team (attacks +x), −1 for the right team. Multiplying a global point by it
/// gives the point in the player's own frame (librcsc's world model), and back.
#[inline]
fn side_sign(side: Side) -> f64 {
    match side {
        Side::Left => 1.0,
        Side::Right => -1.0,
    }
}

/// A global direction (radians) seen in the player's own frame.
#[inline]
fn own_angle(a: f64, side: Side) -> f64 {
    match side {
        Side::Left => normalize_angle(a),
        Side::Right => normalize_angle(a + PI),
    }
}

#[inline]
fn round3(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

/// `v / |v|`, or `None` for a (near-)zero vector.
#[inline]
fn unit(v: Vec2) -> Option<Vec2> {
    let n = v.norm();
    (n > 1e-12).then(|| v * (1.0 / n))
}

/// The point of their penalty area test (`theirPenaltyArea().contains`), `p` in the own frame.
#[inline]
fn in_their_penalty_area(p: Vec2) -> bool {
    p.x >= HALF_LENGTH - PENALTY_AREA_LENGTH
        && p.x <= HALF_LENGTH
        && p.y.abs() <= PENALTY_AREA_WIDTH * 0.5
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
    round3(m)
}

/// Where a coasting object ends up after `n` cycles: `pos + vel·(1 − decayⁿ)/(1 − decay)`.
#[inline]
pub fn inertia_point(pos: Vec2, vel: Vec2, decay: f64, n: u32) -> Vec2 {
    pos + vel * ((1.0 - decay.powi(n as i32)) / (1.0 - decay))
}

/// First term of a geometric series with ratio `r` whose first `n` terms sum to `sum`
/// (librcsc's `calc_first_term_geom_series`): the speed that covers `sum` in `n` cycles.
#[inline]
fn first_term_geom(sum: f64, r: f64, n: u32) -> f64 {
    if n == 0 {
        return 0.0;
    }
    sum * (1.0 - r) / (1.0 - r.powi(n as i32))
}

/// Cycles a ball leaving at `speed` with `decay` needs to cover `dist` (real-valued; librcsc's
/// `calc_length_geom_series`), or `None` if it stops short.
#[inline]
fn ball_travel_cycles(speed: f64, dist: f64, decay: f64) -> Option<f64> {
    if dist <= 0.0 {
        return Some(0.0);
    }
    if speed <= 0.0 {
        return None;
    }
    let rem = 1.0 - dist * (1.0 - decay) / speed;
    (rem > 0.0).then(|| rem.ln() / decay.ln())
}

/// The server's dash direction rate (`dash_dir_rate`) for a dash direction in degrees.
#[inline]
fn dash_dir_rate(cfg: &SimConfig, dir_deg: f64) -> f64 {
    let d = &cfg.dash;
    let a = dir_deg.abs();
    if a > 90.0 {
        d.back_dash_rate - (d.back_dash_rate - d.side_dash_rate) * (1.0 - (a - 90.0) / 90.0)
    } else {
        d.side_dash_rate + (1.0 - d.side_dash_rate) * (1.0 - a / 90.0)
    }
}

/// The largest actual turn (degrees) a player of type `ty` moving at `speed` makes in one cycle.
#[inline]
fn max_turn_deg(cfg: &SimConfig, ty: &PlayerType, speed: f64) -> f64 {
    cfg.dash.max_moment / (1.0 + ty.inertia_moment * speed)
}

/// The stamina below which recovery decays (`recover_dec_thr · stamina_max`, 2400 by default).
#[inline]
fn recover_thr_value(cfg: &SimConfig) -> f64 {
    cfg.stamina.recover_dec_thr * cfg.stamina.stamina_max
}

/// The server's kick rate (effective power per power unit) with the ball at `ball` for a player at
/// `pos` facing `body`: `kick_power_rate·(1 − 0.25·|bearing|/π − 0.25·gap/kickable_margin)`.
#[inline]
pub fn kick_rate(cfg: &SimConfig, ty: &PlayerType, pos: Vec2, body: f64, ball: Vec2) -> f64 {
    let rel = ball - pos;
    let dir_diff = normalize_angle(rel.angle() - body).abs();
    let gap = rel.norm() - ty.player_size - cfg.ball.size;
    ty.kick_power_rate * (1.0 - 0.25 * dir_diff / PI - 0.25 * gap / ty.kickable_margin)
}

/// Largest ball acceleration one kick can give at kick rate `rate`.
#[inline]
fn max_kick_accel(cfg: &SimConfig, rate: f64) -> f64 {
    (cfg.kick.max_power * rate).clamp(0.0, cfg.ball.accel_max)
}

/// librcsc's `getSafetyDashPower`: limits a dash so that stamina stays above the recovery
/// threshold (the stamina cost of a backward dash is doubled).
pub fn safety_dash_power(p: &PlayerState, cfg: &SimConfig, power: f64) -> f64 {
    let required = if power >= 0.0 { power } else { -2.0 * power };
    let available = (p.stamina - recover_thr_value(cfg)).max(0.0);
    let used = required.min(available);
    let result = if power < 0.0 { -used / 2.0 } else { used };
    if result.abs() > power.abs() {
        power
    } else {
        result
    }
}

/// A dash as librcsc's action effector sends it: direction on the server's 45° grid,
/// `conserve_dash_power` applied, power rounded to 0.001.
fn dash_command(
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    power: f64,
    dir_deg: f64,
) -> Command {
    let step = cfg.dash.dash_angle_step;
    let dir = if step >= 1e-10 {
        step * (dir_deg / step).round_ties_even()
    } else {
        dir_deg
    };
    let power = conserve_dash_power(state, cfg, me, power, dir);
    Command::Dash { power, dir }
}

/// A turn by the desired actual angle `deg` (degrees).
fn turn_command(p: &PlayerState, ty: &PlayerType, deg: f64) -> Command {
    Command::Turn {
        moment: turn_moment_for(p, ty, deg),
    }
}

/// A turn that faces the body toward `point`.
fn turn_to_point(p: &PlayerState, ty: &PlayerType, point: Vec2) -> Command {
    let deg = normalize_angle((point - p.pos).angle() - p.body) / DEG;
    turn_command(p, ty, deg)
}

/// The kick giving the ball the acceleration `accel` at kick rate `rate`: power rounded to 0.001
/// (at most 100), direction relative to the body in degrees (not rounded).
fn kick_command(p: &PlayerState, accel: Vec2, rate: f64) -> Command {
    let power = if rate > 0.0 {
        round3(accel.norm() / rate).min(100.0)
    } else {
        0.0
    };
    Command::Kick {
        power,
        dir: normalize_angle(accel.angle() - p.body) / DEG,
    }
}

/// The opponents of player `me`.
#[inline]
fn opponents(state: &MatchState, me: usize) -> impl Iterator<Item = &PlayerState> {
    let side = state.players[me].id.side;
    state.players.iter().filter(move |o| o.id.side != side)
}

/// librcsc's `PlayerType::realSpeedMax`: the speed a full-power dash series actually reaches.
#[inline]
fn real_speed_max(cfg: &SimConfig, ty: &PlayerType) -> f64 {
    let accel = (cfg.dash.max_dash_power * ty.dash_power_rate * ty.effort_max)
        .min(cfg.player.player_accel_max);
    ty.player_speed_max.min(accel / (1.0 - ty.player_decay))
}

// ---------------------------------------------------------------------------------------------
// Go to point
// ---------------------------------------------------------------------------------------------

/// `Body_GoToPoint2010` with all its parameters (`hfo.md` §5.5, `npc.md` §2.10).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GoToPoint {
    /// Where to go (global frame).
    pub target: Vec2,
    /// "Already there" when the inertia point is closer than this, m.
    pub dist_thr: f64,
    /// Largest dash power.
    pub max_power: f64,
    /// Horizon of the inertia point and of the dash planning, cycles (librcsc: 100).
    pub cycles: u32,
    /// Smallest turn threshold, degrees (librcsc: 15).
    pub dir_thr: f64,
    /// Keep stamina above the recovery threshold (librcsc: true).
    pub save_recovery: bool,
    /// Allow the back-dash mode for near targets behind (librcsc: true).
    pub back_dash: bool,
    /// Omni-dash adjustment range beyond `dist_thr`, m (librcsc: 1.0).
    pub omni_dash_dist: f64,
}

impl GoToPoint {
    /// librcsc's defaults: 100 cycles, 15°, save recovery, back dash, 1 m omni-dash range.
    pub fn new(target: Vec2, dist_thr: f64, max_power: f64) -> GoToPoint {
        GoToPoint {
            target,
            dist_thr,
            max_power,
            cycles: 100,
            dir_thr: 15.0,
            save_recovery: true,
            back_dash: true,
            omni_dash_dist: 1.0,
        }
    }

    /// The command for this cycle, or `None` when librcsc would send its dummy `turn 0` and report
    /// failure: `max_power` below 0.1, already there (inertia point within `dist_thr`), or no
    /// dash needed (required acceleration below 0.05).
    ///
    /// Order as in librcsc: goal-post avoidance (own goal's posts, collision distance
    /// player_size + post radius + 0.2), omni-dash adjustment (side dashes at ±45°/±90° that bring
    /// the inertia point within `dist_thr` in ≤ 3 dashes), turn (threshold
    /// max(dir_thr, asin(dist_thr/dist)); back mode for targets < 2 m away, more than one maximal
    /// turn and more than 90° off, with stamina above the recovery threshold + 500), dash (the
    /// first speed that covers the along-body distance over `cycles` with the player decay,
    /// capped at the speed maximum; power capped by `max_power`, sign flipped in back mode, then
    /// the stamina-keeping limit).
    pub fn command(&self, state: &MatchState, cfg: &SimConfig, me: usize) -> Option<Command> {
        if !self.target.is_finite() || self.max_power.abs() < 0.1 {
            return None;
        }
        let p = &state.players[me];
        let ty = ptype(cfg, p);
        let cycles = self.cycles.max(1);
        let inertia = inertia_point(p.pos, p.vel, ty.player_decay, cycles);
        if (self.target - inertia).norm() < self.dist_thr {
            return None;
        }
        let target = avoid_own_goal_posts(p, ty, cfg, self.target);
        if let Some(c) = self.omni_dash(state, cfg, me, target, inertia, cycles) {
            return Some(c);
        }
        // Turn (and the back-mode decision that the dash below also uses).
        let rel = target - inertia;
        let dist = rel.norm();
        let speed = p.vel.norm();
        let max_turn = max_turn_deg(cfg, ty, speed);
        let mut turn = normalize_angle(rel.angle() - p.body) / DEG;
        let mut back = false;
        if self.back_dash
            && turn.abs() > max_turn
            && turn.abs() > 90.0
            && dist < 2.0
            && p.stamina > recover_thr_value(cfg) + 500.0
        {
            // −100 power is as effective as +100 (the server applies dir rate 1 to a negative
            // power), so librcsc's 0.75 effectiveness test always passes with the defaults.
            let fwd = cfg.dash.max_dash_power * p.effort * ty.dash_power_rate;
            let bwd = cfg.dash.min_dash_power * p.effort * ty.dash_power_rate;
            if bwd.abs() > fwd.abs() * 0.75 {
                back = true;
                turn = normalize_angle((turn + 180.0) * DEG) / DEG;
            }
        }
        let mut thr = 180.0;
        if self.dist_thr < dist {
            thr = (self.dist_thr / dist).asin() / DEG;
        }
        let thr = thr.max(self.dir_thr);
        if turn.abs() >= thr {
            return Some(turn_command(p, ty, turn));
        }
        // Dash.
        let accel_angle = p.body + if back { PI } else { 0.0 };
        let rel_a = rel.rotate(-accel_angle);
        let first_speed = first_term_geom(rel_a.x, ty.player_decay, cycles)
            .clamp(-ty.player_speed_max, ty.player_speed_max);
        let vel_a = p.vel.rotate(-accel_angle);
        let required = first_speed - vel_a.x;
        if required.abs() < 0.05 {
            return None;
        }
        let dash_rate = p.effort * ty.dash_power_rate;
        let mut power = (required / dash_rate).min(self.max_power);
        if back {
            power = -power;
        }
        power = power.clamp(cfg.dash.min_dash_power, cfg.dash.max_dash_power);
        if self.save_recovery {
            power = safety_dash_power(p, cfg, power);
        }
        Some(dash_command(state, cfg, me, power, 0.0))
    }

    /// `doAdjustDash`: a side dash (±45°, ±90°, never straight ahead) when the target is near and
    /// off to the side.
    fn omni_dash(
        &self,
        state: &MatchState,
        cfg: &SimConfig,
        me: usize,
        target: Vec2,
        inertia: Vec2,
        cycles: u32,
    ) -> Option<Command> {
        let p = &state.players[me];
        let ty = ptype(cfg, p);
        let rel = target - inertia;
        let reach = self.dist_thr + self.omni_dash_dist;
        if rel.norm2() > reach * reach {
            return None;
        }
        let rel_b = rel.rotate(-p.body);
        if rel_b.y.abs() < self.dist_thr {
            return None;
        }
        let target_angle = rel_b.angle() / DEG;
        if target_angle.abs() < self.dir_thr {
            return None;
        }
        let d = ty.player_decay;
        let thr_value = recover_thr_value(cfg);
        // (cycles used, final distance, first power, direction)
        let mut best: Option<(u32, f64, f64, f64)> = None;
        for dir in [-90.0f64, -45.0, 45.0, 90.0] {
            if dir.abs() > 100.0 || (normalize_angle((dir - target_angle) * DEG) / DEG).abs() > 90.0
            {
                continue;
            }
            let u = Vec2::polar(1.0, dir * DEG);
            let rate = p.effort * ty.dash_power_rate * dash_dir_rate(cfg, dir);
            let mut off = Vec2::ZERO; // displacement of the final inertia point by the dashes
            let mut stamina = p.stamina;
            let mut first = None;
            let mut used = 0;
            for c in 0..cycles.min(3) {
                let need = (rel_b - off).dot(u);
                let accel = first_term_geom(need, d, cycles - c);
                if accel < 0.01 {
                    break;
                }
                let available = if self.save_recovery {
                    (stamina - thr_value - 1.0).max(0.0)
                } else {
                    stamina + ty.extra_stamina
                };
                let power = available
                    .min(self.max_power)
                    .min(accel / rate)
                    .min(cfg.dash.max_dash_power);
                if c == 0 {
                    first = Some(power);
                }
                let a = power * rate;
                off += u * (a * (1.0 - d.powi((cycles - c) as i32)) / (1.0 - d));
                stamina -= power;
                used = c + 1;
            }
            let Some(first) = first else { continue };
            if first < 1.0 {
                continue;
            }
            let last = (rel_b - off).norm();
            if last < self.dist_thr {
                let better = match best {
                    None => true,
                    Some((bu, bl, _, _)) => used < bu || (used == bu && last < bl - 1e-9),
                };
                if better {
                    best = Some((used, last, first, dir));
                }
            }
        }
        best.map(|(_, _, power, dir)| dash_command(state, cfg, me, power, dir))
    }
}

/// `checkGoalPost`: if the straight path to `target` passes within player_size + post radius + 0.2
/// of the nearer post of the player's own goal, go to a side point of that post instead (on the
/// side the body is turned to).
fn avoid_own_goal_posts(p: &PlayerState, ty: &PlayerType, cfg: &SimConfig, target: Vec2) -> Vec2 {
    let s = side_sign(p.id.side);
    let collision = ty.player_size + GOAL_POST_RADIUS + 0.2;
    let post_x = s * -(HALF_LENGTH - GOAL_POST_RADIUS);
    let post_y = GOAL_HALF_WIDTH + GOAL_POST_RADIUS;
    let (a, b) = (Vec2::new(post_x, -post_y), Vec2::new(post_x, post_y));
    let post = if p.pos.dist2(a) < p.pos.dist2(b) {
        a
    } else {
        b
    };
    if p.pos.dist(post) > collision + real_speed_max(cfg, ty) + 0.5 {
        return target;
    }
    // Closest point of the segment pos→target to the post.
    let seg = target - p.pos;
    let len2 = seg.norm2();
    let t = if len2 > 0.0 {
        ((post - p.pos).dot(seg) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    if (p.pos + seg * t).dist(post) >= collision {
        return target;
    }
    let post_angle = (post - p.pos).angle();
    let side = if normalize_angle(p.body - post_angle) > 0.0 {
        PI / 2.0
    } else {
        -PI / 2.0
    };
    post + Vec2::polar(collision + 0.1, post_angle + side)
}

/// Body_GoToPoint2010 with librcsc's defaults ([`GoToPoint::new`]). `None` means librcsc's dummy
/// `turn 0` and a failed behaviour.
pub fn go_to_point(
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    target: Vec2,
    dist_thr: f64,
    max_power: f64,
) -> Option<Command> {
    GoToPoint::new(target, dist_thr, max_power).command(state, cfg, me)
}

// ---------------------------------------------------------------------------------------------
// Reach estimates of other players (librcsc's FieldAnalyzer / PlayerType helpers)
// ---------------------------------------------------------------------------------------------

/// Cumulative full-power dash distances from rest of one player type (`PlayerType`'s dash
/// distance table), for `cyclesToReachDistance`.
#[derive(Clone, Copy)]
struct DashTable {
    cum: [f64; 33],
    vmax: f64,
}

/// The dash tables of the player types met during one skill call (HFO uses type 0 only), so
/// that the per-course and per-candidate reach checks do not rebuild them.
struct DashTables {
    ty: [usize; 4],
    tab: [DashTable; 4],
    n: usize,
}

impl DashTables {
    fn new() -> DashTables {
        DashTables {
            ty: [0; 4],
            tab: [DashTable {
                cum: [0.0; 33],
                vmax: 1.0,
            }; 4],
            n: 0,
        }
    }

    fn get(&mut self, cfg: &SimConfig, player_type: usize) -> DashTable {
        if let Some(k) = self.ty[..self.n].iter().position(|&t| t == player_type) {
            return self.tab[k];
        }
        let t = DashTable::new(cfg, &cfg.player_types[player_type]);
        if self.n < self.ty.len() {
            self.ty[self.n] = player_type;
            self.tab[self.n] = t;
            self.n += 1;
        }
        t
    }
}

impl DashTable {
    fn new(cfg: &SimConfig, ty: &PlayerType) -> DashTable {
        let accel = (cfg.dash.max_dash_power * ty.dash_power_rate * ty.effort_max)
            .min(cfg.player.player_accel_max);
        let mut cum = [0.0; 33];
        let (mut v, mut x) = (0.0, 0.0);
        for c in cum.iter_mut().skip(1) {
            v = (v + accel).min(ty.player_speed_max);
            x += v;
            *c = x;
            v *= ty.player_decay;
        }
        DashTable {
            cum,
            vmax: real_speed_max(cfg, ty).max(1e-3),
        }
    }

    /// `cycles(dist) > c`, in O(1) for short horizons.
    #[inline]
    fn needs_more_than(&self, dist: f64, c: u32) -> bool {
        match self.cum.get(c as usize) {
            Some(&reach) => dist > 1e-9 && dist > reach,
            None => self.cycles(dist) > c,
        }
    }

    /// Cycles of full-power dashing from rest to cover `dist`.
    fn cycles(&self, dist: f64) -> u32 {
        if dist <= 1e-9 {
            return 0;
        }
        let last = self.cum.len() - 1;
        if dist > self.cum[last] {
            return last as u32 + ((dist - self.cum[last]) / self.vmax).ceil() as u32;
        }
        self.cum.partition_point(|&c| c < dist) as u32
    }
}

/// `FieldAnalyzer::predict_player_turn_cycle`: turns a player needs before dashing toward a
/// target `target_dist` away in direction `target_angle` (radians), with a turn margin of
/// max(15°, asin(dist_thr/dist)) and (if `back`) a backward dash for targets closer than 5 m.
#[allow(clippy::too_many_arguments)]
fn predict_turn_cycles(
    cfg: &SimConfig,
    ty: &PlayerType,
    body: f64,
    speed: f64,
    target_dist: f64,
    target_angle: f64,
    dist_thr: f64,
    back: bool,
) -> u32 {
    let mut diff = normalize_angle(target_angle - body).abs() / DEG;
    if back
        && target_dist < 5.0
        && diff > 90.0
        && cfg.dash.min_dash_power < -cfg.dash.max_dash_power + 1.0
    {
        diff = (diff - 180.0).abs();
    }
    let margin = if dist_thr < target_dist {
        (dist_thr / target_dist).asin().max(15.0 * DEG) / DEG
    } else {
        180.0
    };
    let mut n = 0;
    let mut sp = speed;
    while diff > margin && n < 16 {
        diff -= max_turn_deg(cfg, ty, sp);
        sp *= ty.player_decay;
        n += 1;
    }
    n
}

/// Cycles a player needs to get within `margin` of `target`: librcsc-style turn count (turn
/// margin max(15°, asin(margin/dist))) plus full-power dashes from rest, +1 when it turns (the
/// estimate HFO's generators use).
pub fn reach_cycles(cfg: &SimConfig, p: &PlayerState, target: Vec2, margin: f64) -> u32 {
    let ty = ptype(cfg, p);
    let rel = target - p.pos;
    let dist = rel.norm();
    if dist <= margin {
        return 0;
    }
    let turns = predict_turn_cycles(
        cfg,
        ty,
        p.body,
        p.vel.norm(),
        dist,
        rel.angle(),
        margin,
        true,
    );
    let dashes = DashTable::new(cfg, ty).cycles(dist - margin);
    dashes + if turns > 0 { turns + 1 } else { 0 }
}

// ---------------------------------------------------------------------------------------------
// Self-intercept table and Body_Intercept
// ---------------------------------------------------------------------------------------------

/// One entry of the self-intercept table: how this player gets the ball within control range at
/// cycle [`InterceptStep::cycle`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InterceptStep {
    /// The future cycle (1 = after the next server step).
    pub cycle: u32,
    /// Turn cycles first.
    pub turns: u32,
    /// Dash cycles after the turns (0: the ball comes within reach while coasting).
    pub dashes: u32,
    /// Dash direction relative to the body, degrees (0, ±45, ±90).
    pub dash_dir: f64,
    /// Backward dashes (negative power) after turning the back toward the ball.
    pub back: bool,
    /// Power of the first dash, ≥ 0 (negated when `back`).
    pub power: f64,
    /// Global body direction to turn to before dashing (radians); the body when `turns == 0`.
    pub face: f64,
    /// The ball's predicted position at `cycle`.
    pub ball: Vec2,
}

impl InterceptStep {
    /// Turn plus dash cycles.
    pub fn steps(&self) -> u32 {
        self.turns + self.dashes
    }
}

/// librcsc's self-intercept table (`intercept_table.cpp`, `self_intercept_v13.cpp`, simplified):
/// for each future cycle n = 1..=100 of the ball's predicted (noise-free) path, the minimal turn +
/// dash cycles with which this player, using its real dash model (effort, dash power rate,
/// direction rates, decay, turn inertia), brings the ball within
/// kickable_area − [`KICKABLE_BUFFER`] − [`INTERCEPT_BUFFER`] by cycle n.
///
/// Modes per cycle: coasting (0 dashes); turns then forward dashes; turns then backward dashes
/// (negative power, only when the ball point is within 5 m and stamina is above the recovery
/// threshold + 500); 45°/90° side dashes without turning (only for n ≤ 3). Among the modes the
/// fewest steps win (ties: forward, side, back, then the lower first-dash power). The dash displacement uses the closed form
/// Σ (1 − decayᵏ)/(1 − decay) per full-power dash, which is exact while the speed caps do not bind.
/// The prediction stops when the ball is more than 5 m outside the pitch.
#[derive(Clone, Debug)]
pub struct InterceptTable {
    steps: [Option<InterceptStep>; INTERCEPT_MAX_CYCLE + 1],
    computed: usize,
    first: Option<usize>,
}

impl InterceptTable {
    /// The whole table (all cycles up to the horizon).
    pub fn new(state: &MatchState, cfg: &SimConfig, me: usize) -> InterceptTable {
        InterceptTable::compute(state, cfg, me, true)
    }

    /// Computes the table; with `full == false` it stops at the first reachable cycle.
    pub fn compute(state: &MatchState, cfg: &SimConfig, me: usize, full: bool) -> InterceptTable {
        InterceptTable::compute_with(state, cfg, me, full, false)
    }

    /// As [`InterceptTable::compute`]; with `goalie_mode`, a goalie's ball points inside its own
    /// penalty area after an opponent's touch count as reached within the catchable area less
    /// 0.15 (librcsc's goalie mode, what `interceptTable().selfStep()` reports to the goalie's
    /// decisions). [`intercept`] executes on the table without it: librcsc's `Body_Intercept`
    /// candidate choice (`getBestIntercept`) is approximated by the first field-radius entry,
    /// which reproduces HFO's goalie in oracle trace L.
    pub fn compute_with(
        state: &MatchState,
        cfg: &SimConfig,
        me: usize,
        full: bool,
        goalie_mode: bool,
    ) -> InterceptTable {
        let use_goalie_mode = goalie_mode;
        let mut t = InterceptTable {
            steps: [None; INTERCEPT_MAX_CYCLE + 1],
            computed: 0,
            first: None,
        };
        let p = &state.players[me];
        let ty = ptype(cfg, p);
        let d = ty.player_decay;
        let bd = cfg.ball.decay;
        let r_field = cfg.kickable_area(ty) - KICKABLE_BUFFER - INTERCEPT_BUFFER;
        // librcsc's goalie mode (`SelfInterceptV13`): a goalie after an opponent's touch, for a
        // ball point inside its own penalty area, controls the ball within the catchable area
        // (1.30) less a 0.15 buffer.
        let r_goalie = catchable_area(cfg) - 0.15;
        let own = -side_sign(p.id.side);
        let goalie_mode = |b: Vec2| {
            use_goalie_mode
                && p.goalie
                && own * b.x >= HALF_LENGTH - PENALTY_AREA_LENGTH
                && b.y.abs() <= PENALTY_AREA_WIDTH * 0.5
                && match state.referee.holder {
                    crate::sim::state::Holder::Player(id) => id.side != p.id.side,
                    crate::sim::state::Holder::Nobody => true,
                }
        };
        let per_power = p.effort * ty.dash_power_rate;
        let a_full = (cfg.dash.max_dash_power * per_power).min(cfg.player.player_accel_max);
        // Cumulative turn capacity (degrees) after k turn cycles.
        let mut cum_turn = [0.0; 9];
        let mut sp = p.vel.norm();
        for k in 1..cum_turn.len() {
            cum_turn[k] = cum_turn[k - 1] + max_turn_deg(cfg, ty, sp);
            sp *= d;
        }
        // librcsc `SelfInterceptV13::canBackDashChase`: a backward dash is considered when the
        // ball point lies 100° or more off the body, within 5 cycles, or, for a goalie chasing an
        // opponent's ball, within 15 cycles while the ball point is within 21 m of its goal; and
        // only while the stamina after that many full back dashes (2 × 100 each) and recoveries
        // stays 205 above the recovery threshold.
        let goal_x = -side_sign(p.id.side) * HALF_LENGTH;
        let opp_ball = match state.referee.holder {
            crate::sim::state::Holder::Player(id) => id.side != p.id.side,
            crate::sim::state::Holder::Nobody => true,
        };
        let inc = ty.stamina_inc_max * p.recovery;
        let back_chase = |n: usize, w: Vec2, bp: Vec2| -> bool {
            if normalize_angle(w.angle() - p.body).abs() < 100.0 * DEG {
                return false;
            }
            if n >= 5 {
                if !(p.goalie && opp_ball) || n >= 15 {
                    return false;
                }
                if bp.dist(Vec2::new(goal_x, 0.0)) > 21.0 {
                    return false;
                }
            }
            let left =
                p.stamina + cfg.dash.min_dash_power * 2.0 * n as f64 + inc * (n as f64 - 1.0);
            left >= recover_thr_value(cfg) + 205.0
        };
        // g[m] = Σ_{q=1..m} (1 − dᵠ)/(1 − d): displacement of m full dashes ending at cycle n.
        let mut g = [0.0; INTERCEPT_MAX_CYCLE + 1];
        let mut dk = 1.0;
        let (mut bp, mut bv) = (state.ball.pos, state.ball.vel);
        let (mut cp, mut cv) = (p.pos, p.vel);
        for n in 1..=INTERCEPT_MAX_CYCLE {
            bp += bv;
            bv = bv * bd;
            cp += cv;
            cv = cv * d;
            dk *= d;
            g[n] = g[n - 1] + (1.0 - dk) / (1.0 - d);
            t.computed = n;
            if bp.x.abs() > HALF_LENGTH + 5.0 || bp.y.abs() > crate::sim::field::HALF_WIDTH + 5.0 {
                break;
            }
            let r = if goalie_mode(bp) { r_goalie } else { r_field };
            let w = bp - cp;
            let dist = w.norm();
            let step = if dist <= r {
                Some(InterceptStep {
                    cycle: n as u32,
                    turns: 0,
                    dashes: 0,
                    dash_dir: 0.0,
                    back: false,
                    power: 0.0,
                    face: p.body,
                    ball: bp,
                })
            } else if dist - r > a_full * g[n] + 1e-12 {
                None
            } else {
                let mode = Mode {
                    n,
                    w,
                    dist,
                    r,
                    g: &g,
                    cum_turn: &cum_turn,
                };
                let mut best: Option<(u32, u32, InterceptStep)> = None;
                let mut consider = |cand: Option<InterceptStep>, rank: u32| {
                    if let Some(c) = cand {
                        let key = (c.steps(), rank);
                        let better = best.is_none_or(|(s, k, b)| {
                            key < (s, k) || (key == (s, k) && c.power < b.power - 1e-9)
                        });
                        if better {
                            best = Some((key.0, key.1, c));
                        }
                    }
                };
                // librcsc plans either the backward chase (when allowed) or the forward one.
                let back = back_chase(n, w, bp);
                if !back {
                    consider(
                        mode.plan(p.body, a_full, per_power, 0.0, true, false, bp),
                        0,
                    );
                }
                if n <= 3 {
                    for dir in [45.0, -45.0, 90.0, -90.0] {
                        let rate = dash_dir_rate(cfg, dir);
                        consider(
                            mode.plan(
                                p.body + dir * DEG,
                                a_full * rate,
                                per_power * rate,
                                dir,
                                false,
                                false,
                                bp,
                            ),
                            1,
                        );
                    }
                }
                if back {
                    consider(
                        mode.plan(p.body + PI, a_full, per_power, 0.0, true, true, bp),
                        2,
                    );
                }
                best.map(|(_, _, s)| s)
            };
            if let Some(s) = step {
                t.steps[n] = Some(s);
                if t.first.is_none() {
                    t.first = Some(n);
                    if !full {
                        break;
                    }
                }
            }
        }
        t
    }

    /// The entry for cycle `n` (1..=100), `None` if unreachable or not computed.
    pub fn at(&self, n: usize) -> Option<&InterceptStep> {
        self.steps.get(n).and_then(|s| s.as_ref())
    }

    /// The fastest reachable cycle, if any within the horizon.
    pub fn first(&self) -> Option<&InterceptStep> {
        self.first.and_then(|n| self.at(n))
    }

    /// Cycles the table covers (the prediction stops early for a ball leaving the pitch).
    pub fn len(&self) -> usize {
        self.computed
    }

    /// `true` when no cycle was computed.
    pub fn is_empty(&self) -> bool {
        self.computed == 0
    }
}

/// One cycle's geometry for the intercept modes.
struct Mode<'a> {
    n: usize,
    w: Vec2,
    dist: f64,
    r: f64,
    g: &'a [f64; INTERCEPT_MAX_CYCLE + 1],
    cum_turn: &'a [f64; 9],
}

impl Mode<'_> {
    /// Dashing with heading `heading` (after optional turns toward the ball point), with full-power
    /// acceleration `a_full` and acceleration `per_power` per power unit.
    #[allow(clippy::too_many_arguments)]
    fn plan(
        &self,
        heading: f64,
        a_full: f64,
        per_power: f64,
        dash_dir: f64,
        allow_turn: bool,
        back: bool,
        ball: Vec2,
    ) -> Option<InterceptStep> {
        if a_full <= 0.0 {
            return None;
        }
        let phi = normalize_angle(self.w.angle() - heading).abs();
        let tol = (self.r / self.dist).min(1.0).asin();
        let turns = if phi <= tol {
            0
        } else if !allow_turn {
            return None;
        } else {
            let need = (phi - tol) / DEG;
            (1..self.cum_turn.len()).find(|&k| self.cum_turn[k] >= need)?
        };
        if turns >= self.n {
            return None;
        }
        let rho = if turns == 0 {
            phi
        } else {
            (phi - self.cum_turn[turns] * DEG).max(0.0)
        };
        let lat = self.dist * rho.sin();
        let along = self.dist * rho.cos() - (self.r * self.r - lat * lat).max(0.0).sqrt();
        let need = along.max(0.0);
        let m = self.n - turns;
        let g = self.g;
        if a_full * g[m] < need - 1e-12 {
            return None;
        }
        // Fewest dashes (done first, then coasting): a·(g[m] − g[m − k]) ≥ need.
        let (mut lo, mut hi) = (1usize, m);
        while lo < hi {
            let k = (lo + hi) / 2;
            if a_full * (g[m] - g[m - k]) >= need - 1e-12 {
                hi = k;
            } else {
                lo = k + 1;
            }
        }
        let k = lo;
        let cover = g[m] - g[m - k];
        // librcsc's one-step prediction (`predictOneDash`) picks the power that puts the ball in
        // reach; its short and long steps (`predictTurnDashShort`, `predictLongStep`) dash at the
        // (stamina-safe) maximum power.
        let power = if cover > 0.0 && self.n == 1 {
            (need / (per_power * cover)).min(a_full / per_power)
        } else {
            a_full / per_power
        };
        let face = if turns == 0 {
            normalize_angle(heading - if back { PI } else { 0.0 } - dash_dir * DEG)
        } else if back {
            normalize_angle(self.w.angle() + PI)
        } else {
            self.w.angle()
        };
        Some(InterceptStep {
            cycle: self.n as u32,
            turns: turns as u32,
            dashes: k as u32,
            dash_dir,
            back,
            power,
            face,
            ball,
        })
    }
}

/// Body_Intercept2009 (simplified, see the module doc). `None` when the ball is already kickable.
///
/// * No cycle reachable within 100: go to the ball's resting point (`go_to_point`, thr 2 m,
///   power 100).
/// * The fastest entry needs no dash (the ball comes to the player): turn toward (50.5, 0.75·y)
///   in the own frame (upfield).
/// * It needs turns: turn toward the intercept point (the back toward it in back mode).
/// * Otherwise dash with the entry's power and direction, limited so that stamina stays above the
///   recovery threshold (a `turn 0` when nothing is left).
pub fn intercept(state: &MatchState, cfg: &SimConfig, me: usize) -> Option<Command> {
    if is_kickable(state, cfg, me) {
        return None;
    }
    let p = &state.players[me];
    let ty = ptype(cfg, p);
    let table = InterceptTable::compute(state, cfg, me, false);
    let Some(e) = table.first() else {
        let rest = inertia_point(state.ball.pos, state.ball.vel, cfg.ball.decay, 100);
        return Some(
            go_to_point(state, cfg, me, rest, 2.0, 100.0).unwrap_or(Command::Turn { moment: 0.0 }),
        );
    };
    if e.steps() == 0 {
        let s = side_sign(p.id.side);
        let face = Vec2::new(s * 50.5, 0.75 * p.pos.y);
        return Some(turn_to_point(p, ty, face));
    }
    if e.turns > 0 {
        let deg = normalize_angle(e.face - p.body) / DEG;
        return Some(turn_command(p, ty, deg));
    }
    let power = safety_dash_power(p, cfg, if e.back { -e.power } else { e.power });
    if power.abs() < 1e-3 {
        return Some(Command::Turn { moment: 0.0 });
    }
    Some(dash_command(state, cfg, me, power, e.dash_dir))
}

// ---------------------------------------------------------------------------------------------
// Kicks: single kicks, the kick table (Body_SmartKick), hold
// ---------------------------------------------------------------------------------------------

/// The kick along unit direction `u` closest to `speed` that one kick with maximal acceleration
/// `a_max` can give a ball moving at `vb`: (achieved speed ≤ `s_max`, ball acceleration), or
/// `None` when no kick sends the ball along `u` (librcsc's `calc_max_velocity` circle–ray test).
/// Speeds above `s_max` are reachable too: the server scales them down along the same direction.
#[inline]
fn kick_along(u: Vec2, speed: f64, vb: Vec2, a_max: f64, s_max: f64) -> Option<(f64, Vec2)> {
    let uv = u.dot(vb);
    let disc = a_max * a_max - (vb.norm2() - uv * uv);
    if disc < 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    let (lo, hi) = (uv - sq, uv + sq);
    if hi <= 0.0 {
        return None;
    }
    let s = speed.min(s_max).clamp(lo.max(0.0), hi);
    Some((s.min(s_max), u * s - vb))
}

/// The fastest speed (≤ `s_max`) one kick can give along `u`, 0 if none.
#[inline]
fn max_speed_along(u: Vec2, vb: Vec2, a_max: f64, s_max: f64) -> f64 {
    kick_along(u, s_max, vb, a_max, s_max).map_or(0.0, |(s, _)| s)
}

/// The kick that gives the ball velocity `want` after this cycle if one kick can, else the kick
/// closest to it along `want`'s direction; returns the command and the speed it achieves along
/// that direction (0 if it cannot even point the ball there: then the ball is slowed down).
pub fn kick_for_velocity(
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    want: Vec2,
) -> (Command, f64) {
    let p = &state.players[me];
    let ty = ptype(cfg, p);
    let rate = kick_rate(cfg, ty, p.pos, p.body, state.ball.pos);
    let a_max = max_kick_accel(cfg, rate);
    let vb = state.ball.vel;
    let need = want - vb;
    if need.norm() <= a_max {
        return (
            kick_command(p, need, rate),
            want.norm().min(cfg.ball.speed_max),
        );
    }
    let u = unit(want).unwrap_or(Vec2::polar(1.0, p.body));
    match kick_along(u, want.norm(), vb, a_max, cfg.ball.speed_max) {
        Some((s, a)) => (kick_command(p, a, rate), s),
        None => {
            let a = unit(-vb).map_or(Vec2::ZERO, |d| d * a_max.min(vb.norm()));
            (kick_command(p, a, rate), 0.0)
        }
    }
}

/// Number of kick-table states: 12 near + 15 middle + 20 far.
const KICK_STATES: usize = 47;

/// The kick table's candidate ball positions around the player (body-relative, rotated to the
/// global frame) and their kick rates.
struct KickStates {
    off: [Vec2; KICK_STATES],
    rate: [f64; KICK_STATES],
}

impl KickStates {
    fn new(cfg: &SimConfig, ty: &PlayerType, body: f64) -> KickStates {
        let base = ty.player_size + cfg.ball.size;
        let lo = base + 0.1;
        let hi = cfg.kickable_area(ty) - 0.2;
        let ring = |frac: f64| (base + ty.kickable_margin * frac).clamp(lo, hi.max(lo));
        let rings = [(ring(0.3), 12usize), (ring(0.5), 15), (ring(0.7), 20)];
        let mut off = [Vec2::ZERO; KICK_STATES];
        let mut rate = [0.0; KICK_STATES];
        let mut i = 0;
        for (dist, divs) in rings {
            for k in 0..divs {
                let a = -PI + 2.0 * PI * k as f64 / divs as f64;
                off[i] = Vec2::polar(dist, body + a);
                let gap = dist - base;
                rate[i] = ty.kick_power_rate
                    * (1.0 - 0.25 * a.abs() / PI - 0.25 * gap / ty.kickable_margin);
                i += 1;
            }
        }
        KickStates { off, rate }
    }
}

/// A planned kick sequence of Body_SmartKick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KickPlan {
    /// Kicks in the plan (1–3); only the first is sent now.
    pub kicks: u32,
    /// The first kick.
    pub command: Command,
    /// Ball speed the last kick achieves toward the target.
    pub speed: f64,
}

/// `true` if an opponent could take a ball at `x` one cycle after `lead` cycles from now.
fn state_threatened(state: &MatchState, cfg: &SimConfig, me: usize, x: Vec2, lead: u32) -> bool {
    let s = side_sign(state.players[me].id.side);
    opponents(state, me).any(|o| {
        let oty = ptype(cfg, o);
        let q = inertia_point(o.pos, o.vel, oty.player_decay, lead);
        let control = if o.goalie && in_their_penalty_area(x * s) {
            catchable_area(cfg)
        } else {
            cfg.kickable_area(oty)
        };
        q.dist(x) < control + 0.1
    })
}

/// A kick-table position outside the (full) pitch (librcsc's `OUT_OF_PITCH` state flag; librcsc
/// knows nothing of HFO's half-field area, so positions at x < 0 stay allowed).
#[inline]
fn out_of_pitch(x: Vec2) -> bool {
    x.x.abs() > HALF_LENGTH || x.y.abs() > crate::sim::field::HALF_WIDTH
}

/// The goalie's catchable reach, √(l² + (w/2)²) = 1.30 m by default (`catchableArea`).
#[inline]
fn catchable_area(cfg: &SimConfig) -> f64 {
    let c = &cfg.catch;
    (c.catchable_area_l * c.catchable_area_l + 0.25 * c.catchable_area_w * c.catchable_area_w)
        .sqrt()
}

/// The kick table search of Body_SmartKick: a sequence of at most `max_kicks` kicks whose last
/// one sends the ball toward `target` at `speed` (≥ `thr`). One kick is used whenever it reaches
/// `thr`; otherwise 2-kick, then 3-kick sequences through the table's intermediate positions (the
/// ball must stay kickable and clear of the body after every kick, and out of opponents' reach);
/// the fastest final speed wins. `None`: not kickable, or no sequence reaches `thr`.
#[allow(clippy::needless_range_loop)] // the state arrays are indexed in parallel
pub fn plan_smart_kick(
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    target: Vec2,
    speed: f64,
    thr: f64,
    max_kicks: u32,
) -> Option<KickPlan> {
    if !is_kickable(state, cfg, me) || !target.is_finite() {
        return None;
    }
    let p = &state.players[me];
    let ty = ptype(cfg, p);
    let s_max = cfg.ball.speed_max;
    let speed = if speed.is_finite() {
        speed.clamp(0.001, s_max)
    } else {
        s_max
    };
    let thr = if thr.is_finite() {
        thr.clamp(0.0, speed)
    } else {
        speed
    };
    let (b0, vb0) = (state.ball.pos, state.ball.vel);
    let rate0 = kick_rate(cfg, ty, p.pos, p.body, b0);
    if rate0 <= 0.0 {
        return None;
    }
    let a0 = max_kick_accel(cfg, rate0);
    let dir_of = |from: Vec2| unit(target - from).unwrap_or(Vec2::polar(1.0, p.body));
    // One kick.
    if let Some((s, a)) = kick_along(dir_of(b0), speed, vb0, a0, s_max).filter(|&(s, _)| s >= thr) {
        return Some(KickPlan {
            kicks: 1,
            command: kick_command(p, a, rate0),
            speed: s,
        });
    }
    if max_kicks < 2 {
        return None;
    }
    let bd = cfg.ball.decay;
    let d = ty.player_decay;
    let ks = KickStates::new(cfg, ty, p.body);
    let p1 = p.pos + p.vel;
    let p2 = p1 + p.vel * d;
    let mut ok1 = [false; KICK_STATES];
    let mut acc1 = [Vec2::ZERO; KICK_STATES];
    // Two kicks. The fastest final speed (capped at `speed`) wins; the first to reach the cap
    // ends the search.
    let mut best: Option<(f64, Vec2)> = None;
    for i in 0..KICK_STATES {
        let x1 = p1 + ks.off[i];
        let v1 = x1 - b0;
        let a = v1 - vb0;
        if a.norm() > a0
            || v1.norm() > s_max
            || out_of_pitch(x1)
            || state_threatened(state, cfg, me, x1, 1)
        {
            continue;
        }
        ok1[i] = true;
        acc1[i] = a;
        let s =
            max_speed_along(dir_of(x1), v1 * bd, max_kick_accel(cfg, ks.rate[i]), s_max).min(speed);
        if best.is_none_or(|(bs, _)| s > bs + 1e-9) {
            best = Some((s, a));
            if s >= speed {
                break;
            }
        }
    }
    if let Some((s, a)) = best.filter(|&(s, _)| s >= thr) {
        return Some(KickPlan {
            kicks: 2,
            command: kick_command(p, a, rate0),
            speed: s,
        });
    }
    if max_kicks < 3 {
        return None;
    }
    // Three kicks: per-state data of the positions after the second kick first.
    let mut ok2 = [false; KICK_STATES];
    let mut x2s = [Vec2::ZERO; KICK_STATES];
    let mut u2s = [Vec2::ZERO; KICK_STATES];
    let mut a2s = [0.0; KICK_STATES];
    for j in 0..KICK_STATES {
        let x2 = p2 + ks.off[j];
        x2s[j] = x2;
        ok2[j] = !out_of_pitch(x2) && !state_threatened(state, cfg, me, x2, 2);
        u2s[j] = dir_of(x2);
        a2s[j] = max_kick_accel(cfg, ks.rate[j]);
    }
    let s_max2 = s_max * s_max;
    let mut best: Option<(f64, Vec2)> = None;
    'first: for i in 0..KICK_STATES {
        if !ok1[i] {
            continue;
        }
        let x1 = p1 + ks.off[i];
        let vb1 = (x1 - b0) * bd;
        let a1 = max_kick_accel(cfg, ks.rate[i]);
        let a1sq = a1 * a1;
        for j in 0..KICK_STATES {
            if !ok2[j] {
                continue;
            }
            let v2 = x2s[j] - x1;
            if (v2 - vb1).norm2() > a1sq || v2.norm2() > s_max2 {
                continue;
            }
            let vb2 = v2 * bd;
            // |final velocity| ≤ |vb2| + a: skip pairs that cannot beat the best.
            let need = best.map_or(0.0, |(bs, _)| bs + 1e-9) - a2s[j];
            if need > 0.0 && vb2.norm2() <= need * need {
                continue;
            }
            let s = max_speed_along(u2s[j], vb2, a2s[j], s_max).min(speed);
            if best.is_none_or(|(bs, _)| s > bs + 1e-9) {
                best = Some((s, acc1[i]));
                if s >= speed {
                    break 'first;
                }
            }
        }
    }
    match best {
        Some((s, a)) if s >= thr => Some(KickPlan {
            kicks: 3,
            command: kick_command(p, a, rate0),
            speed: s,
        }),
        _ => None,
    }
}

/// Body_SmartKick(target, speed, 0.99·speed, 3 kicks): the first kick of the [`plan_smart_kick`]
/// sequence and `true`; without a sequence, [`hold_ball_facing`] the target and `false`.
/// `None` if the ball is not kickable.
pub fn smart_kick(
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    target: Vec2,
    speed: f64,
) -> Option<(Command, bool)> {
    smart_kick_with(state, cfg, me, target, speed, 0.99 * speed, 3)
}

/// Body_SmartKick with an explicit speed threshold and kick count.
pub fn smart_kick_with(
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    target: Vec2,
    speed: f64,
    thr: f64,
    max_kicks: u32,
) -> Option<(Command, bool)> {
    if !is_kickable(state, cfg, me) {
        return None;
    }
    match plan_smart_kick(state, cfg, me, target, speed, thr, max_kicks) {
        Some(plan) => Some((plan.command, true)),
        None => Some((hold_ball_facing(state, cfg, me, target)?, false)),
    }
}

/// Keeps the ball near the body, facing the attacked goal. See [`hold_ball_facing`].
pub fn hold_ball(state: &MatchState, cfg: &SimConfig, me: usize) -> Option<Command> {
    let s = side_sign(state.players[me].id.side);
    hold_ball_facing(state, cfg, me, Vec2::new(s * HALF_LENGTH, 0.0))
}

/// Keeps the ball near the body (a simplified `Body_HoldBall2008`). `None` if not kickable.
///
/// 1. If the ball stays kickable next cycle without a kick (clear of the body, out of opponents'
///    reach), turn toward `face`.
/// 2. Otherwise kick it to the best keep point among the kick table's positions around the
///    player's next position that one kick reaches: far from opponents, still kickable the cycle
///    after, slow, in front of the body.
/// 3. Otherwise slow the ball down as much as one kick can.
pub fn hold_ball_facing(
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    face: Vec2,
) -> Option<Command> {
    if !is_kickable(state, cfg, me) {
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
    let d1 = b1.dist(p1);
    if d1 > clear && d1 < keep && !state_threatened(state, cfg, me, b1, 1) {
        return Some(if face.is_finite() && face.dist2(p.pos) > 1e-12 {
            turn_to_point(p, ty, face)
        } else {
            Command::Turn { moment: 0.0 }
        });
    }
    let rate0 = kick_rate(cfg, ty, p.pos, p.body, b0);
    let a0 = max_kick_accel(cfg, rate0);
    let ks = KickStates::new(cfg, ty, p.body);
    let mut best: Option<(f64, Vec2)> = None;
    for i in 0..KICK_STATES {
        let x1 = p1 + ks.off[i];
        let v1 = x1 - b0;
        let a = v1 - vb0;
        if a.norm() > a0 || out_of_pitch(x1) {
            continue;
        }
        let opp = opponents(state, me)
            .map(|o| inertia_point(o.pos, o.vel, ptype(cfg, o).player_decay, 1).dist(x1))
            .fold(10.0f64, f64::min);
        let x2 = x1 + v1 * bd;
        let d2 = x2.dist(p2);
        let still = if d2 > clear && d2 < keep { 3.0 } else { 0.0 };
        let front = (ks.off[i].angle() - p.body).cos();
        let score = 4.0 * opp.min(5.0) + still - 2.0 * v1.norm() + 0.5 * front;
        if best.is_none_or(|(bs, _)| score > bs) {
            best = Some((score, a));
        }
    }
    if let Some((_, a)) = best {
        return Some(kick_command(p, a, rate0));
    }
    let a = unit(-vb0).map_or(Vec2::ZERO, |u| u * a0.min(vb0.norm()));
    Some(kick_command(p, a, rate0))
}

// ---------------------------------------------------------------------------------------------
// SHOOT: HFO's ShootGenerator
// ---------------------------------------------------------------------------------------------

/// One shot course of the shoot generator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShotCourse {
    /// Index of the target among the 25 (0 = the −y post side in the own frame).
    pub index: usize,
    /// Target point on the goal line (global frame).
    pub target: Vec2,
    /// First ball speed, m/cycle.
    pub speed: f64,
    /// Cycles the ball needs to reach the target.
    pub ball_steps: u32,
    /// One kick reaches `speed`.
    pub one_kick: bool,
    /// The goalie can never get near the course.
    pub goalie_never_reach: bool,
    /// No field opponent can ever get near the course.
    pub opponent_never_reach: bool,
    /// `evaluateCourses` score.
    pub score: f64,
}

/// HFO's `ShootGenerator` (`hfo.md` §5.4, `npc.md` §4.2): the best-scoring shot course, or `None`
/// when the ball is not kickable, there is no course, or (`limit_30m`, the NPC's strict shoot)
/// the player is more than 30 m from the goal centre. HFO's SHOOT action uses `limit_30m = false`.
///
/// 25 targets between the posts inset by min(1.5, 0.6 + 0.042·dist); for each, first speeds from
/// max((d + 5)·0.06, one-kick maximum, 1.5) in steps of 0.3 up to 3.0 until a course is safe from
/// the goalie and every opponent for good; courses are rejected when the goalie (inertia point +
/// dash/turn cycles, catch area 1.30 m in the penalty area, 2 % distance noise allowance) or a
/// field opponent can get there before the ball (a course the ball can never complete, from more
/// than 50 m out, counts as a one-step course without checks, as in librcsc). Score (1 + 50·one
/// kick + 100·goalie never + 100·opponents never) · goalie_rate · y_rate; ties go to the first
/// generated course.
pub fn best_shot_course(
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    limit_30m: bool,
) -> Option<ShotCourse> {
    if !is_kickable(state, cfg, me) {
        return None;
    }
    let p = &state.players[me];
    let ty = ptype(cfg, p);
    let s = side_sign(p.id.side);
    let goal = Vec2::new(s * HALF_LENGTH, 0.0);
    if limit_30m && p.pos.dist(goal) > 30.0 {
        return None;
    }
    let (b0, vb0) = (state.ball.pos, state.ball.vel);
    let bd = cfg.ball.decay;
    let s_max = cfg.ball.speed_max;
    let rate0 = kick_rate(cfg, ty, p.pos, p.body, b0);
    let a0 = max_kick_accel(cfg, rate0);
    // Targets in the own frame.
    let b0_own = b0 * s;
    let self_own = p.pos * s;
    let inset = |y: f64| (0.6 + 0.042 * Vec2::new(HALF_LENGTH, y).dist(b0_own)).min(1.5);
    let y_lo = -GOAL_HALF_WIDTH + inset(-GOAL_HALF_WIDTH);
    let y_hi = GOAL_HALF_WIDTH - inset(GOAL_HALF_WIDTH);
    let x_own = if self_own.x > HALF_LENGTH - 1.0 && self_own.y.abs() < GOAL_HALF_WIDTH {
        self_own.x + 1.5
    } else {
        HALF_LENGTH
    };
    let goalie = opponents(state, me).find(|o| o.goalie);
    let goalie_angle = goalie.map(|g| (g.pos - b0).angle());
    let mut tables = DashTables::new();
    let mut best: Option<ShotCourse> = None;
    for i in 0..25 {
        let y_own = y_lo + (y_hi - y_lo) * i as f64 / 24.0;
        let target = Vec2::new(x_own, y_own) * s;
        let mv = target - b0;
        let dist = mv.norm();
        let Some(u) = unit(mv) else { continue };
        let one_max = max_speed_along(u, vb0, a0, s_max);
        let mut v = ((dist + 5.0) * (1.0 - bd)).max(one_max.max(1.5));
        loop {
            let over = v > s_max - 0.001;
            if over {
                v = s_max;
            }
            if let Some(mut c) = create_course(state, cfg, me, &mut tables, b0, u, dist, v) {
                c.index = i;
                c.target = target;
                c.one_kick = v <= one_max + 0.001;
                c.score = score_course(&c, u, goalie_angle, dist, y_own);
                if best.is_none_or(|b| c.score > b.score) {
                    best = Some(c);
                }
                if c.goalie_never_reach && c.opponent_never_reach {
                    break;
                }
            }
            if over {
                break;
            }
            v += 0.3;
        }
    }
    best
}

/// `evaluateCourses` for one course.
fn score_course(c: &ShotCourse, u: Vec2, goalie_angle: Option<f64>, dist: f64, y_own: f64) -> f64 {
    let mut score = 1.0;
    if c.one_kick {
        score += 50.0;
    }
    if c.goalie_never_reach {
        score += 100.0;
    }
    if c.opponent_never_reach {
        score += 100.0;
    }
    if let Some(ga) = goalie_angle {
        let var = if c.goalie_never_reach { 1.0 } else { 100.0 };
        let diff = normalize_angle(u.angle() - ga).abs() / DEG;
        score *= 1.0 - (-diff * diff / (2.0 * var)).exp();
    }
    if dist * dist > 64.0 {
        let yd = (y_own.abs() - 4.0).max(0.0);
        let w = GOAL_HALF_WIDTH - 1.5;
        score *= (-yd * yd / (2.0 * w * w)).exp();
    }
    score
}

/// `createShoot`: the course at first speed `v`, or `None` if an opponent gets there first.
#[allow(clippy::too_many_arguments)]
fn create_course(
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    tables: &mut DashTables,
    b0: Vec2,
    u: Vec2,
    dist: f64,
    v: f64,
) -> Option<ShotCourse> {
    let p = &state.players[me];
    let s = side_sign(p.id.side);
    // As in librcsc, a speed too low to ever reach the target (travel length −1) counts as a
    // one-step course, which skips the opponent checks (it happens from more than 50 m out).
    let steps = ball_travel_cycles(v, dist, cfg.ball.decay).map_or(0, |n| n.ceil().max(0.0) as u32);
    let mut c = ShotCourse {
        index: 0,
        target: Vec2::ZERO,
        speed: v,
        ball_steps: steps.max(1),
        one_kick: false,
        goalie_never_reach: true,
        opponent_never_reach: true,
        score: 0.0,
    };
    if steps <= 1 {
        return Some(c);
    }
    let move_angle = u.angle();
    for o in opponents(state, me) {
        if o.tackle_cycles > 0 {
            continue;
        }
        let own = o.pos * s;
        if own.x < HALF_LENGTH - PENALTY_AREA_LENGTH - 30.0
            || own.y.abs() > PENALTY_AREA_WIDTH * 0.5
        {
            continue;
        }
        if normalize_angle(move_angle - (o.pos - p.pos).angle()).abs() > PI / 2.0 {
            continue;
        }
        let table = tables.get(cfg, o.player_type);
        let reached = if o.goalie {
            goalie_can_catch(state, cfg, me, o, &table, b0, u, v, steps, &mut c)
        } else {
            opponent_can_reach(cfg, o, &table, b0, u, v, steps, &mut c)
        };
        if reached {
            return None;
        }
    }
    Some(c)
}

/// `FieldAnalyzer::estimate_min_reach_cycle`: the first cycle worth testing, or `None` ("never")
/// when the player is more than 1 m behind the ball's start along the course.
#[inline]
fn min_reach_cycle(pos: Vec2, speed_max: f64, b0: Vec2, u: Vec2) -> Option<u32> {
    let rel = pos - b0;
    let along = rel.dot(u);
    let lateral = (rel.x * u.y - rel.y * u.x).abs();
    (along >= -1.0).then(|| ((lateral / speed_max).floor() as u32).max(1))
}

/// `maybeGoalieCatch` with full-state knowledge (position counts 0).
#[allow(clippy::too_many_arguments)]
fn goalie_can_catch(
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    g: &PlayerState,
    table: &DashTable,
    b0: Vec2,
    u: Vec2,
    v: f64,
    steps: u32,
    course: &mut ShotCourse,
) -> bool {
    let gty = ptype(cfg, g);
    let Some(c0) = min_reach_cycle(g.pos, real_speed_max(cfg, gty), b0, u) else {
        return false;
    };
    let s = side_sign(state.players[me].id.side);
    let speed = g.vel.norm();
    let noise = g.pos.dist(state.players[me].pos) * 0.02;
    let bd = cfg.ball.decay;
    let gd = gty.player_decay;
    let catch = catchable_area(cfg);
    let (mut bdc, mut gdc) = (bd.powi(c0 as i32), gd.powi(c0 as i32));
    for c in c0..steps {
        let ball = b0 + u * (v * (1.0 - bdc) / (1.0 - bd));
        let gi = g.pos + g.vel * ((1.0 - gdc) / (1.0 - gd));
        bdc *= bd;
        gdc *= gd;
        let own = ball * s;
        if own.x > HALF_LENGTH {
            break;
        }
        let in_box = in_their_penalty_area(own);
        let control = if in_box {
            catch
        } else {
            cfg.kickable_area(gty)
        };
        let mut td = gi.dist(ball);
        if in_box {
            td -= noise;
        }
        if td - control - 0.15 < 0.001 {
            return true;
        }
        let mut dash_dist = td;
        if c > 1 {
            dash_dist -= control * 0.9;
            dash_dist *= 0.999;
        }
        if table.needs_more_than(dash_dist, c) {
            continue;
        }
        let n_dash = table.cycles(dash_dist);
        let n_turn = predict_turn_cycles(
            cfg,
            gty,
            g.body,
            speed,
            td,
            (ball - gi).angle(),
            control + 0.1,
            true,
        );
        let n_step = if n_turn == 0 {
            n_dash
        } else {
            n_turn + n_dash + 1
        };
        let bonus: i64 = if in_box { 0 } else { -1 };
        if (n_step as i64) <= c as i64 + bonus {
            return true;
        }
        if in_box && n_step <= c + 1 {
            course.goalie_never_reach = false;
        }
    }
    false
}

/// `opponentCanReach` with full-state knowledge.
#[allow(clippy::too_many_arguments)]
fn opponent_can_reach(
    cfg: &SimConfig,
    o: &PlayerState,
    table: &DashTable,
    b0: Vec2,
    u: Vec2,
    v: f64,
    steps: u32,
    course: &mut ShotCourse,
) -> bool {
    let oty = ptype(cfg, o);
    let Some(c0) = min_reach_cycle(o.pos, real_speed_max(cfg, oty), b0, u) else {
        return false;
    };
    let control = cfg.kickable_area(oty);
    let speed = o.vel.norm();
    let bd = cfg.ball.decay;
    let od = oty.player_decay;
    let (mut bdc, mut odc) = (bd.powi(c0 as i32), od.powi(c0 as i32));
    let mut maybe = false;
    for c in c0..steps {
        let ball = b0 + u * (v * (1.0 - bdc) / (1.0 - bd));
        let oi = o.pos + o.vel * ((1.0 - odc) / (1.0 - od));
        bdc *= bd;
        odc *= od;
        let td = oi.dist(ball);
        if td - control < 0.001 {
            return true;
        }
        let mut dash_dist = td;
        if c > 1 {
            dash_dist -= control * 0.8;
        }
        if table.needs_more_than(dash_dist, c) {
            continue;
        }
        let n_dash = table.cycles(dash_dist);
        let n_turn = predict_turn_cycles(
            cfg,
            oty,
            o.body,
            speed,
            td,
            (ball - oi).angle(),
            control,
            true,
        );
        let n_step = if n_turn == 0 {
            n_dash
        } else {
            n_turn + n_dash + 1
        };
        if n_step < c {
            return true;
        }
        if n_step <= c + 1 {
            maybe = true;
        }
    }
    if maybe {
        course.opponent_never_reach = false;
    }
    false
}

/// HFO's SHOOT: Body_SmartKick(best course target, speed, 0.99·speed, 3) of
/// [`best_shot_course`] without the 30 m limit. Not kickable: no command, `false`. No course:
/// `turn 0` and `false` (defined behaviour where HFO dereferences an empty list).
pub fn shoot(state: &MatchState, cfg: &SimConfig, me: usize) -> (Command, bool) {
    if !is_kickable(state, cfg, me) {
        return (Command::NoOp, false);
    }
    match best_shot_course(state, cfg, me, false) {
        Some(c) => smart_kick_with(state, cfg, me, c.target, c.speed, 0.99 * c.speed, 3)
            .unwrap_or((Command::Turn { moment: 0.0 }, false)),
        None => (Command::Turn { moment: 0.0 }, false),
    }
}

/// The shot target of a quick heuristic (the placeholder NPCs' fallback): 25 targets between the
/// inset posts, the one with the largest angular clearance from every opponent ahead of `from`,
/// ties to the one nearest the goal centre.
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
            let is_opp = (o.id.side == Side::Right) == my_side_left;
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

// ---------------------------------------------------------------------------------------------
// DRIBBLE: HFO's short-dribble generator; DRIBBLE_TO: Body_Dribble2008
// ---------------------------------------------------------------------------------------------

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
pub fn can_shoot_from(
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    pos: Vec2,
    is_self: bool,
) -> bool {
    let s = side_sign(state.players[me].id.side);
    let goal = Vec2::new(s * HALF_LENGTH, 0.0);
    if pos.dist(goal) > 17.0 {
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
            let dist = q.dist(pos).max(1e-6);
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
pub fn best_short_dribble(state: &MatchState, cfg: &SimConfig, me: usize) -> Option<DribblePlan> {
    if !is_kickable(state, cfg, me) || is_frozen(state, me) {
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
        let mut sp = p.vel.norm() * d;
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
                let n = vel.norm();
                if n > ty.player_speed_max {
                    vel = vel * (ty.player_speed_max / n);
                }
            }
            pos += vel;
            vel = vel * d;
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
            if v0.norm() > cfg.ball.speed_max || kick.norm() > a0 {
                continue;
            }
            let mut bp = b0;
            let mut bv = v0;
            let mut hits = false;
            for pc in path.iter().take(total as usize + 1).skip(1) {
                bp += bv;
                bv = bv * bd;
                if bp.dist(*pc) <= clear {
                    hits = true;
                    break;
                }
            }
            if hits || dribble_opponent_reaches(state, cfg, me, &mut tables, b0, trap, total) {
                continue;
            }
            let mut value = (trap * s).x + (40.0 - trap.dist(goal)).max(0.0);
            if can_shoot_from(state, cfg, me, end, true) {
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
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    tables: &mut DashTables,
    ball: Vec2,
    trap: Vec2,
    total: u32,
) -> bool {
    let s = side_sign(state.players[me].id.side);
    let trap_own = trap * s;
    let side = state.players[me].id.side;
    state.players.iter().any(|o| {
        if o.id.side == side || o.pos.dist(ball) > 20.0 || (o.pos.x - ball.x) * s < -4.0 {
            return false;
        }
        let oty = ptype(cfg, o);
        let control = if o.goalie && in_their_penalty_area(trap_own) {
            catchable_area(cfg)
        } else {
            cfg.kickable_area(oty)
        };
        let od = o.pos.dist(trap);
        let n_dash = tables
            .get(cfg, o.player_type)
            .cycles(od - 0.5 * control - 0.2);
        let n_turn = predict_turn_cycles(
            cfg,
            oty,
            o.body,
            o.vel.norm(),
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
pub fn dribble(state: &MatchState, cfg: &SimConfig, me: usize) -> (Command, bool) {
    let p = &state.players[me];
    let ty = ptype(cfg, p);
    if !is_kickable(state, cfg, me) {
        let mine = p.flags.kicked
            || (state.referee.holder == Holder::Player(p.id) && state.referee.untouched <= 8);
        let soon = || {
            InterceptTable::compute(state, cfg, me, false)
                .first()
                .is_some_and(|e| e.cycle <= 8)
        };
        if mine
            && soon()
            && let Some(c) = intercept(state, cfg, me)
        {
            return (c, true);
        }
        return (Command::Turn { moment: 0.0 }, false);
    }
    if let Some(plan) = best_short_dribble(state, cfg, me) {
        let s = side_sign(p.id.side);
        let face = Vec2::new(s * 42.0, 0.5 * p.pos.y);
        let off = normalize_angle((face - p.pos).angle() - p.body).abs();
        if off > 110.0 * DEG
            && !opponents(state, me).any(|o| o.pos.dist(p.pos) < 4.0)
            && ball_stays_kickable(state, cfg, me)
        {
            return (turn_to_point(p, ty, face), true);
        }
        return (plan.kick, true);
    }
    if let Some(r) = best_shot_course(state, cfg, me, true)
        .and_then(|c| smart_kick_with(state, cfg, me, c.target, c.speed, 0.99 * c.speed, 3))
    {
        return r;
    }
    (
        hold_ball(state, cfg, me).unwrap_or(Command::Turn { moment: 0.0 }),
        false,
    )
}

/// The ball is kickable next cycle (and clear of the body) if nobody kicks it now.
fn ball_stays_kickable(state: &MatchState, cfg: &SimConfig, me: usize) -> bool {
    let p = &state.players[me];
    let ty = ptype(cfg, p);
    let b1 = state.ball.pos + state.ball.vel;
    let d1 = b1.dist(p.pos + p.vel);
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
pub fn dribble_to(state: &MatchState, cfg: &SimConfig, me: usize, target: Vec2) -> (Command, bool) {
    if !is_kickable(state, cfg, me) {
        return match intercept(state, cfg, me) {
            Some(c) => (c, true),
            None => (Command::Turn { moment: 0.0 }, false),
        };
    }
    let p = &state.players[me];
    let ty = ptype(cfg, p);
    let mut rel = target - p.pos;
    let dist = rel.norm();
    if !target.is_finite() || dist < 1.0 {
        return (
            hold_ball_facing(state, cfg, me, target).unwrap_or(Command::Turn { moment: 0.0 }),
            true,
        );
    }
    // Dodge an opponent in the way.
    let dir = rel.angle();
    if let Some(o) = opponents(state, me)
        .filter(|o| {
            let v = o.pos - p.pos;
            v.norm() < 4.0f64.min(dist) && normalize_angle(v.angle() - dir).abs() < 60.0 * DEG
        })
        .min_by(|a, b| a.pos.dist2(p.pos).total_cmp(&b.pos.dist2(p.pos)))
    {
        let side = normalize_angle((o.pos - p.pos).angle() - dir);
        let dodge = if side > 0.0 { -45.0 * DEG } else { 45.0 * DEG };
        rel = Vec2::polar(dist.min(5.0), dir + dodge);
    }
    let dir = rel.angle();
    let off = normalize_angle(dir - p.body) / DEG;
    let thr = (1.0 / dist.max(1.0)).asin().max(15.0 * DEG) / DEG;
    if off.abs() > thr {
        if ball_stays_kickable(state, cfg, me) {
            return (turn_command(p, ty, off), true);
        }
        return (
            hold_ball_facing(state, cfg, me, p.pos + rel).unwrap_or(Command::Turn { moment: 0.0 }),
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
    if v1.norm() > ty.player_speed_max {
        v1 = v1 * (ty.player_speed_max / v1.norm());
    }
    let p1 = p.pos + v1;
    let b1 = state.ball.pos + state.ball.vel;
    let d1 = b1.dist(p1);
    if power >= 1.0 && d1 > clear && d1 < keep && (b1 - p1).dot(body_u) > 0.0 {
        return (dash_command(state, cfg, me, power, 0.0), true);
    }
    // Kick – dash – dash.
    let mut pos = p.pos + p.vel;
    let mut vel = p.vel * d;
    for _ in 0..2 {
        vel += body_u * accel;
        if vel.norm() > ty.player_speed_max {
            vel = vel * (ty.player_speed_max / vel.norm());
        }
        pos += vel;
        vel = vel * d;
    }
    let trap = pos + body_u * (ty.player_size + 0.2 * ty.kickable_margin + cfg.ball.size);
    let v0 = (trap - state.ball.pos) * ((1.0 - bd) / (1.0 - bd.powi(3)));
    match smart_kick_with(state, cfg, me, trap, v0.norm(), 0.95 * v0.norm(), 3) {
        Some(r) => r,
        None => (Command::Turn { moment: 0.0 }, false),
    }
}

#[cfg(test)]
mod tests;
