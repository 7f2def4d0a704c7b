//! The hand-coded attacker: HFO's `--offense-npcs` player (Agent2D base `CenterForward`) in the
//! simplified form that `shared/spec/npc.md` §4.5 recommends.
//!
//! # How it works
//! HFO's offense NPCs are agent2d field roles (unums 11, 7, 8, 9, …: CenterForward, OffensiveHalf,
//! OffensiveHalf, SideForward; `bin/Teams.py`), which all play this way (HFO `src/role_*.cpp`,
//! `SamplePlayer::doPreprocess` first, then the role), on librcsc's world model: when the
//! opponent nearest the ball can kick it (with the observer's error margins,
//! [`exist_kickable_opponent`]) and this player cannot, the ball is taken to be at rest for every
//! decision and intercept time of the cycle ([`opponent_control_effect`]):
//! 1. **`doShoot`, the strict shot** (`Bhv_StrictCheckShoot` on agent2d's `ShootGenerator`,
//!    [`skills::best_shot_course_on_beliefs`], shared with HFO's SHOOT action), with the
//!    ball kickable and the player within `shoot_range` (30 m) of the goal centre: 25 targets
//!    between the inset posts, speeds from `max(0.06·(d + 5), one-kick speed, 1.5)` up by 0.3,
//!    each course checked against the goalie's catch and the field opponents' reach and scored
//!    by one-kick, never-reach and the angle from the goalie. Shoot the best (this drops any
//!    queued dribble).
//! 2. **`doIntention`, the queued dribble** (`IntentionNormalDribble`, `DribbleIntention`): after
//!    a dribble or self-pass kick, the planned turns and full-power dashes after the ball, until
//!    the queue ends, the ball is kickable again, a teammate has it, an opponent closes in, or a
//!    dash would lose the ball.
//! 3. **`doForceKick`** ([`force_kick`]): the ball kickable by an opponent too (the same
//!    world-model test) — kick it at once toward the goal at full speed.
//! 4. **Without the ball** (or with a kickable teammate nearer to it): `Bhv_BasicMove`
//!    ([`BasicMove`]: tackle, intercept, or the formation's home position clipped by the offside
//!    line).
//! 5. **Otherwise `Bhv_ChainAction`**, one action deep (`chain_action`): turn forward if facing
//!    backward, then the best strict-check pass, short dribble or self pass by
//!    `SampleFieldEvaluator` if it beats keeping the ball where it is, else hold the ball.
//!
//! Without `--fullstate` the generators' opponent checks weigh how long each opponent has not
//! been seen (librcsc's `posCount`, from [`crate::agents::npcs::perception`]): an opponent unseen
//! for `n` cycles counts as up to `n` steps (self pass, dribble) or a virtual dash distance (pass)
//! nearer, and the pass generator ignores one unseen for more than 10 cycles.
//!
//! [`force_kick`]: crate::agents::npcs::basic_move::force_kick
//! [`exist_kickable_opponent`]: crate::agents::npcs::basic_move::exist_kickable_opponent
//! [`opponent_control_effect`]: crate::agents::npcs::basic_move::opponent_control_effect
//!
//! The same logic is both an [`Npc`] (the teammates of NvM tasks) and a [`crate::agents::Policy`]
//! (`halffield eval --policy handcoded`), the latter through [`command_to_action`].

use crate::agents::npcs::basic_move::BasicMove;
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
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AttackerConfig {
    /// Largest distance from the kicker to the goal centre from which it shoots, m: agent2d's
    /// `ShootGenerator::generate` cut (30). (Before the generator's goalie and opponent checks and
    /// its course scores were modelled, 25 was needed to reproduce HFO's 1v0; with them 30 gives
    /// 0.993 goals in 69 cycles against HFO's 0.991 in 74.)
    pub shoot_range: f64,
    /// Also generate `StrictCheckPassGenerator`'s through passes (off by default). They are
    /// modelled from HFO's generator, but HFO's passer also knows the opponents its teammates
    /// tell it about (agent2d's `SampleCommunication`) and turns its neck to the receiver, which
    /// our perception leaves out; without fullstate our NPCs then misjudge these long passes into
    /// space: the all-scripted 2v2 goal rate fell from 0.64 to 0.43 (HFO 0.636), with full state
    /// it stayed at 0.62.
    #[serde(default)]
    pub through_pass: bool,
}

impl Default for AttackerConfig {
    fn default() -> Self {
        AttackerConfig {
            shoot_range: 30.0,
            through_pass: false,
        }
    }
}

/// The hand-coded attacker.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Attacker {
    /// Settings.
    pub config: AttackerConfig,
    /// Its `Bhv_BasicMove` (without the ball).
    basic_move: BasicMove,
    /// The queued dribble of its last dribble or self-pass kick (`IntentionNormalDribble`).
    #[serde(default)]
    intention: Option<DribbleIntention>,
    /// The buffer of the world model's rested-ball copy ([`opponent_control_effect`]; scratch
    /// space, not saved).
    #[serde(skip)]
    scratch: Option<MatchState>,
}

/// agent2d's `IntentionNormalDribble` (HFO `src/chain_action/bhv_normal_dribble.cpp`): after the
/// kick of a dribble or self pass (`Bhv_NormalDribble`), the planned turns and full-power dashes
/// after the ball, re-checked every cycle.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct DribbleIntention {
    /// Where the ball and the player meet (the dribble's trap point, the self pass's receive point).
    target: Vec2,
    /// Turns left.
    turns: u32,
    /// Dashes left.
    dashes: u32,
    /// The cycle it last acted (the kick's cycle at first).
    last_time: u64,
}

impl DribbleIntention {
    /// `IntentionNormalDribble::finished`: the queue is empty, a cycle was missed, another
    /// teammate can kick the ball, ball and player are within 1 m of the target, or the ball will
    /// be within 0.5 m of the pitch's edge next cycle. (The pass request it also listens for is
    /// never sent by HFO's NPCs.)
    fn finished(&self, state: &MatchState, cfg: &SimConfig, me: usize) -> bool {
        let p = &state.players[me];
        let ball = state.ball.pos;
        let next = ball + state.ball.vel;
        self.turns + self.dashes == 0
            || self.last_time + 1 != state.time
            || state.players.iter().enumerate().any(|(i, o)| {
                i != me
                    && o.id.side == p.id.side
                    && o.pos.distance(ball) <= cfg.kickable_area(&cfg.player_types[o.player_type])
            })
            || (ball.distance(self.target) < 1.0 && p.pos.distance(self.target) < 1.0)
            || next.x.abs() > 52.5 - 0.5
            || next.y.abs() > 34.0 - 0.5
    }

    /// `IntentionNormalDribble::checkOpponent`: an opponent goalie within catch reach + one
    /// dash of the ball (ball next in their penalty area), the opponent nearest to the player
    /// within `kickable + 0.2` of the ball, or about to get there next cycle (on its body line
    /// within 1.2 m of the ball's next position and its next position within 1.8 m of it).
    fn opponent_near(state: &MatchState, cfg: &SimConfig, me: usize) -> bool {
        let p = &state.players[me];
        let s = if p.id.side == Side::Left { 1.0 } else { -1.0 };
        let ball = state.ball.pos;
        let next = ball + state.ball.vel;
        let own_next = next * s;
        let ka = cfg.kickable_area(&cfg.player_types[0]);
        let speed_max = cfg.player_types[0].player_speed_max;
        let opponents = || state.players.iter().filter(|o| o.id.side != p.id.side);
        if own_next.x > 36.0
            && own_next.y.abs() < 20.16
            && opponents().any(|o| o.goalie && o.pos.distance(ball) < 2.0 + speed_max)
        {
            return true;
        }
        let Some(o) =
            opponents().min_by(|a, b| a.pos.distance(p.pos).total_cmp(&b.pos.distance(p.pos)))
        else {
            return false;
        };
        if o.pos.distance(ball) < ka + 0.2 {
            return true;
        }
        if o.pos.distance(next) < speed_max + ka + 0.3 {
            let o_next = o.pos + o.vel;
            // The body direction is known (full state or a fresh see): the line it faces.
            let u = Vec2::from_angle(o.body);
            let rel = next - o_next;
            let off_line = (rel.x * u.y - rel.y * u.x).abs();
            return off_line <= 1.2 && o_next.distance(next) < 0.6 + 1.2;
        }
        false
    }

