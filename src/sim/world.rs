//! [`Match`]: the state, its random streams, the collision world, and the server cycle.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

use crate::seed::{Rng, Seed, Stream};
use crate::sim::command::Command;
use crate::sim::config::{PlayerType, SimConfig};
use crate::sim::field::{GOAL_POST_RADIUS, nearest_post};
use crate::sim::physics::{CollisionWorld, sweep_posts};
use crate::sim::rules::hfo_referee;
use crate::sim::state::{
    BallState, MatchState, PlayMode, PlayerId, PlayerState, RefereeState, Side, Vec2,
    normalize_angle,
};
use crate::sim::{Event, RefereeMessage, SimError};

/// The random streams of a match, one per noise source (see [`Stream`]). Plain data.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimRng {
    /// Player movement noise.
    pub player_noise: Rng,
    /// Ball movement noise.
    pub ball_noise: Rng,
    /// Turn noise.
    pub turn_noise: Rng,
    /// Kick noise.
    pub kick_noise: Rng,
    /// Tackle noise.
    pub tackle_noise: Rng,
    /// Tackle success draws.
    pub tackle_roll: Rng,
    /// Random separation directions.
    pub collision: Rng,
    /// Command processing order.
    pub order: Rng,
    /// Referee placements.
    pub placement: Rng,
}

impl SimRng {
    /// All streams of `seed`, index `index` (e.g. the match number).
    pub fn new(seed: Seed, index: u64) -> SimRng {
        SimRng {
            player_noise: seed.stream(Stream::PlayerNoise, index),
            ball_noise: seed.stream(Stream::BallNoise, index),
            turn_noise: seed.stream(Stream::TurnNoise, index),
            kick_noise: seed.stream(Stream::KickNoise, index),
            tackle_noise: seed.stream(Stream::TackleNoise, index),
            tackle_roll: seed.stream(Stream::TackleRoll, index),
            collision: seed.stream(Stream::Collision, index),
            order: seed.stream(Stream::Order, index),
            placement: seed.stream(Stream::Placement, index),
        }
    }
}

/// Everything needed to continue a match bit-identically: state plus random streams.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    /// The match state.
    pub state: MatchState,
    /// The random streams.
    pub rng: SimRng,
}

/// One roster slot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Slot {
    /// Uniform number, 1–11.
    pub unum: u8,
    /// Goalie.
    pub goalie: bool,
}

/// Who plays: the left (offense) and right (defense) team.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub struct Roster {
    /// Left team (HFO offense).
    pub left: Vec<Slot>,
    /// Right team (HFO defense).
    pub right: Vec<Slot>,
}

impl Roster {
    /// HFO's roster for `offense` and `defense` players: offense unums in HFO's priority order
    /// `[11, 7, 8, 9, 10, 6, 3, 2, 4, 5]`, defense `[1 (goalie), 2, 3, 4, 5, 6, 7, 8, 11, 9, 10]`
    /// (`bin/Trainer.py`), each team sorted by unum as the server scans them.
    pub fn hfo(offense: usize, defense: usize) -> Result<Roster, SimError> {
        const OFF: [u8; 10] = [11, 7, 8, 9, 10, 6, 3, 2, 4, 5];
        const DEF: [u8; 11] = [1, 2, 3, 4, 5, 6, 7, 8, 11, 9, 10];
        if !(1..=10).contains(&offense) || defense > 11 {
            return Err(SimError::InvalidRoster(format!(
                "HFO needs 1–10 offense and 0–11 defense players, got {offense} and {defense}"
            )));
        }
        let mut left: Vec<Slot> = OFF[..offense]
            .iter()
            .map(|&u| Slot {
                unum: u,
                goalie: false,
            })
            .collect();
        let mut right: Vec<Slot> = DEF[..defense]
            .iter()
            .map(|&u| Slot {
                unum: u,
                goalie: u == 1,
            })
            .collect();
        left.sort_by_key(|s| s.unum);
        right.sort_by_key(|s| s.unum);
        Ok(Roster { left, right })
    }