    /// `IntentionNormalDribble::execute` (`doTurn` / `doDash`): the next queued command, or `None`
    /// when the queue is to be dropped (the ball is kickable with the turns done — the fresh
    /// chain decides; an opponent is near; the turn is no longer needed; the dash would run into
    /// the ball, leave it more than `kickable − 0.1` to the side, end the queue without the ball
    /// kickable, or overrun it).
    fn next_command(&mut self, state: &MatchState, cfg: &SimConfig, me: usize) -> Option<Command> {
        let b = skills::Body::new(state, cfg, me);
        let p = b.player();
        let ty = b.player_type();
        if (skills::is_kickable(b) && self.turns == 0) || Self::opponent_near(state, cfg, me) {
            return None;
        }
        self.last_time = state.time;
        if self.turns > 0 {
            self.turns -= 1;
            let n = self.turns + self.dashes;
            let inertia = skills::inertia_point(p.pos, p.vel, ty.player_decay, n);
            let to = self.target - inertia;
            let diff = normalize_angle(to.angle() - p.body).to_degrees();
            let margin = 15f64.max(0.5f64.atan2(to.length()).to_degrees().abs());
            if diff.abs() < margin {
                return None;
            }
            return Some(Command::Turn {
                moment: skills::turn_moment_for(p, ty, diff),
            });
        }
        if self.dashes == 0 {
            return None;
        }
        self.dashes -= 1;
        let power = skills::safety_dash_power(p, cfg, cfg.dash.max_dash_power);
        let accel = Vec2::polar(power * p.effort * ty.dash_power_rate, p.body);
        let my_next = p.pos + p.vel + accel;
        let ball_next = state.ball.pos + state.ball.vel;
        let rel = (ball_next - my_next).rotate(Vec2::from_angle(-p.body));
        let dist = rel.length();
        let ka = cfg.kickable_area(ty);
        if dist < ty.player_size + cfg.ball.size
            || rel.y.abs() > ka - 0.1
            || (self.dashes == 0 && dist > ka - 0.15)
            || (self.dashes > 0
                && normalize_angle(p.body - (ball_next - my_next).angle()).abs()
                    > std::f64::consts::FRAC_PI_2
                && dist > ka - 0.2)
        {
            return None;
        }
        Some(Command::Dash { power, dir: 0.0 })
    }
}

impl Attacker {
    /// The command for this cycle, deciding on the exact state (`--fullstate`).
    pub fn command(&mut self, state: &MatchState, cfg: &SimConfig, me: usize) -> Command {
        self.command_on_beliefs(state, &[], cfg, me)
    }

    /// The command for this cycle, deciding on a perceived `state` whose players were last seen
    /// `ages[i]` cycles ago (librcsc's `posCount`; an empty slice or a missing entry is 0, the
    /// full state).
    pub fn command_on_beliefs(
        &mut self,
        state: &MatchState,
        ages: &[u32],
        cfg: &SimConfig,
        me: usize,
    ) -> Command {
        // librcsc's world model rests the ball when an opponent controls it (the decisions and
        // the intercept table all see that).
        let state = crate::agents::npcs::basic_move::opponent_control_effect(
            state,
            ages,
            cfg,
            me,
            &mut self.scratch,
        );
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
        let kickable = skills::is_kickable(skills::Body::new(state, cfg, me));
        // `doPreprocess`: the strict shot first (it clears the queue), then the queued dribble,
        // then the forced kick of a contested ball.
        if kickable
            && p.pos.distance(goal) <= self.config.shoot_range
            && let Some(course) =
                skills::best_shot_course_on_beliefs(skills::Body::new(state, cfg, me), false, ages)
            && let Some((c, _)) = strict_shoot_kick(skills::Body::new(state, cfg, me), course)
        {
            self.intention = None;
            return c;
        }
        if let Some(mut q) = self.intention.take()
            && !q.finished(state, cfg, me)
            && let Some(c) = q.next_command(state, cfg, me)
        {
            self.intention = Some(q);
            return c;
        }
        if let Some(c) = crate::agents::npcs::basic_move::force_kick(state, ages, cfg, me) {
            return c;
        }
        if !kickable || mate_nearer {
            return self.basic_move.command(state, ages, cfg, me);
        }
        let (c, q) = chain_action(state, ages, cfg, me, self.config.through_pass);
        self.intention = q;
        c
    }
}

/// `SampleFieldEvaluator::evaluate_state` for the ball at `ball` held by the player at
/// `holder_pos` of `me`'s team: −∞ out of the pitch, else ball x (own frame) plus
/// max(0, 40 − distance to their goal), plus 10⁶ if `FieldAnalyzer::can_shoot_from` holds at the
/// holder's position (5·10⁵ more if the holder is `me`; this is what the chain's second action, a
/// shot, is worth).
fn evaluate_state(
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    ball: Vec2,
    holder_pos: Vec2,
    is_self: bool,
) -> f64 {
    let Some(mut v) = position_value(state, me, ball) else {
        return f64::NEG_INFINITY;
    };
    if skills::can_shoot_from(skills::Body::new(state, cfg, me), holder_pos, is_self) {
        v += shot_bonus(is_self);
    }
    v
}

/// An upper bound of [`evaluate_state`] without its shot test: the bonus is added wherever
/// `can_shoot_from` may hold (`skills::may_shoot_from`, the holder within its range of the goal),
/// so the bound equals the value there when the shot is clear and exceeds it otherwise.
fn evaluate_state_bound(
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    ball: Vec2,
    holder_pos: Vec2,
    is_self: bool,
) -> f64 {
    let Some(v) = position_value(state, me, ball) else {
        return f64::NEG_INFINITY;
    };
    if skills::may_shoot_from(skills::Body::new(state, cfg, me), holder_pos) {
        v + shot_bonus(is_self)
    } else {
        v
    }
}

/// [`evaluate_state`]'s value of the ball position: `None` out of the pitch, else ball x (own
/// frame) plus max(0, 40 − distance to their goal).
fn position_value(state: &MatchState, me: usize, ball: Vec2) -> Option<f64> {
    let s = if state.players[me].id.side == Side::Left {
        1.0
    } else {
        -1.0
    };
    if ball.x.abs() > 52.5 || ball.y.abs() > 34.0 {
        return None;
    }
    let goal = Vec2::new(52.5 * s, 0.0);
    Some(ball.x * s + (40.0 - ball.distance(goal)).max(0.0))
}

/// [`evaluate_state`]'s bonus for a possible shot from the holder's position.
fn shot_bonus(is_self: bool) -> f64 {
    if is_self { 1.5e6 } else { 1.0e6 }
}

/// `CrossGenerator` (HFO `src/chain_action/cross_generator.cpp`) with this player as the passer:
/// from a ball within 35 m of their goal, to each teammate within 16 m of the goal, not beyond the
/// offside line and 2.2·kickable to 9 full-speed steps away: receive points at its inertia final
/// point's direction ± 3°, ± 6° and 0–3.6 m short of it (not within 0.5 m of the goal line or
/// 3 m of a side line), ball steps from max(2, its dashes to the point + 1) to 12, first speed in
/// [0.67·3, 3] (and arrival speed at least `player_speed_max`), the first step no opponent within
/// 90° of the goal direction and 20 m reaches in time (`checkOpponent`: its inertia final point,
/// the dash distance less 0.6·control area after the first cycle and 5 % more, turns — two for a
/// body unseen for 3 cycles — plus one cycle of observation delay, +5 when tackling). Of a
/// receiver's courses the one with the widest angle to the nearest opponent short of it is kept;
/// the best of all by `SampleFieldEvaluator` is returned.
fn best_cross(state: &MatchState, ages: &[u32], cfg: &SimConfig, me: usize) -> Option<PassPlan> {
    let p = &state.players[me];
    let side = p.id.side;
    let s = if side == Side::Left { 1.0 } else { -1.0 };
    let ty = &cfg.player_types[p.player_type];
    let first = state.ball.pos;
    let goal = Vec2::new(52.5 * s, 0.0);
    if goal.distance(first) > 35.0 {
        return None;
    }
    let decay = cfg.ball.decay;
    let speed_max = cfg.ball.speed_max;
    let default_ty = &cfg.player_types[0];
    let min_dist = 2.2 * cfg.kickable_area(default_ty);
    let max_dist = speed_max * (1.0 - decay.powi(9)) / (1.0 - decay);
    let offside = crate::agents::npcs::basic_move::offside_line(state, me);
    let rate = skills::kick_rate(cfg, ty, p.pos, p.body, first);
    let one_kick = (cfg.kick.max_power * rate).clamp(0.0, cfg.ball.accel_max);
    let goal_dir = (goal - first).angle();
    let mut cache = skills::ReachCache::new();
    let opponent = |o: &crate::sim::state::PlayerState| {
        o.id.side != side
            && normalize_angle((o.pos - first).angle() - goal_dir).abs()
                <= std::f64::consts::FRAC_PI_2
            && o.pos.distance(first) <= 20.0
    };
    let mut best: Option<PassPlan> = None;
    for (j, r) in state.players.iter().enumerate() {
        if j == me || r.id.side != side || ages.get(j).is_some_and(|&a| a >= 4) {
            continue;
        }
        let d = r.pos.distance(first);
        if r.pos.x * s > offside || r.pos.distance(goal) > 16.0 || d < min_dist || d > max_dist {
            continue;
        }
        let rty = &cfg.player_types[r.player_type];
        let reach = *cache.get(cfg, r.player_type);
        let recv_pos = skills::inertia_final_point(r.pos, r.vel, rty.player_decay);
        let recv_dist = first.distance(recv_pos);
        let recv_angle = (recv_pos - first).angle();
        let mut kept: Option<(f64, PassPlan)> = None;
        for a in -2i32..=2 {
            let angle = recv_angle + f64::from(a * 3).to_radians();
            for k in 0..5 {
                let sub = 0.9 * f64::from(k);
                let travel = recv_dist - sub;
                let point = first + Vec2::polar(travel, angle);
                if point.x * s > 52.5 - 0.5 || point.y.abs() > 34.0 - 3.0 {
                    continue;
                }
                let recv_step = reach.dash_cycles(sub) + 1;
                for step in recv_step.max(2)..=12 {
                    let speed = travel * (1.0 - decay) / (1.0 - decay.powi(step as i32));
                    if speed < speed_max * 0.67 {
                        break;
                    }
                    if speed > speed_max {
                        continue;
                    }
                    if speed * decay.powi(step as i32) < default_ty.player_speed_max {
                        break;
                    }
                    let kicks = if speed <= one_kick { 1 } else { 2 };
                    let vel = Vec2::polar(speed, angle);
                    let safe = state.players.iter().enumerate().all(|(i, o)| {
                        !opponent(o)
                            || cross_opponent_safe(
                                &mut cache,
                                cfg,
                                o,
                                ages.get(i).copied().unwrap_or(0),
                                first,
                                vel,
                                d,
                                step + kicks - 1,
                            )
                    });
                    if !safe {
                        break;
                    }
                    let width = state
                        .players
                        .iter()
                        .filter(|o| opponent(o) && first.distance(o.pos) <= travel + 1.0)
                        .map(|o| normalize_angle((o.pos - first).angle() - angle).abs())
                        .fold(std::f64::consts::PI, f64::min);
                    if kept.is_none_or(|(w, _)| width > w) {
                        let plan = PassPlan {
                            target: point,
                            speed,
                            value: evaluate_state(state, cfg, me, point, point, false),
                        };
                        kept = Some((width, plan));
                    }
                    break;
                }
            }
        }
        if let Some((_, plan)) = kept
            && best.is_none_or(|b| plan.value > b.value)
        {
            best = Some(plan);
        }
    }
    best
}

/// `CrossGenerator::checkOpponent` for one opponent `o` (last seen `age` cycles ago) against a
/// ball kicked from `first` with velocity `vel` toward a receiver `recv_dist` away, over
/// `max_cycle` cycles.
#[expect(
    clippy::too_many_arguments,
    reason = "the generator's check takes these values"
)]
fn cross_opponent_safe(
    cache: &mut skills::ReachCache,
    cfg: &SimConfig,
    o: &crate::sim::state::PlayerState,
    age: u32,
    first: Vec2,
    vel: Vec2,
    recv_dist: f64,
    max_cycle: u32,
) -> bool {
    let oty = &cfg.player_types[o.player_type];
    let reach = cache.get(cfg, o.player_type);
    let control = if o.goalie {
        skills::catchable_area(cfg)
    } else {
        cfg.kickable_area(oty)
    };
    let opp = skills::inertia_final_point(o.pos, o.vel, oty.player_decay);
    if opp.distance(first) > recv_dist + 1.0 {
        return true;
    }
    let rel = (opp - first).rotate(Vec2::from_angle(-vel.angle()));
    let min_cycle = if rel.x < -1.0 {
        1
    } else {
        ((rel.y.abs() / reach.real_speed_max).floor() as u32).max(1)
    };
    let decay = cfg.ball.decay;
    for cycle in min_cycle..=max_cycle {
        let ball = skills::inertia_point(first, vel, decay, cycle);
        let target_dist = opp.distance(ball);
        if target_dist - control - 0.15 < 0.001 {
            return false;
        }
        let dash_dist = if cycle > 1 {
            target_dist - control * 0.6
        } else {
            target_dist
        };
        if dash_dist > reach.real_speed_max * f64::from(cycle) {
            continue;
        }
        let n_dash = reach.dash_cycles(dash_dist * 1.05);
        if n_dash > cycle {
            continue;
        }
        let n_turn = if age >= 3 {
            2
        } else {
            skills::predict_turn_cycles(
                cfg,
                oty,
                o.body,
                o.vel.length(),
                target_dist,
                (ball - opp).angle(),
                control,
                true,
            )
        };
        let mut n_step = n_turn + n_dash + 1;
        if o.tackle_cycles > 0 {
            n_step += 5;
        }
        if n_step <= cycle {
            return false;
        }
    }
    true
}

/// One strict-check pass: kick toward `target` at `speed` (`kicks` kicks), worth `value`.
#[derive(Clone, Copy, Debug)]
struct PassPlan {
    target: Vec2,
    speed: f64,
    value: f64,
}