    fn validate(&self) -> Result<(), SimError> {
        for (team, name) in [(&self.left, "left"), (&self.right, "right")] {
            if team.len() > 11 {
                return Err(SimError::InvalidRoster(format!(
                    "{name} team has {} players (max 11)",
                    team.len()
                )));
            }
            let mut seen = [false; 12];
            for s in team {
                if !(1..=11).contains(&s.unum) || seen[s.unum as usize] {
                    return Err(SimError::InvalidRoster(format!(
                        "{name} team: bad or repeated unum {}",
                        s.unum
                    )));
                }
                seen[s.unum as usize] = true;
            }
            if team.iter().filter(|s| s.goalie).count() > 1 {
                return Err(SimError::InvalidRoster(format!(
                    "{name} team has more than one goalie"
                )));
            }
        }
        Ok(())
    }
}

/// Per-step scratch memory. Not state: rebuilt every cycle.
#[derive(Default)]
struct Scratch {
    player_accel: Vec<Vec2>,
    pending_body: Vec<Option<f64>>,
    ball_accel: Vec2,
    order: Vec<usize>,
    centres: Vec<Vec2>,
    proposal_sum: Vec<Vec2>,
    proposal_count: Vec<u32>,
    collided: Vec<bool>,
    events: Vec<Event>,
}

/// What one step produced.
pub struct StepReport<'a> {
    /// The state after the step.
    pub state: &'a MatchState,
    /// What happened during the step, in order.
    pub events: &'a [Event],
}

impl StepReport<'_> {
    /// The referee's message of this cycle, if any.
    pub fn referee_message(&self) -> Option<RefereeMessage> {
        self.events.iter().rev().find_map(|e| match e {
            Event::Referee(m) => Some(*m),
            _ => None,
        })
    }
}

/// A running match: configuration, state, random streams and the collision world.
pub struct Match {
    config: SimConfig,
    state: MatchState,
    rng: SimRng,
    world: CollisionWorld,
    scratch: Scratch,
}

impl Match {
    /// A new match at cycle 0, right after the HFO referee's first `resetField` (trial 1).
    pub fn new(config: SimConfig, roster: &Roster, seed: Seed) -> Result<Match, SimError> {
        config.validate()?;
        roster.validate()?;
        let mut players = Vec::with_capacity(roster.left.len() + roster.right.len());
        for (side, team) in [(Side::Left, &roster.left), (Side::Right, &roster.right)] {
            let mut slots = team.clone();
            slots.sort_by_key(|s| s.unum);
            for s in slots {
                players.push(PlayerState::new(
                    PlayerId { side, unum: s.unum },
                    s.goalie,
                    Vec2::ZERO,
                    &config.stamina,
                ));
            }
        }
        let state = MatchState {
            time: 0,
            play_mode: PlayMode::PlayOn,
            ball: BallState::default(),
            players,
            referee: RefereeState::default(),
        };
        let mut m = Match::from_snapshot(
            config,
            Snapshot {
                state,
                rng: SimRng::new(seed, 0),
            },
        )?;
        m.reset_field();
        Ok(m)
    }

    /// A match that continues from a snapshot (state + random streams).
    pub fn from_snapshot(config: SimConfig, snapshot: Snapshot) -> Result<Match, SimError> {
        config.validate()?;
        if let Some(p) = snapshot
            .state
            .players
            .iter()
            .find(|p| p.player_type >= config.player_types.len())
        {
            return Err(SimError::InvalidState(format!(
                "player {:?} has type {} but the config has {} types",
                p.id,
                p.player_type,
                config.player_types.len()
            )));
        }
        if snapshot.state.has_non_finite() {
            return Err(SimError::InvalidState(
                "the state holds NaN or infinite values".into(),
            ));
        }
        let mut radii = vec![config.ball.size];
        radii.extend(
            snapshot
                .state
                .players
                .iter()
                .map(|p| config.player_types[p.player_type].player_size),
        );
        let n = snapshot.state.players.len();
        let world = CollisionWorld::new(config.collision.backend, &radii);
        let scratch = Scratch {
            player_accel: vec![Vec2::ZERO; n],
            pending_body: vec![None; n],
            order: (0..n).collect(),
            centres: vec![Vec2::ZERO; n + 1],
            proposal_sum: vec![Vec2::ZERO; n + 1],
            proposal_count: vec![0; n + 1],
            collided: vec![false; n + 1],
            ..Scratch::default()
        };
        Ok(Match {
            config,
            state: snapshot.state,
            rng: snapshot.rng,
            world,
            scratch,
        })
    }

    /// A match from a bare state with fresh random streams of `seed`.
    pub fn from_state(config: SimConfig, state: MatchState, seed: Seed) -> Result<Match, SimError> {
        Match::from_snapshot(
            config,
            Snapshot {
                state,
                rng: SimRng::new(seed, 0),
            },
        )
    }

    /// The current state.
    pub fn state(&self) -> &MatchState {
        &self.state
    }

    /// The configuration.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// State plus random streams.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            state: self.state.clone(),
            rng: self.rng.clone(),
        }
    }

    /// Index of a player, or a typed error for an unknown id.
    pub fn player_index(&self, id: PlayerId) -> Result<usize, SimError> {
        self.state.index_of(id).ok_or(SimError::UnknownPlayer(id))
    }

    /// Trainer placement (like the HFO trainer's `(move)`): position set, velocity zeroed, body
    /// direction kept unless `body` (radians) is given. Non-finite values are an error.
    pub fn place_player(
        &mut self,
        id: PlayerId,
        pos: Vec2,
        vel: Vec2,
        body: Option<f64>,
    ) -> Result<(), SimError> {
        let i = self.player_index(id)?;
        if !pos.is_finite() || !vel.is_finite() || body.is_some_and(|b| !b.is_finite()) {
            return Err(SimError::InvalidState("non-finite placement".into()));
        }
        let p = &mut self.state.players[i];
        p.pos = pos;
        p.vel = vel;
        if let Some(b) = body {
            p.body = normalize_angle(b);
        }
        Ok(())
    }

    /// Places the ball (trainer `move ball`). Non-finite values are an error.
    pub fn place_ball(&mut self, pos: Vec2, vel: Vec2) -> Result<(), SimError> {
        if !pos.is_finite() || !vel.is_finite() {
            return Err(SimError::InvalidState("non-finite ball placement".into()));
        }
        self.state.ball = BallState { pos, vel };
        self.state.referee.prev_ball = pos;
        Ok(())
    }

    /// Mutable access to the state for trainers and tests (e.g. restoring a recorded trial start).
    /// Values written here are checked for finiteness on the next [`Match::step`].
    pub fn state_mut(&mut self) -> &mut MatchState {
        &mut self.state
    }

    /// `HFORef::resetField`: places the ball and the players for a new trial (see
    /// [`hfo_referee::reset_field`]).
    pub fn reset_field(&mut self) {
        hfo_referee::reset_field(&mut self.state, &self.config, &mut self.rng.placement);
    }

    /// Runs one server cycle `t → t+1` with the players' commands received during cycle `t`.
    ///
    /// `commands[i]` is player `i`'s body command (index as in `MatchState::players`); missing
    /// entries are `NoOp`, extra entries are an error. The stages are listed in the `sim` module doc.
    pub fn step(&mut self, commands: &[Command]) -> Result<StepReport<'_>, SimError> {
        let n = self.state.players.len();
        if commands.len() > n {
            return Err(SimError::TooManyCommands {
                given: commands.len(),
                players: n,
            });
        }
        if self.state.has_non_finite() {
            return Err(SimError::InvalidState(
                "the state holds NaN or infinite values".into(),
            ));
        }
        // `state_mut` may have changed the roster's shape; the scratch memory and the collision
        // world were sized for the players the match was built with (indexing would panic).
        if n != self.scratch.player_accel.len() {
            return Err(SimError::InvalidState(format!(
                "the state has {n} players but the match was built for {}; use Match::from_state",
                self.scratch.player_accel.len()
            )));
        }
        let types = self.config.player_types.len();
        if let Some(p) = self.state.players.iter().find(|p| p.player_type >= types) {
            return Err(SimError::InvalidState(format!(
                "player {:?} has type {} but the config has {types} types",
                p.id, p.player_type
            )));
        }
        self.scratch.events.clear();
        for p in &mut self.state.players {
            p.flags = Default::default();
        }
        self.scratch.ball_accel = Vec2::ZERO;
        self.scratch
            .player_accel
            .iter_mut()
            .for_each(|a| *a = Vec2::ZERO);
        self.scratch.pending_body.iter_mut().for_each(|a| *a = None);

        // 1. Commands, in the order the server happens to receive them (drawn from the Order stream).
        if n > 1 {
            let order = &mut self.scratch.order;
            order.clear();
            order.extend(0..n);
            self.rng.order.shuffle(order);
        }
        for k in 0..n {
            let i = if n > 1 { self.scratch.order[k] } else { k };
            let cmd = commands.get(i).copied().unwrap_or_default();
            self.apply_command(i, cmd);
        }

        // 2. resetCommandFlags: the tackle freeze counts down once per step.
        for p in &mut self.state.players {
            p.tackle_cycles = p.tackle_cycles.saturating_sub(1);
        }

        // 3. Movement (`_inc`): accelerate → cap → commit angle → noise → wind → posts and move → decay.
        self.move_ball();
        for i in 0..n {
            self.move_player(i);
        }

        // 4. Collisions: overlap resolution, then v *= −0.1 for everything that collided.
        self.collisions();

        // 5. The clock.
        self.state.time += 1;

        // 6. Referee (HFORef runs first and, with hfo=1, alone).
        let decision = hfo_referee::analyse(&mut self.state, &self.config);
        if decision.reset {
            self.reset_field();
            self.scratch.events.push(Event::TrialStarted {
                trial: self.state.referee.trials,
            });
        }
        if let Some(m) = decision.message {
            self.scratch.events.push(Event::Referee(m));
        }

        // 7. Stamina, effort, recovery, capacity; the goalie's catch ban counts down.
        for p in &mut self.state.players {
            update_stamina(p, &self.config);
            p.catch_ban = p.catch_ban.saturating_sub(1);
        }

        Ok(StepReport {
            state: &self.state,
            events: &self.scratch.events,
        })
    }

    fn reject(&mut self, i: usize, reason: &'static str) {
        let id = self.state.players[i].id;
        self.scratch
            .events
            .push(Event::CommandRejected { player: id, reason });
    }

    /// Stage 1 for one player: rcssserver's immediate effects on command receipt.
    fn apply_command(&mut self, i: usize, cmd: Command) {
        if cmd == Command::NoOp {
            return;
        }
        if !cmd.is_finite() {
            self.reject(i, "non-finite parameter");
            return;
        }
        if self.state.players[i].tackle_cycles > 0 {
            self.reject(i, "frozen by a tackle");
            return;
        }
        let cfg = &self.config;
        let ty: &PlayerType = &cfg.player_types[self.state.players[i].player_type];
        let deg = PI / 180.0;
        match cmd {
            Command::NoOp => {}
            Command::Dash { power, dir } => {
                let d = &cfg.dash;
                let power = power.clamp(d.min_dash_power, d.max_dash_power);
                let mut dir = dir.clamp(d.min_dash_angle, d.max_dash_angle);
                if d.dash_angle_step >= 1e-10 {
                    dir = d.dash_angle_step * (dir / d.dash_angle_step).round_ties_even();
                }
                let p = &mut self.state.players[i];
                let back = power < 0.0;
                let mut need = if back { -2.0 * power } else { power };
                need = need.min(p.stamina + ty.extra_stamina);
                p.stamina = (p.stamina - need).max(0.0);
                let power = if back { -need / 2.0 } else { need };
                let a = dir.abs();
                let dir_rate = if a > 90.0 {
                    d.back_dash_rate
                        - (d.back_dash_rate - d.side_dash_rate) * (1.0 - (a - 90.0) / 90.0)
                } else {
                    d.side_dash_rate + (1.0 - d.side_dash_rate) * (1.0 - a / 90.0)
                }
                .clamp(0.0, 1.0);
                let edp = (p.effort * power * dir_rate * ty.dash_power_rate).abs();
                let heading = p.body + dir * deg + if back { PI } else { 0.0 };
                self.scratch.player_accel[i] += Vec2::polar(edp, heading);
            }
            Command::Turn { moment } => {
                let m = moment.clamp(cfg.dash.min_moment, cfg.dash.max_moment) * deg;
                let r = cfg.player_rand();
                let factor = if r > 0.0 {
                    1.0 + self.rng.turn_noise.uniform(-r, r)
                } else {
                    1.0
                };
                let p = &self.state.players[i];
                let turned = factor * m / (1.0 + ty.inertia_moment * p.vel.norm());
                self.scratch.pending_body[i] = Some(normalize_angle(p.body + turned));
            }
            Command::Kick { power, dir } => {
                if !self.state.play_mode.is_live() {
                    self.reject(i, "kick outside a live play mode");
                    return;
                }
                let p = &self.state.players[i];
                let rel = self.state.ball.pos - p.pos;
                let ka = cfg.kickable_area(ty);
                if rel.norm2() > ka * ka {
                    self.reject(i, "ball not kickable");
                    return;
                }
                let power = power.clamp(cfg.kick.min_power, cfg.kick.max_power);
                let dir = dir.clamp(cfg.dash.min_moment, cfg.dash.max_moment) * deg;
                let dir_diff = normalize_angle(rel.angle() - p.body).abs();
                let dist_ball = rel.norm() - ty.player_size - cfg.ball.size;
                let eff = power
                    * ty.kick_power_rate
                    * (1.0 - 0.25 * dir_diff / PI - 0.25 * dist_ball / ty.kickable_margin);
                let mut a = Vec2::polar(eff, p.body + dir);
                let kr = cfg.kick_rand(ty);
                if kr > 0.0 {
                    let pos_rate = 0.5 + 0.25 * (dir_diff / PI + dist_ball / ty.kickable_margin); // [0.5, 1.0]
                    let speed_rate = 0.5
                        + 0.5 * self.state.ball.vel.norm() / (cfg.ball.speed_max * cfg.ball.decay);
                    let max_rand = kr * (power / cfg.kick.max_power) * (pos_rate + speed_rate);
                    let rho = self.rng.kick_noise.uniform(0.0, max_rand.abs());
                    let phi = self.rng.kick_noise.uniform(-PI, PI);
                    a += Vec2::polar(rho, phi);
                }
                self.scratch.ball_accel += a;
                self.state.players[i].flags.kicked = true;
                let id = self.state.players[i].id;
                self.scratch.events.push(Event::Kicked { player: id });
            }
            Command::Tackle { dir } => {
                let t = &cfg.tackle;
                let p = &mut self.state.players[i];
                p.tackle_cycles = t.tackle_cycles;
                p.flags.tackled = true;
                let id = p.id;
                let body = p.body;
                let r = (self.state.ball.pos - p.pos).rotate(-body);
                let td = if r.x > 0.0 {
                    t.tackle_dist
                } else {
                    t.tackle_back_dist
                };
                let mut success = false;
                if td.abs() > 1e-5 {
                    let fail = (r.x.abs() / td).powf(t.tackle_exponent)
                        + (r.y.abs() / t.tackle_width).powf(t.tackle_exponent);
                    if fail < 1.0
                        && self.rng.tackle_roll.bernoulli(1.0 - fail)
                        && self.state.play_mode.is_live()
                    {
                        success = true;
                        let alpha = dir.clamp(cfg.dash.min_moment, cfg.dash.max_moment) * deg;
                        let mut eff = (t.max_back_tackle_power
                            + (t.max_tackle_power - t.max_back_tackle_power)
                                * (1.0 - alpha.abs() / PI))
                            * t.tackle_power_rate;
                        eff *= 1.0 - 0.5 * r.y.atan2(r.x).abs() / PI;
                        let mut a = Vec2::polar(eff, body + alpha);
                        let kr = cfg.kick_rand(ty);
                        if kr > 0.0 {
                            let pos_rate = 0.5 + 0.5 * (1.0 - fail);
                            let speed_rate = 0.5
                                + 0.5 * self.state.ball.vel.norm()
                                    / (cfg.ball.speed_max * cfg.ball.decay);
                            let max_rand = kr * t.tackle_rand_factor * (pos_rate + speed_rate);
                            let rho = self.rng.tackle_noise.uniform(0.0, max_rand);
                            let phi = self.rng.tackle_noise.uniform(-PI, PI);
                            a += Vec2::polar(rho, phi);
                        }
                        self.scratch.ball_accel += a;
                    }
                }
                self.scratch.events.push(Event::Tackled {
                    player: id,
                    success,
                });
            }
            Command::Catch { dir } => {
                let c = &cfg.catch;
                let p = &self.state.players[i];
                if !p.goalie {
                    self.reject(i, "catch by a field player");
                    return;
                }
                if p.catch_ban > 0 || !self.state.play_mode.is_live() {
                    self.reject(i, "catch banned");
                    return;
                }
                let id = p.id;
                self.state.players[i].catch_ban = c.catch_ban_cycle;
                let p = &self.state.players[i];
                // δ = l·(stretch − 1): certain inside l − δ, linearly less likely out to l + δ.
                let delta = c.catchable_area_l * (ty.catchable_area_l_stretch - 1.0);
                let (l_min, l_max) = (c.catchable_area_l - delta, c.catchable_area_l + delta);
                let dir = p.body + dir.clamp(cfg.dash.min_moment, cfg.dash.max_moment) * deg;
                let q = (self.state.ball.pos - p.pos).rotate(-dir);
                let half_w = c.catchable_area_w * 0.5;
                let inside = q.x >= 0.0 && q.x <= l_max && q.y.abs() <= half_w;
                let success = inside && {
                    let prob = if q.x <= l_min {
                        c.catch_probability
                    } else {
                        (c.catch_probability
                            - c.catch_probability * (q.x - l_min) / (l_max - l_min))
                            .clamp(0.0, 1.0)
                    };
                    prob >= 1.0 || self.rng.tackle_roll.bernoulli(prob)
                };
                if success {
                    let ball = self.state.ball.pos;
                    let p = &mut self.state.players[i];
                    let rel = ball - p.pos;
                    let d = rel.norm();
                    let contact = cfg.ball.size + ty.player_size;
                    if d > 0.0 {
                        p.pos = ball - rel * (contact / d);
                    }
                    self.scratch.pending_body[i] = Some(rel.angle());
                    p.vel = Vec2::ZERO;
                    p.flags.caught = true;
                    self.collisions();
                }
                self.scratch.events.push(Event::Caught {
                    player: id,
                    success,
                });
            }
            Command::Move { .. } => {
                // Only legal before kick-off / after a goal in standard play; never in HFO play_on.
                if self.state.play_mode.is_live() {
                    self.reject(i, "move during play_on");
                }
            }
        }
    }

    fn move_ball(&mut self) {
        let cfg = &self.config;
        let b = &mut self.state.ball;
        let mut a = self.scratch.ball_accel;
        let mut v = b.vel;
        if a.x != 0.0 || a.y != 0.0 {
            let an = a.norm();
            if an > cfg.ball.accel_max {
                a = a * (cfg.ball.accel_max / an);
            }
            v += a;
            let vn = v.norm();
            if vn > cfg.ball.speed_max {
                v = v * (cfg.ball.speed_max / vn);
            }
        }
        let r = cfg.ball_rand();
        if r > 0.0 {
            v += noise(&mut self.rng.ball_noise, v, r);
        }
        v += wind(cfg, v, cfg.ball.weight, &mut self.rng.ball_noise);
        let mut pos = b.pos;
        move_with_posts(&mut pos, &mut v, cfg.ball.size, &mut self.rng.collision);
        b.pos = pos;
        b.vel = v * cfg.ball.decay;
    }

    fn move_player(&mut self, i: usize) {
        let cfg = &self.config;
        let p = &mut self.state.players[i];
        let ty = &cfg.player_types[p.player_type];
        let mut a = self.scratch.player_accel[i];
        let mut v = p.vel;
        if a.x != 0.0 || a.y != 0.0 {
            let an = a.norm();
            if an > cfg.player.player_accel_max {
                a = a * (cfg.player.player_accel_max / an);
            }
            v += a;
            let vn = v.norm();
            if vn > ty.player_speed_max {
                v = v * (ty.player_speed_max / vn);
            }
        }
        if let Some(b) = self.scratch.pending_body[i] {
            p.body = b;
        }
        let r = cfg.player_rand();
        if r > 0.0 {
            v += noise(&mut self.rng.player_noise, v, r);
        }
        v += wind(cfg, v, cfg.player.player_weight, &mut self.rng.player_noise);
        let mut pos = p.pos;
        if move_with_posts(&mut pos, &mut v, ty.player_size, &mut self.rng.collision) {
            p.flags.post_collision = true;
        }
        p.pos = pos;
        p.vel = v * ty.player_decay;
    }

    /// rcssserver's `collisions()`: up to `max_passes` passes of mass-free, averaged separation,
    /// then `v *= -0.1` once for every object that collided in any pass.
    fn collisions(&mut self) {
        let n = self.state.players.len();
        let s = &mut self.scratch;
        s.collided.iter_mut().for_each(|c| *c = false);
        let ball_r = self.config.ball.size;
        for _ in 0..self.config.collision.max_passes {
            s.centres[0] = self.state.ball.pos;
            for (c, p) in s.centres[1..].iter_mut().zip(&self.state.players) {
                *c = p.pos;
            }
            let pairs = self.world.overlapping_pairs(&s.centres);
            if pairs.is_empty() {
                break;
            }
            s.proposal_sum.iter_mut().for_each(|v| *v = Vec2::ZERO);
            s.proposal_count.iter_mut().for_each(|c| *c = 0);
            for &(i, j) in pairs {
                let ri = if i == 0 {
                    ball_r
                } else {
                    self.config.player_types[self.state.players[i - 1].player_type].player_size
                };
                let rj =
                    self.config.player_types[self.state.players[j - 1].player_type].player_size;
                let (pi, pj) =
                    separate(s.centres[i], ri, s.centres[j], rj, &mut self.rng.collision);
                s.proposal_sum[i] += pi;
                s.proposal_count[i] += 1;
                s.proposal_sum[j] += pj;
                s.proposal_count[j] += 1;
                s.collided[i] = true;
                s.collided[j] = true;
                if i == 0 {
                    self.state.players[j - 1].flags.ball_collision = true;
                } else {
                    self.state.players[i - 1].flags.player_collision = true;
                    self.state.players[j - 1].flags.player_collision = true;
                }
            }
            for k in 0..=n {
                if s.proposal_count[k] > 0 {
                    let p = s.proposal_sum[k] * (1.0 / s.proposal_count[k] as f64);
                    if k == 0 {
                        self.state.ball.pos = p;
                    } else {
                        self.state.players[k - 1].pos = p;
                    }
                }
            }
        }
        if s.collided[0] {
            self.state.ball.vel = self.state.ball.vel * -0.1;
        }
        for k in 1..=n {
            if s.collided[k] {
                let p = &mut self.state.players[k - 1];
                p.vel = p.vel * -0.1;
            }
        }
    }
}