/// `StrictCheckPassGenerator::predictOpponentsReachStep` (HFO
/// `src/chain_action/strict_check_pass_generator.cpp`, the direct and leading passes): the first
/// cycle (≤ `max_cycle`) at which an opponent reaches the ball kicked from `from` with velocity
/// `vel` toward `receive`, 1000 if none does. An opponent unseen for more than 10 cycles is
/// ignored; one more than 1 m behind the ball's line never reaches it, another starts at
/// `estimate_min_reach_cycle` (its distance from the line over `realSpeedMax`). Each cycle its
/// inertia point's distance to the ball, less `estimate_virtual_dash_distance` for its
/// `posCount` ([`skills::ReachEstimate::virtual_dash_distance`]): within the control area (the catchable area for a
/// goalie with the ball in its penalty area) + 0.15 m it is there; else the dash distance less the
/// control area and 0.5 m (0.2 m with `receive` beyond x = 25) takes `cyclesToReachDistance`
/// dashes (skipped beyond `realSpeedMax`·(cycle + min(posCount, 5)) or `cycle + posCount`
/// dashes), plus the turns (none for a body unseen last cycle) and one cycle of observation delay
/// when it turns; it reaches the ball when those, +5 if it is tackling, are at most the cycle.
/// Also says whether that fastest opponent is the goalie (the through pass's exception).
#[expect(
    clippy::too_many_arguments,
    reason = "the generator's candidate is these values"
)]
fn opponents_reach_step(
    state: &MatchState,
    ages: &[u32],
    cache: &mut skills::ReachCache,
    cfg: &SimConfig,
    me: usize,
    from: Vec2,
    vel: Vec2,
    receive: Vec2,
    max_cycle: u32,
) -> (u32, bool) {
    let side = state.players[me].id.side;
    let s = if side == Side::Left { 1.0 } else { -1.0 };
    let margin = if receive.x * s < 25.0 { 0.5 } else { 0.2 };
    let decay = cfg.ball.decay;
    let along = Vec2::from_angle(-vel.angle());
    let mut best: u32 = 1000;
    let mut goalie = false;
    for (i, o) in state.players.iter().enumerate() {
        let age = ages.get(i).copied().unwrap_or(0);
        if o.id.side == side || age > 10 {
            continue;
        }
        let oty = &cfg.player_types[o.player_type];
        let est = cache.get(cfg, o.player_type);
        let rel = (o.pos - from).rotate(along);
        if rel.x < -1.0 {
            continue;
        }
        let min_cycle = ((rel.y.abs() / est.real_speed_max).floor() as u32).max(1);
        let bonus = est.virtual_dash_distance(age);
        let ka = cfg.kickable_area(oty);
        let od = oty.player_decay;
        let speed = o.vel.length();
        let (mut b, mut v) = (from, vel);
        let mut dk = 1.0f64;
        for c in 1..=max_cycle.min(best.saturating_sub(1)) {
            b += v;
            v *= decay;
            dk *= od;
            if c < min_cycle {
                continue;
            }
            let own = b * s;
            let control = if o.goalie && own.x > 36.0 && own.y.abs() < 20.16 {
                skills::catchable_area(cfg)
            } else {
                ka
            };
            let inertia = o.pos + o.vel * ((1.0 - dk) / (1.0 - od));
            let target_dist = inertia.distance(b);
            let mut dash_dist = target_dist - bonus;
            if dash_dist - control - 0.15 < 0.001 {
                best = c;
                goalie = o.goalie;
                break;
            }
            dash_dist -= control + margin;
            if dash_dist > est.real_speed_max * f64::from(c + age.min(5)) {
                continue;
            }
            let n_dash = est.dash_cycles(dash_dist);
            if n_dash > c + age {
                continue;
            }
            let n_turn = if age > 1 {
                0
            } else {
                skills::predict_turn_cycles(
                    cfg,
                    oty,
                    o.body,
                    speed,
                    target_dist,
                    (b - inertia).angle(),
                    control,
                    true,
                )
            };
            let n_step = if n_turn == 0 {
                n_dash
            } else {
                n_turn + n_dash + 1
            };
            let n_step = if o.tackle_cycles > 0 {
                n_step + 5
            } else {
                n_step
            };
            if n_step <= c {
                best = c;
                goalie = o.goalie;
                break;
            }
        }
    }
    (best, goalie)
}

/// `Bhv_StrictCheckShoot`'s kick of the best course: one kick at the fastest one-kick speed if
/// that exceeds 0.99 of the course's first speed, else `Body_SmartKick` at the course's speed
/// (at least 0.99 of it) in up to three kicks.
fn strict_shoot_kick(b: skills::Body<'_>, c: skills::ShotCourse) -> Option<(Command, bool)> {
    let one = skills::one_kick_speed(b, c.target);
    if one > c.speed * 0.99
        && let Some(k) = skills::smart_kick_with(b, c.target, one, one * 0.99 - 0.0001, 1)
    {
        return Some(k);
    }
    skills::smart_kick_with(b, c.target, c.speed, c.speed * 0.99, 3)
}

/// `SelfPassGenerator::checkOpponent` (HFO `src/chain_action/self_pass_generator.cpp`): whether
/// no opponent reaches the receive point `recv` of a self pass from `ball` (kick, `n_turn` turns,
/// `n_dash` dashes: `self_step` cycles) in time. Opponents more than 4 m behind the ball along the
/// pass are ignored, as are those too far to get there even at top speed; one already within its
/// control area (the catchable area for a goalie with `recv` in its penalty area) fails the pass.
/// Otherwise its steps are dashes (from its inertia point after `self_step` cycles, for the
/// distance less the control area, 0.2 m and 1 % of its distance from the kicker) plus turns
/// (none when its body was not seen last cycle) plus one if it turns; the pass fails when those,
/// less a bonus, are at most `self_step`. The bonus is +1 for `recv` short of x = 27, and for an
/// opponent ahead of the ball (> 0.8 m along the pass) +1 more plus `posCount − 1` (≤ 8); for
/// one beside or behind it is `posCount` less one when `recv` is beyond the offside line or
/// x = 35 (0 to 3); −5 for a tackling opponent. `ages` are the opponents' `posCount`s; `offside`
/// is `basic_move::offside_line(state, me)`.
#[expect(
    clippy::too_many_arguments,
    reason = "the generator's candidate is these values"
)]
fn self_pass_safe(
    state: &MatchState,
    ages: &[u32],
    cache: &mut skills::ReachCache,
    cfg: &SimConfig,
    me: usize,
    offside: f64,
    n_turn: u32,
    n_dash: u32,
    ball: Vec2,
    recv: Vec2,
) -> bool {
    let p = &state.players[me];
    let s = if p.id.side == Side::Left { 1.0 } else { -1.0 };
    let own_recv = recv * s;
    let self_step = 1 + n_turn + n_dash;
    let along = AlongPass::new(ball, recv);
    let in_penalty_area = own_recv.x > 36.0 && own_recv.y.abs() < 20.16;
    for (i, o) in state.players.iter().enumerate() {
        if o.id.side == p.id.side {
            continue;
        }
        let age = i64::from(ages.get(i).copied().unwrap_or(0));
        let d = o.pos - ball;
        if along.beyond(d, -4.0, false) {
            continue;
        }
        let oty = &cfg.player_types[o.player_type];
        let est = cache.get(cfg, o.player_type);
        let control = if o.goalie && in_penalty_area {
            skills::catchable_area(cfg)
        } else {
            cfg.kickable_area(oty)
        };
        let opp_pos = skills::inertia_point(o.pos, o.vel, oty.player_decay, self_step);
        let target_dist = opp_pos.distance(recv);
        if target_dist > est.real_speed_max * (i64::from(self_step) + age) as f64 + control {
            continue;
        }
        if target_dist - control < 0.001 {
            return false;
        }
        let dash_dist = target_dist - control - 0.2 - o.pos.distance(p.pos) * 0.01;
        let n_dash_o = i64::from(est.dash_cycles(dash_dist));
        let n_turn_o = if age > 1 {
            0
        } else {
            i64::from(skills::predict_turn_cycles(
                cfg,
                oty,
                o.body,
                o.vel.length(),
                target_dist,
                (recv - opp_pos).angle(),
                control,
                false,
            ))
        };
        let n_step = if n_turn_o == 0 {
            n_dash_o
        } else {
            n_turn_o + n_dash_o + 1
        };
        let mut bonus: i64 = i64::from(own_recv.x < 27.0);
        if o.tackle_cycles > 0 {
            bonus = -5;
        }
        if along.beyond(d, 0.8, true) {
            bonus += 1 + (age - 1).clamp(0, 8);
        } else {
            let penalty = i64::from(own_recv.x > offside || own_recv.x > 35.0);
            bonus = (age - penalty).clamp(0, 3);
        }
        if n_step - bonus <= i64::from(self_step) {
            return false;
        }
    }
    true
}

/// The along-the-pass coordinate of [`self_pass_safe`]'s opponent tests:
/// `(d.rotate(Vec2::from_angle(−(recv − ball).angle()))).x` compared with a threshold, without
/// the atan2 and sin/cos where the answer is clear. That exact coordinate and the projection of `d`
/// on the unit vector `(recv − ball)/|recv − ball|` are the same number up to rounding (a few ulps
/// of |d|, below 10⁻¹² m on the pitch), so wherever the projection is more than
/// [`AlongPass::GUARD`] from the threshold the comparison has the same outcome; only nearer (or
/// for a zero-length pass) the exact coordinate is computed, once per pass.
struct AlongPass {
    w: Vec2,
    unit: Option<Vec2>,
    exact: std::cell::Cell<Option<Vec2>>,
}

impl AlongPass {
    /// Projections this close to a threshold are decided on the exact coordinate, m.
    const GUARD: f64 = 1e-6;

    fn new(ball: Vec2, recv: Vec2) -> AlongPass {
        let w = recv - ball;
        let n = w.length();
        AlongPass {
            w,
            unit: (n > 1e-6).then(|| w / n),
            exact: std::cell::Cell::new(None),
        }
    }