/// Movement noise: `polar(U[0, rand·|v|], U[−π, π])` (`object.cpp:447-454`).
#[inline]
fn noise(rng: &mut Rng, v: Vec2, rand: f64) -> Vec2 {
    let rho = rng.uniform(0.0, rand * v.norm());
    let phi = rng.uniform(-PI, PI);
    Vec2::polar(rho, phi)
}

/// Wind (`object.cpp:457-473`): only when the effective wind_rand ≥ 1e−10; off in HFO.
#[inline]
fn wind(cfg: &SimConfig, v: Vec2, weight: f64, rng: &mut Rng) -> Vec2 {
    let wr = cfg.wind_rand();
    if wr < 1e-10 {
        return Vec2::ZERO;
    }
    let w = Vec2::polar(cfg.wind.wind_force, cfg.wind.wind_dir * PI / 180.0);
    let speed = v.norm();
    let k = weight * cfg.wind.wind_weight;
    Vec2::new(
        speed * (w.x + rng.uniform(-wr, wr)) / k,
        speed * (w.y + rng.uniform(-wr, wr)) / k,
    )
}

/// rcssserver's `calcCollisionPos`: both objects move equally (mass ignored) to just touching,
/// along the line through their midpoint.
fn separate(a: Vec2, ra: f64, b: Vec2, rb: f64, rng: &mut Rng) -> (Vec2, Vec2) {
    let m = (a + b) * 0.5;
    let mut u = a - m;
    let un = u.norm();
    if a == b || (un < 1e-10 && (b - m).norm() < 1e-10) {
        u = Vec2::polar(1.0, rng.uniform(-PI, PI));
    } else {
        u = u * (1.0 / un);
    }
    let mut d = (ra + rb) * 0.5 + 1e-10;
    let mut na = m + u * d;
    let mut nb = m - u * d;
    let mut k = 0;
    while na.dist(nb) < ra + rb && k < 10 {
        d *= 1.0001;
        na = m + u * d;
        nb = m - u * d;
        k += 1;
    }
    (na, nb)
}

/// Goal-post handling and the move `p += v` (`object.cpp:502-620`). Returns whether a post was hit.
fn move_with_posts(pos: &mut Vec2, vel: &mut Vec2, radius: f64, rng: &mut Rng) -> bool {
    let r = GOAL_POST_RADIUS + radius;
    let mut hit = false;
    // 1. Already overlapping a post (pushed there by a collision): project out radially, reflect v.
    for _ in 0..4 {
        let c = nearest_post(*pos);
        let off = *pos - c;
        if off.norm2() >= r * r {
            break;
        }
        let dir = if off.norm2() == 0.0 {
            Vec2::polar(1.0, rng.uniform(-PI, PI))
        } else {
            off * (1.0 / off.norm())
        };
        let mut scale = r;
        let mut np = c + dir * scale;
        while (np - c).norm2() < r * r {
            scale *= 1.01;
            np = c + dir * scale;
        }
        *pos = np;
        if vel.x != 0.0 || vel.y != 0.0 {
            let vn = vel.dot(dir);
            *vel -= dir * (2.0 * vn);
        }
        hit = true;
    }
    // 2. Swept test along the move, reflecting the remaining displacement at each hit.
    let mut q = *pos + *vel;
    for _ in 0..8 {
        if *pos == q {
            break;
        }
        let Some((t, c)) = sweep_posts(*pos, q, radius) else {
            break;
        };
        let h = *pos + (q - *pos) * t;
        let nrm = {
            let d = h - c;
            let dn = d.norm();
            if dn > 0.0 {
                d * (1.0 / dn)
            } else {
                Vec2::new(1.0, 0.0)
            }
        };
        *pos = h + nrm * 1e-10;
        let rest = q - *pos;
        let reflected = rest - nrm * (2.0 * rest.dot(nrm));
        q = *pos + reflected;
        let speed = vel.norm();
        let rn = reflected.norm();
        if rn > 0.0 {
            *vel = reflected * (speed / rn);
        }
        hit = true;
    }
    *pos = q;
    hit
}