    /// `rel.x > thr` (`above`) or `rel.x < thr` (not `above`) for `rel` the exact coordinate.
    fn beyond(&self, d: Vec2, thr: f64, above: bool) -> bool {
        if let Some(u) = self.unit {
            let x = d.dot(u);
            if (x - thr).abs() > Self::GUARD {
                return if above { x > thr } else { x < thr };
            }
        }
        let along = match self.exact.get() {
            Some(a) => a,
            None => {
                let a = Vec2::from_angle(-self.w.angle());
                self.exact.set(Some(a));
                a
            }
        };
        let x = d.rotate(along).x;
        if above { x > thr } else { x < thr }
    }
}

/// `StrictCheckPassGenerator::predictReceiverReachStep` (`use_penalty` with zero penalty: the
/// receiver is known exactly, its teammates say where they are): receiver `r` from its inertia
/// point `inertia` to `point` — `predict_player_turn_cycle` turns (kickable area); for a leading
/// pass one more when the dash goes backward (own frame, sign `s`) or more than 30° off its body
/// and 5 % more distance; then `cyclesToReachDistance`, plus one cycle of observation delay when
/// it turns.
fn receiver_step(
    cfg: &SimConfig,
    cache: &mut skills::ReachCache,
    r: &crate::sim::state::PlayerState,
    inertia: Vec2,
    point: Vec2,
    s: f64,
    leading: bool,
) -> u32 {
    let rty = &cfg.player_types[r.player_type];
    let est = cache.get(cfg, r.player_type);
    let dist = inertia.distance(point);
    let mut n_turn = skills::predict_turn_cycles(
        cfg,
        rty,
        r.body,
        r.vel.length(),
        dist,
        (point - inertia).angle(),
        cfg.kickable_area(rty),
        false,
    );
    let mut dash_dist = dist;
    if leading {
        dash_dist *= 1.05;
        let dash_angle = (point - r.pos).angle();
        let own_angle = if s > 0.0 {
            dash_angle
        } else {
            normalize_angle(dash_angle + std::f64::consts::PI)
        };
        if own_angle.abs() > std::f64::consts::FRAC_PI_2
            || normalize_angle(dash_angle - r.body).abs() > 30f64.to_radians()
        {
            n_turn += 1;
        }
    }
    let n_dash = est.dash_cycles(dash_dist);
    if n_turn == 0 {
        n_dash
    } else {
        n_turn + n_dash + 1
    }
}

/// The pass type of a `StrictCheckPassGenerator` course.
#[derive(Clone, Copy, PartialEq, Eq)]
enum PassKind {
    Direct,
    Leading,
    Through,
}

/// What the last screens of a receive point decide ([`best_pass`]).
enum Screen {
    /// Skip this point.
    Next,
    /// Skip the rest of this circle or direction.
    EndLine,
    /// Check its courses; its value.
    Try(f64),
}

/// What every course of one `StrictCheckPassGenerator` call shares.
struct PassCtx<'a> {
    state: &'a MatchState,
    ages: &'a [u32],
    cfg: &'a SimConfig,
    me: usize,
    /// The ball (the first point), global frame.
    from: Vec2,
    /// +1 for the left team, −1 for the right (own frame = global · s).
    s: f64,
}

/// One receive point's speed range of `createPassCommon`.
struct PassRange {
    min_step: u32,
    max_step: u32,
    min_first: f64,
    min_recv: f64,
    max_recv: f64,
}

impl PassRange {
    /// The leading and through passes' range: 4 steps from `start`, any arrival speed up to
    /// `max_recv`.
    fn four_steps(start: u32, min_first: f64, max_recv: f64) -> PassRange {
        PassRange {
            min_step: start,
            max_step: start + 3,
            min_first,
            min_recv: 0.001,
            max_recv,
        }
    }
}

impl PassCtx<'_> {
    /// `StrictCheckPassGenerator::createPassCommon` for one receive point (without
    /// `CREATE_SEVERAL_CANDIDATES_ON_SAME_POINT`, so one course a point): over the receive steps,
    /// the first ball speed that covers the distance in that step (stop below `min_first`, skip
    /// above 3.0), its arrival speed (stop below `min_recv`, skip above `max_recv`), the kick
    /// count (`FieldAnalyzer::predict_kick_count`: one if one kick reaches the speed along the
    /// pass, else 3 above 2.5, 2 above 1.5, 1), and the opponents' reach over step + kicks + 4
    /// cycles. A direct or leading pass fails when an opponent gets there by step + kicks − 1; a
    /// through pass when one gets there by its step, unless the receive point is beyond x = 30,
    /// the step is 15 or more, that opponent is not the goalie, it gets there no sooner than the
    /// step and the receiver already faces the point within 15°. A failure ends the point; the
    /// first success is its course, kept when its value beats `best`.
    #[expect(
        clippy::too_many_arguments,
        reason = "createPassCommon's candidate is these values"
    )]
    fn common(
        &self,
        cache: &mut skills::ReachCache,
        best: &mut Option<PassPlan>,
        r: &crate::sim::state::PlayerState,
        point: Vec2,
        range: PassRange,
        kind: PassKind,
        value: f64,
    ) {
        let decay = self.cfg.ball.decay;
        let dist = point.distance(self.from);
        for step in range.min_step..=range.max_step {
            let first = dist * (1.0 - decay) / (1.0 - decay.powi(step as i32));
            if first < range.min_first {
                break;
            }
            if first > self.cfg.ball.speed_max {
                continue;
            }
            let recv_speed = first * decay.powi(step as i32);
            if recv_speed < range.min_recv {
                break;
            }
            if recv_speed > range.max_recv {
                continue;
            }
            // Reached at most once: every path below ends the loop.
            let one_kick =
                skills::one_kick_speed(skills::Body::new(self.state, self.cfg, self.me), point);
            let kicks = if one_kick >= first {
                1
            } else if first > 2.5 {
                3
            } else if first > 1.5 {
                2
            } else {
                1
            };
            let vel = (point - self.from) * (first / dist);
            let (o_step, goalie) = opponents_reach_step(
                self.state,
                self.ages,
                cache,
                self.cfg,
                self.me,
                self.from,
                vel,
                point,
                step + kicks + 4,
            );
            let failed = if kind == PassKind::Through {
                let facing =
                    normalize_angle(r.body - (point - r.pos).angle()).abs() < 15f64.to_radians();
                o_step <= step
                    && !(point.x * self.s > 30.0
                        && step >= 15
                        && !goalie
                        && o_step >= step
                        && facing)
            } else {
                o_step < step + kicks
            };
            if failed {
                break;
            }
            if best.is_none_or(|b| value > b.value) {
                *best = Some(PassPlan {
                    target: point,
                    speed: first,
                    value,
                });
            }
            break;
        }
    }
}