/// `updateStamina` (15.2.2, v13+ capacity model, `player.cpp:2409-2483`).
fn update_stamina(p: &mut PlayerState, cfg: &SimConfig) {
    let s = &cfg.stamina;
    let ty = &cfg.player_types[p.player_type];
    if p.stamina <= s.recover_dec_thr * s.stamina_max && p.recovery > s.recover_min {
        p.recovery = (p.recovery - s.recover_dec).max(s.recover_min);
    }
    if p.stamina <= s.effort_dec_thr * s.stamina_max && p.effort > ty.effort_min {
        p.effort = (p.effort - s.effort_dec).max(ty.effort_min);
    }
    if p.stamina >= s.effort_inc_thr * s.stamina_max && p.effort < ty.effort_max {
        p.effort = (p.effort + s.effort_inc).min(ty.effort_max);
    }
    let mut inc = (p.recovery * ty.stamina_inc_max).min(s.stamina_max - p.stamina);
    if s.stamina_capacity >= 0.0 {
        inc = inc.min(p.capacity);
    }
    p.stamina = (p.stamina + inc).min(s.stamina_max);
    if s.stamina_capacity >= 0.0 {
        p.capacity = (p.capacity - inc).max(0.0);
    }
}

/// Restores stamina, effort, recovery and capacity in full (`recoverAll`).
pub(crate) fn recover_all(p: &mut PlayerState, cfg: &SimConfig) {
    p.stamina = cfg.stamina.stamina_max;
    p.effort = cfg.player_types[p.player_type].effort_max;
    p.recovery = cfg.stamina.recover_init;
    p.capacity = cfg.stamina.stamina_capacity;
}