/// `StrictCheckPassGenerator` (HFO `src/chain_action/strict_check_pass_generator.cpp`) with this
/// player as the passer; the best course by `SampleFieldEvaluator`. Receivers: teammates (not
/// the goalie, not tackling) within 40 m of the ball and not beyond the offside line. For each
/// receiver (own frame throughout):
/// - **direct** (`createDirectPass`): unless the receiver stands within 1.5 m of their goal line or
///   a touchline, within 5 m of ours, or (no further upfield than the ball + 1 m) within 18 m of our
///   goal: to its inertia point, 2.2·kickable–40 m away, steps from max(3, the ball's fastest step)
///   for 3 steps, first speed ≥ 1.0 (`defaultRealSpeedMax`), arrival speed in
///   [`realSpeedMax`, min(3·0.94³, kickable + 1.8·full dash)];
/// - **leading** (`createLeadingPass`): 1.1–4.4 m from its inertia point in 24 directions counted
///   from the ball's bearing to it (every second direction while the circle's steps are under
///   0.6 m), not within 3 m of their goal line or a touchline or 5 m of ours, not behind the ball
///   within 16 m of our goal, 3–40 m away; the first point nearer another receiver ends that
///   circle; steps from max(4, the ball's fastest step, the receiver's reach (leading) + ⌊0.3·its
///   distance from the ball's line⌋) for 4 steps, first speed ≥ 1.0, arrival speed ≤ min(3·0.94⁴,
///   kickable + 1.5·full dash);
/// - **through** (`createThroughPass`, only with `through`: [`AttackerConfig::through_pass`]), for a receiver no further back than 30 m short of the
///   minimum receive x (min(max(10, ball + 10), offside − 10, 31)) and beyond x = 1: 6–30 m (2 m
///   steps) from its inertia point along 15 directions within ±40° of straight upfield, at or
///   beyond the minimum x (a point over their goal line − 1.5 m or a touchline − 1.5 m, or nearer
///   another receiver, ends that direction), 5–45 m away; steps from max(6, the ball's fastest
///   step, the receiver's reach (+1 unless it already runs within 15° of the direction at more
///   than 0.2 m/cycle, +1 more toward a corner: beyond 5 m of a line, more than 30° across, 10
///   steps or more)) for 4 steps, first speed ≥ 1.4, arrival speed ≤ min(3·0.94⁶, kickable +
///   1.5·full dash).
///
/// Each point is checked by [`PassCtx::common`]. Left out: pass requests heard from teammates
/// (the through pass's angle match; we model no hearing), and agent2d's cap of 500 evaluated
/// chain candidates.
fn best_pass(
    state: &MatchState,
    ages: &[u32],
    cfg: &SimConfig,
    me: usize,
    through: bool,
) -> Option<PassPlan> {
    let p = &state.players[me];
    let side = p.id.side;
    let s = if side == Side::Left { 1.0 } else { -1.0 };
    let from = state.ball.pos;
    let decay = cfg.ball.decay;
    let offside = crate::agents::npcs::basic_move::offside_line(state, me);
    let ctx = PassCtx {
        state,
        ages,
        cfg,
        me,
        from,
        s,
    };
    let mut recv = [0usize; 11];
    let mut n_recv = 0;
    for (j, r) in state.players.iter().enumerate() {
        if j == me || r.id.side != side || r.goalie || r.tackle_cycles > 0 {
            continue;
        }
        if r.pos.x * s > offside || r.pos.distance(from) > 40.0 || n_recv == recv.len() {
            continue;
        }
        recv[n_recv] = j;
        n_recv += 1;
    }
    let recv = &recv[..n_recv];
    // `getNearestReceiverUnum`: the receiver standing nearest the point (the first on a tie).
    let nearest = |point: Vec2| {
        recv.iter()
            .copied()
            .min_by(|&a, &b| {
                state.players[a]
                    .pos
                    .distance_squared(point)
                    .total_cmp(&state.players[b].pos.distance_squared(point))
            })
            .unwrap_or(usize::MAX)
    };
    let from_own = from * s;
    let our_goal_own = Vec2::new(-52.5, 0.0);
    let speed_max = cfg.ball.speed_max;
    let mut cache = skills::ReachCache::new();
    let default_real_speed = cache.get(cfg, 0).real_speed_max;
    let mut best: Option<PassPlan> = None;
    // The value depends on the point only: a point that cannot beat the best so far needs no
    // reach checks (every check below that ends a loop comes before this one).
    // The last screens of a leading or through point: its ball travel within `[lo, hi]` (else
    // `Next` point), this receiver nearest to it (else `EndLine`: the rest of the line is
    // nearer another receiver), and a value that can beat the best so far (else `Next`; the
    // value depends on the point only, so such a point needs no reach checks).
    let screen = |best: &Option<PassPlan>, point: Vec2, j: usize, lo: f64, hi: f64| {
        let dist = point.distance(from);
        if dist < lo || dist > hi {
            return Screen::Next;
        }
        if nearest(point) != j {
            return Screen::EndLine;
        }
        // The upper bound skips the shot test for the points that lose even with it.
        let beaten = |v: f64| best.is_some_and(|b| v <= b.value);
        if beaten(evaluate_state_bound(state, cfg, me, point, point, false)) {
            return Screen::Next;
        }
        let value = evaluate_state(state, cfg, me, point, point, false);
        if beaten(value) {
            Screen::Next
        } else {
            Screen::Try(value)
        }
    };
    // Direct passes.
    for &j in recv {
        let r = &state.players[j];
        let rty = &cfg.player_types[r.player_type];
        let own = r.pos * s;
        if own.x > 52.5 - 1.5 || own.x < -52.5 + 5.0 || own.y.abs() > 34.0 - 1.5 {
            continue;
        }
        if own.x < from_own.x + 1.0 && own.distance(our_goal_own) < 18.0 {
            continue;
        }
        let point = skills::inertia_final_point(r.pos, r.vel, rty.player_decay);
        let dist = point.distance(from);
        if dist < 2.2 * cfg.kickable_area(&cfg.player_types[0])
            || dist > 0.8 * speed_max / (1.0 - decay)
        {
            continue;
        }
        // The upper bound skips the shot test for the points that lose even with it.
        let beaten = |v: f64| best.is_some_and(|b| v <= b.value);
        if beaten(evaluate_state_bound(state, cfg, me, point, point, false)) {
            continue;
        }
        let value = evaluate_state(state, cfg, me, point, point, false);
        if beaten(value) {
            continue;
        }
        let start = 3u32.max(ball_steps(speed_max, dist, decay));
        let range = PassRange {
            min_step: start,
            max_step: start + 2,
            min_first: default_real_speed,
            min_recv: cache.get(cfg, r.player_type).real_speed_max,
            max_recv: (speed_max * decay.powi(3)).min(
                cfg.kickable_area(rty)
                    + cfg.dash.max_dash_power * rty.dash_power_rate * rty.effort_max * 1.8,
            ),
        };
        ctx.common(
            &mut cache,
            &mut best,
            r,
            point,
            range,
            PassKind::Direct,
            value,
        );
    }
    // Leading passes.
    for &j in recv {
        let r = &state.players[j];
        let rty = &cfg.player_types[r.player_type];
        let inertia = skills::inertia_final_point(r.pos, r.vel, rty.player_decay);
        let angle_from_ball = (r.pos - from).angle();
        let max_recv = (speed_max * decay.powi(4)).min(
            cfg.kickable_area(rty)
                + cfg.dash.max_dash_power * rty.dash_power_rate * rty.effort_max * 1.5,
        );
        for d in 1..=4 {
            let move_dist = 1.1 * f64::from(d);
            let a_step = if move_dist * 2.0 * std::f64::consts::PI / 24.0 < 0.6 {
                2
            } else {
                1
            };
            for a in (0..24).step_by(a_step) {
                let angle = angle_from_ball + (15.0 * a as f64).to_radians();
                let point = inertia + Vec2::from_angle(angle) * move_dist;
                let own = point * s;
                if own.x > 52.5 - 3.0 || own.x < -52.5 + 5.0 || own.y.abs() > 34.0 - 3.0 {
                    continue;
                }
                if own.x < from_own.x && own.distance(our_goal_own) < 16.0 {
                    continue;
                }
                let value = match screen(&best, point, j, 3.0, 0.8 * speed_max / (1.0 - decay)) {
                    Screen::Next => continue,
                    Screen::EndLine => break,
                    Screen::Try(value) => value,
                };
                let dist = point.distance(from);
                // `Line2D(first point, receive point).dist(receiver)`.
                let u = (point - from).normalize_or_zero();
                let line_dist = (r.pos - from).perp_dot(u).abs();
                let penalty = (line_dist * 0.3).floor() as u32;
                let reach = receiver_step(cfg, &mut cache, r, inertia, point, s, true) + penalty;
                let start = 4u32.max(ball_steps(speed_max, dist, decay)).max(reach);
                let range = PassRange::four_steps(start, default_real_speed, max_recv);
                let kind = PassKind::Leading;
                ctx.common(&mut cache, &mut best, r, point, range, kind, value);
            }
        }
    }
    // Through passes.
    let min_x = (from_own.x + 10.0)
        .max(10.0)
        .min(offside - 10.0)
        .min(36.0 - 5.0);
    for &j in recv.iter().filter(|_| through) {
        let r = &state.players[j];
        let rty = &cfg.player_types[r.player_type];
        let own_pos = r.pos * s;
        if own_pos.x < min_x - 30.0 || own_pos.x < 1.0 {
            continue;
        }
        let inertia = skills::inertia_final_point(r.pos, r.vel, rty.player_decay);
        let max_recv = (speed_max * decay.powi(6)).min(
            cfg.kickable_area(rty)
                + cfg.dash.max_dash_power * rty.dash_power_rate * rty.effort_max * 1.5,
        );
        let speed = r.vel.length();
        let vel_angle_own = (r.vel * s).y.atan2((r.vel * s).x);
        for a in 0..=14 {
            let angle = (-40.0 + 80.0 / 14.0 * f64::from(a)).to_radians();
            let unit = Vec2::from_angle(angle) * s;
            let mut move_dist = 6.0;
            while move_dist < 30.0 + 0.001 {
                let point = inertia + unit * move_dist;
                move_dist += 2.0;
                let own = point * s;
                if own.x < min_x {
                    continue;
                }
                if own.x > 52.5 - 1.5 || own.y.abs() > 34.0 - 1.5 {
                    break;
                }
                let value = match screen(&best, point, j, 5.0, 0.9 * speed_max / (1.0 - decay)) {
                    Screen::Next => continue,
                    Screen::EndLine => break,
                    Screen::Try(value) => value,
                };
                let dist = point.distance(from);
                let mut start = receiver_step(cfg, &mut cache, r, inertia, point, s, false);
                if !(speed > 0.2
                    && normalize_angle(vel_angle_own - angle).abs() < 15f64.to_radians())
                {
                    start += 1;
                    let move_angle_own = ((point - from) * s).y.atan2(((point - from) * s).x);
                    if (own.x > 52.5 - 5.0 || own.y.abs() > 34.0 - 5.0)
                        && move_angle_own.abs() > 30f64.to_radians()
                        && start >= 10
                    {
                        start += 1;
                    }
                }
                let start = start.max(6).max(ball_steps(speed_max, dist, decay));
                let range = PassRange::four_steps(start, 1.4, max_recv);
                let kind = PassKind::Through;
                ctx.common(&mut cache, &mut best, r, point, range, kind, value);
            }
        }
    }
    best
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

/// A self pass: kick now toward `target` with the ball velocity `vel`, then run after it.
#[derive(Clone, Copy, Debug)]
struct SelfPassPlan {
    kick: Command,
    /// The receive point and the turns and dashes after the kick.
    target: Vec2,
    turns: u32,
    dashes: u32,
    value: f64,
}

/// `SelfPassGenerator` (HFO `src/chain_action/self_pass_generator.cpp`), the long dribble: 60
/// directions (6° steps) reachable with at most one turn (only within 85° of straight ahead
/// while the ball is short of their penalty line + 5 m), then from `max_dash` (20 beyond x = 20,
/// 15 / 13 / 7 / 6 nearer our goal) down to 5 full dashes (by 2 above 10), at most 10 per
/// direction: the receive point is the player's own position after the kick cycle, the turn and
/// the dashes (not within 18 m of our goal, inside the pitch less 1 m); one kick must give the ball
/// the speed that brings it there in the same cycles (≤ 3.0 m/cycle, within the kick's
/// acceleration), and no opponent may reach the ball's path by then
/// ([`opponents_reach_step`], a simplified `checkOpponent`). Scored by `SampleFieldEvaluator`.
///
/// Candidates worth at most `floor` are not kept (`chain_action` passes the best value the self
/// pass must beat to be chosen, so the choice is unchanged); the result is then `None` or a
/// plan worth more than `floor`.
fn best_self_pass(
    state: &MatchState,
    ages: &[u32],
    cfg: &SimConfig,
    me: usize,
    floor: f64,
) -> Option<SelfPassPlan> {
    let p = &state.players[me];
    let ty = &cfg.player_types[p.player_type];
    let s = if p.id.side == Side::Left { 1.0 } else { -1.0 };
    let b0 = state.ball.pos;
    let own_ball = b0 * s;
    let max_dash: u32 = if own_ball.x < -20.0 {
        6
    } else if own_ball.x < 0.0 {
        7
    } else if own_ball.x < 10.0 {
        13
    } else if own_ball.x < 20.0 {
        15
    } else {
        20
    };
    let decay = ty.player_decay;
    let bd = cfg.ball.decay;
    let rate = skills::kick_rate(cfg, ty, p.pos, p.body, b0);
    let max_accel = (cfg.kick.max_power * rate).clamp(0.0, cfg.ball.accel_max);
    if max_accel <= 0.0 {
        return None;
    }
    let max_turn = 180.0 / (1.0 + ty.inertia_moment * p.vel.length() * decay);
    let accel =
        (cfg.dash.max_dash_power * p.effort * ty.dash_power_rate).min(cfg.player.player_accel_max);
    let own_goal = Vec2::new(-52.5 * s, 0.0);
    // The offside line depends on the state only: once per call, not per candidate.
    let offside = crate::agents::npcs::basic_move::offside_line(state, me);
    // `bd.powi(total)` for the candidates' cycle counts (1 + at most 1 turn + at most 20 dashes),
    // once per call (the same powers, tabulated).
    let bd_pow: [f64; 23] = std::array::from_fn(|k| bd.powi(k as i32));
    let mut cache = skills::ReachCache::new();
    let mut best: Option<SelfPassPlan> = None;
    for a in 0..60 {
        let add = a as f64 * 6.0;
        let add = if add > 180.0 { add - 360.0 } else { add };
        let n_turn = u32::from(a != 0);
        if add.abs() > max_turn {
            continue;
        }
        let dir = p.body + add.to_radians();
        let own_dir = normalize_angle(dir + if s < 0.0 { std::f64::consts::PI } else { 0.0 });
        if own_ball.x < 36.0 + 5.0 && own_dir.abs().to_degrees() > 85.0 {
            continue;
        }
        let u = Vec2::from_angle(dir);
        // The player's path: the kick cycle, the turn, then the dashes.
        let mut path = [Vec2::ZERO; 23];
        let (mut pos, mut vel) = (p.pos, p.vel);
        let mut len = 0usize;
        for c in 0..(1 + n_turn + max_dash) {
            if c > n_turn {
                vel += u * accel;
                let n = vel.length();
                if n > ty.player_speed_max {
                    vel *= ty.player_speed_max / n;
                }
            }
            pos += vel;
            vel *= decay;
            path[c as usize] = pos;
            len = c as usize + 1;
        }
        let mut count = 0;
        let mut n_dash = max_dash;
        while n_dash >= 5 && count < 10 {
            let total = 1 + n_turn + n_dash;
            let recv = path[(total as usize - 1).min(len - 1)];
            let step_down = if n_dash > 10 { 2 } else { 1 };
            let ok_area = recv.x.abs() <= 52.5 - 1.0
                && recv.y.abs() <= 34.0 - 1.0
                && recv.distance(own_goal) >= 18.0;
            if ok_area {
                let dist = recv.distance(b0);
                let bd_total = bd_pow
                    .get(total as usize)
                    .copied()
                    .unwrap_or_else(|| bd.powi(total as i32));
                let first = dist * (1.0 - bd) / (1.0 - bd_total);
                let v0 = (recv - b0) * (first / dist.max(1e-9));
                let kick = v0 - state.ball.vel;
                if first <= cfg.ball.speed_max && kick.length() <= max_accel {
                    // The opponent check decides two things: whether the candidate may become the
                    // best (its value, which depends on `recv` only, must beat the best so far and
                    // `floor`) and whether it counts toward this direction's limit of 10. When
                    // even an upper bound of the value cannot win and the limit cannot be reached
                    // in this direction any more (the count plus the candidates left is at most
                    // 10, so the loop runs to its end whatever the check says), the check cannot
                    // change the result: skipped.
                    let wins = |v: f64| v > floor && best.is_none_or(|b| v > b.value);
                    if !wins(evaluate_state_bound(state, cfg, me, recv, recv, true))
                        && count + self_pass_candidates_left(n_dash) <= 10
                    {
                        n_dash -= step_down;
                        continue;
                    }
                    if !self_pass_safe(
                        state, ages, &mut cache, cfg, me, offside, n_turn, n_dash, b0, recv,
                    ) {
                        n_dash -= step_down;
                        continue;
                    }
                    count += 1;
                    let value = evaluate_state(state, cfg, me, recv, recv, true);
                    if wins(value) {
                        let power = (kick.length() / rate).min(cfg.kick.max_power);
                        best = Some(SelfPassPlan {
                            kick: Command::Kick {
                                power: (power * 1000.0).round() / 1000.0,
                                dir: normalize_angle(kick.angle() - p.body).to_degrees(),
                            },
                            target: recv,
                            turns: n_turn,
                            dashes: n_dash,
                            value,
                        });
                    }
                }
            }
            n_dash -= step_down;
        }
    }
    best
}

/// The self-pass candidates of one direction from `n_dash` dashes on (down to 5, by 2 above 10).
fn self_pass_candidates_left(n_dash: u32) -> u32 {
    let (mut n, mut k) = (n_dash, 0);
    while n >= 5 {
        k += 1;
        n -= if n > 10 { 2 } else { 1 };
    }
    k
}

/// agent2d's `Bhv_ChainAction` for an offense NPC with the ball (HFO `src/chain_action/`), one
/// action deep: `doTurnToForward` first (body more than 110° off (42, 0.5·y), no opponent within
/// 4 m, the ball kickable next cycle: turn toward it); then the best of the strict-check pass
/// ([`best_pass`]) and the short dribble (`ActGen_ShortDribble`, `skills::best_short_dribble`) by
/// `SampleFieldEvaluator`, and the self pass ([`best_self_pass`]), if it beats the current state's value (the best-first search starts
/// from it), else `defaultHold` (`Body_HoldBall`). The chain's second action, the shot, enters as
/// the evaluator's `can_shoot_from` bonus; the cross and the through pass are left out. A dribble
/// or self pass comes with its queue (`Bhv_NormalDribble` sets `IntentionNormalDribble`).
fn chain_action(
    state: &MatchState,
    ages: &[u32],
    cfg: &SimConfig,
    me: usize,
    through: bool,
) -> (Command, Option<DribbleIntention>) {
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
        let turn = Command::Turn {
            moment: skills::turn_moment_for(p, ty, deg),
        };
        return (turn, None);
    }
    let current = evaluate_state(state, cfg, me, state.ball.pos, p.pos, true);
    let dribble = skills::best_short_dribble_on_beliefs(skills::Body::new(state, cfg, me), ages);
    // `ActGen_StrictCheckPass` and `ActGen_Cross` both give passes.
    let pass = match (
        best_pass(state, ages, cfg, me, through),
        best_cross(state, ages, cfg, me),
    ) {
        (Some(a), Some(b)) => Some(if b.value > a.value { b } else { a }),
        (a, b) => a.or(b),
    };
    let dv = dribble.map_or(f64::NEG_INFINITY, |d| d.value);
    let pv = pass.map_or(f64::NEG_INFINITY, |q| q.value);
    // A self pass is chosen only above `current`, `pv` and `dv`.
    let floor = current.max(pv).max(dv);
    let self_pass = best_self_pass(state, ages, cfg, me, floor);
    let sv = self_pass.map_or(f64::NEG_INFINITY, |q| q.value);
    if sv > current
        && sv > pv
        && sv > dv
        && let Some(q) = self_pass
    {
        let queue = DribbleIntention {
            target: q.target,
            turns: q.turns,
            dashes: q.dashes,
            last_time: state.time,
        };
        return (q.kick, Some(queue));
    }
    if pv > current
        && pv > dv
        && let Some(q) = pass
        && let Some((c, _)) =
            skills::smart_kick(skills::Body::new(state, cfg, me), q.target, q.speed)
    {
        return (c, None);
    }
    if dv > current
        && let Some(d) = dribble
    {
        let queue = DribbleIntention {
            target: d.trap,
            turns: d.turns,
            dashes: d.dashes,
            last_time: state.time,
        };
        return (d.kick, Some(queue));
    }
    let hold = skills::hold_ball(skills::Body::new(state, cfg, me))
        .unwrap_or(Command::Turn { moment: 0.0 });
    (hold, None)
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

/// Without `--fullstate` the offense NPC's opponent checks weigh how long each opponent has not
/// been seen (see [`Attacker::command_on_beliefs`]).
impl crate::agents::npcs::perception::OnBeliefs for Attacker {
    fn act_on_beliefs(
        &mut self,
        view: &MatchState,
        ages: &[u32],
        cfg: &SimConfig,
        me: usize,
        _rng: &mut Rng,
    ) -> Command {
        self.command_on_beliefs(view, ages, cfg, me)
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

/// `halffield eval --policy handcoded`, deciding on the exact state.
impl Policy for Attacker {
    fn act(&mut self, i: &PolicyInput<'_>, _rng: &mut Rng) -> Action {
        let c = self.command(i.state, i.config, i.me);
        command_to_action(c, i.state, i.config, i.me)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::state::{PlayerId, PlayerState};

    fn player(side: Side, unum: u8, goalie: bool, pos: Vec2, vel: Vec2) -> PlayerState {
        let cfg = SimConfig::deterministic();
        let mut p = PlayerState::new(PlayerId { side, unum }, goalie, pos, &cfg.stamina);
        p.vel = vel;
        p
    }

    /// The passer (index 0) on the ball at (15, 0), a teammate at `mate` moving at `mate_vel`
    /// with its body along +x, the goalie on its line and a defender far out on the wing (so the
    /// offside line is 45 and the teammate is onside).
    fn scene(mate: Vec2, mate_vel: Vec2) -> MatchState {
        let players = vec![
            player(Side::Left, 11, false, Vec2::new(14.5, 0.0), Vec2::ZERO),
            player(Side::Left, 7, false, mate, mate_vel),
            player(Side::Right, 1, true, Vec2::new(51.0, 0.0), Vec2::ZERO),
            player(Side::Right, 2, false, Vec2::new(45.0, 30.0), Vec2::ZERO),
        ];
        let ball = Vec2::new(15.0, 0.0);
        MatchState::play_on(players, ball, Vec2::ZERO)
    }

    #[test]
    fn a_pass_goes_to_the_receivers_inertia_point_or_to_a_point_of_the_leading_lattice() {
        let cfg = SimConfig::deterministic();
        let st = scene(Vec2::new(25.0, 5.0), Vec2::ZERO);
        let plan = best_pass(&st, &[], &cfg, 0, false).expect("a free teammate gets a pass");
        let r = &st.players[1];
        let inertia = skills::inertia_final_point(r.pos, r.vel, 0.4);
        let bearing = (r.pos - st.ball.pos).angle();
        // createLeadingPass: 1.1·d m at the bearing + 15°·a, every second a for d ≤ 2.
        let on_lattice = (1..=4).any(|d| {
            let step = if d <= 2 { 2 } else { 1 };
            (0..24).step_by(step).any(|a| {
                let p = inertia
                    + Vec2::from_angle(bearing + (15.0 * a as f64).to_radians()) * (1.1 * d as f64);
                p.distance(plan.target) < 1e-9
            })
        });
        assert!(
            on_lattice || plan.target.distance(inertia) < 1e-9,
            "target {:?} is neither the inertia point {inertia:?} nor a leading point",
            plan.target
        );
        assert!(plan.speed <= cfg.ball.speed_max && plan.speed >= 1.0);
    }

    #[test]
    fn the_through_pass_sends_a_runner_into_space_only_when_enabled() {
        let cfg = SimConfig::deterministic();
        let st = scene(Vec2::new(28.0, -6.0), Vec2::new(0.6, 0.0));
        let r = &st.players[1];
        let inertia = skills::inertia_final_point(r.pos, r.vel, 0.4);
        let without = best_pass(&st, &[], &cfg, 0, false).expect("a leading or direct pass");
        assert!(without.target.distance(inertia) <= 4.4 + 1e-9);
        let with = best_pass(&st, &[], &cfg, 0, true).expect("a pass");
        let ahead = with.target - inertia;
        assert!(
            ahead.length() >= 6.0 - 1e-9
                && ahead.y.atan2(ahead.x).abs() <= 40f64.to_radians() + 1e-9,
            "expected a through pass 6–30 m ahead within ±40°, got {:?} from {inertia:?}",
            with.target
        );
        assert!(with.value > without.value);
    }
}
