//! The match state: plain data (`Clone`, `PartialEq`, `serde`), nothing else.
//!
//! # How it works
//! 1. [`MatchState`] holds everything that determines the future of a match except the configuration
//!    and the random streams (those live beside it in [`crate::sim::Snapshot`]).
//! 2. Positions are metres in rcssserver's global frame (the left team's frame: +x toward the right goal,
//!    +y "down" on a monitor), velocities are metres per cycle *after* the cycle's decay (what the server
//!    logs and sends), angles are radians in (−π, π].
//! 3. Scratch memory of the step (accumulators, contact lists) is not state; it lives in
//!    [`crate::sim::Match`] and is rebuilt every cycle.

use serde::{Deserialize, Serialize};

/// A 2D vector in metres (or metres per cycle): glam's `DVec2` (f64, as rcssserver computes).
/// Nothing outside `sim::physics` sees a rapier/nalgebra type.
///
/// glam's arithmetic is rcssserver's order of operations: `length` is `sqrt(x·x + y·y)` like
/// `PVector::r()`, `rotate(Vec2::from_angle(θ))` is `(x cos θ − y sin θ, x sin θ + y cos θ)`, so the
/// oracle traces stay bit-exact. [`Vec2Ext`] adds the two operations whose rcssserver form glam
/// does not have.
pub type Vec2 = glam::DVec2;

/// rcssserver's forms of the polar constructor and of a vector's direction.
pub trait Vec2Ext {
    /// `(r cos θ, r sin θ)`, rcssserver's `PVector::fromPolar`.
    fn polar(r: f64, theta: f64) -> Self;
    /// Direction `atan2(y, x)`; the zero vector (either sign of zero) has direction 0, as
    /// rcssserver's `PVector::th()` (glam's `to_angle` gives ±π for `(−0, ±0)`).
    fn angle(self) -> f64;
}

impl Vec2Ext for Vec2 {
    #[inline]
    fn polar(r: f64, theta: f64) -> Vec2 {
        let (s, c) = theta.sin_cos();
        Vec2::new(r * c, r * s)
    }

    #[inline]
    fn angle(self) -> f64 {
        if self.x == 0.0 && self.y == 0.0 {
            0.0
        } else {
            self.y.atan2(self.x)
        }
    }
}

/// Normalises an angle in radians into [−π, π] (rcssserver's `normalize_angle`).
#[inline]
pub fn normalize_angle(mut a: f64) -> f64 {
    if !a.is_finite() {
        return 0.0;
    }
    if a.abs() > 2.0 * std::f64::consts::PI {
        a %= 2.0 * std::f64::consts::PI;
    }
    if a < -std::f64::consts::PI {
        a += 2.0 * std::f64::consts::PI;
    }
    if a > std::f64::consts::PI {
        a -= 2.0 * std::f64::consts::PI;
    }
    a
}

/// Team side. In HFO the offense is always [`Side::Left`] and attacks the +x goal.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Side {
    /// The left team (HFO offense), attacking x = +52.5.
    Left,
    /// The right team (HFO defense), defending x = +52.5.
    Right,
}

impl Side {
    /// rcssserver's one-letter side (`l`/`r`) as used in logs, upper-case as in HFO messages.
    pub fn letter(self) -> char {
        match self {
            Side::Left => 'L',
            Side::Right => 'R',
        }
    }
}

/// A player's identity: side and uniform number (1–11).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct PlayerId {
    /// Team side.
    pub side: Side,
    /// Uniform number, 1–11.
    pub unum: u8,
}

/// What happened to a player in the last cycle (rcssserver's per-cycle state bits).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct CycleFlags {
    /// A kick command was executed (accepted and kickable).
    pub kicked: bool,
    /// A tackle command was executed (success or failure).
    pub tackled: bool,
    /// A catch command succeeded.
    pub caught: bool,
    /// The player and the ball overlapped at the end of the step.
    pub ball_collision: bool,
    /// The player overlapped another player at the end of the step.
    pub player_collision: bool,
    /// The player touched a goal post during its move.
    pub post_collision: bool,
}

/// One player.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlayerState {
    /// Side and uniform number.
    pub id: PlayerId,
    /// Goalie (may catch).
    pub goalie: bool,
    /// Index into `SimConfig::player_types` (HFO uses type 0 only).
    pub player_type: usize,
    /// Position, m.
    pub pos: Vec2,
    /// Velocity after the last cycle's decay, m/cycle.
    pub vel: Vec2,
    /// Body direction (committed), rad.
    pub body: f64,
    /// Neck angle relative to the body, rad (no physical effect; kept for logs and features).
    pub neck: f64,
    /// Stamina, [0, stamina_max].
    pub stamina: f64,
    /// Effort, [effort_min, effort_max].
    pub effort: f64,
    /// Recovery, [recover_min, 1].
    pub recovery: f64,
    /// Remaining stamina capacity (v13+ model).
    pub capacity: f64,
    /// Cycles the player stays frozen after a tackle; body commands need 0.
    pub tackle_cycles: u32,
    /// Cycles until the goalie may try to catch again.
    pub catch_ban: u32,
    /// What happened in the last cycle.
    pub flags: CycleFlags,
}

impl PlayerState {
    /// A type-0 player at rest, fully rested, facing its side's default direction.
    pub fn new(
        id: PlayerId,
        goalie: bool,
        pos: Vec2,
        stamina: &crate::sim::config::StaminaParams,
    ) -> PlayerState {
        PlayerState {
            id,
            goalie,
            player_type: 0,
            pos,
            vel: Vec2::ZERO,
            body: match id.side {
                Side::Left => 0.0,
                Side::Right => std::f64::consts::PI,
            },
            neck: 0.0,
            stamina: stamina.stamina_max,
            effort: stamina.effort_init,
            recovery: stamina.recover_init,
            capacity: stamina.stamina_capacity,
            tackle_cycles: 0,
            catch_ban: 0,
            flags: CycleFlags::default(),
        }
    }

    /// rcssserver's `PlayerState` bit set as the game log prints it
    /// (0x1 STAND, 0x2 KICK, 0x8 GOALIE, 0x10 CATCH, 0x40 BALL_TO_PLAYER, 0x400 BALL_COLLIDE,
    /// 0x800 PLAYER_COLLIDE, 0x1000 TACKLE, 0x10000 POST_COLLIDE).
    pub fn rcg_state_bits(&self) -> u32 {
        let f = &self.flags;
        [
            (f.kicked, 0x2),
            (self.goalie, 0x8),
            (f.caught, 0x10),
            (f.ball_collision, 0x40 | 0x400),
            (f.player_collision, 0x800),
            (f.tackled, 0x1000),
            (f.post_collision, 0x10000),
        ]
        .into_iter()
        .filter(|&(on, _)| on)
        .fold(0x1, |s, (_, bit)| s | bit)
    }
}

/// The ball.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BallState {
    /// Position, m.
    pub pos: Vec2,
    /// Velocity after the last cycle's decay, m/cycle.
    pub vel: Vec2,
}

/// Play mode. HFO passes through `BeforeKickOff` only instantaneously, so a running match is `PlayOn`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PlayMode {
    /// Before kick-off.
    BeforeKickOff,
    /// Play on: the only live mode in HFO.
    PlayOn,
}

impl PlayMode {
    /// A live mode: kicks and tackles take effect.
    pub fn is_live(self) -> bool {
        matches!(self, PlayMode::PlayOn)
    }
}

/// Who last had the ball near them, as the HFO referee tracks it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Holder {
    /// Nobody has been within the kickable area since the trial started (`U`, unum −1).
    Nobody,
    /// That player was the last within the kickable area.
    Player(PlayerId),
}

/// The HFO referee's bookkeeping (`HFORef`). Part of the state: it decides the episode's future.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RefereeState {
    /// Ball position at the end of the previous analysis.
    pub prev_ball: Vec2,
    /// Consecutive cycles a defender held the ball since the last offense possession.
    pub take_time: u32,
    /// Cycles without any player within the kickable area.
    pub untouched: u32,
    /// Last holder.
    pub holder: Holder,
    /// Cycle at which the current trial started.
    pub trial_start: u64,
    /// Cycle of the terminal event of the current trial, if it has ended.
    pub over_time: Option<u64>,
    /// Trials started so far (the first trial is 1).
    pub trials: u64,
    /// `true` once `max_trials`/`max_frames` was exceeded.
    pub finished: bool,
}

impl Default for RefereeState {
    fn default() -> Self {
        RefereeState {
            prev_ball: Vec2::ZERO,
            take_time: 0,
            untouched: 0,
            holder: Holder::Nobody,
            trial_start: 0,
            over_time: None,
            trials: 0,
            finished: false,
        }
    }
}

/// Everything that evolves in a match.
#[derive(Debug, PartialEq, Serialize, Deserialize)]
pub struct MatchState {
    /// Server cycle (rcssserver's `time`).
    pub time: u64,
    /// Play mode.
    pub play_mode: PlayMode,
    /// The ball.
    pub ball: BallState,
    /// Players: the left team first, then the right team, each in increasing uniform number
    /// (the server's scan order).
    pub players: Vec<PlayerState>,
    /// The HFO referee's bookkeeping.
    pub referee: RefereeState,
}

impl Clone for MatchState {
    fn clone(&self) -> Self {
        let MatchState {
            time,
            play_mode,
            ball,
            players,
            referee,
        } = self;
        MatchState {
            time: *time,
            play_mode: *play_mode,
            ball: ball.clone(),
            players: players.clone(),
            referee: referee.clone(),
        }
    }

    /// Field by field, so that the players' buffer is reused (no allocation once it is large
    /// enough: the scripted players' scratch copies rely on this). Both functions destructure
    /// every field, so a new one cannot be forgotten.
    fn clone_from(&mut self, source: &Self) {
        let MatchState {
            time,
            play_mode,
            ball,
            players,
            referee,
        } = source;
        self.time = *time;
        self.play_mode = *play_mode;
        self.ball = ball.clone();
        self.players.clone_from(players);
        self.referee = referee.clone();
    }
}

impl MatchState {
    /// A test fixture: play on at time 0 with these players and this ball (the referee's
    /// previous ball where the ball is).
    #[cfg(test)]
    pub(crate) fn play_on(players: Vec<PlayerState>, ball: Vec2, ball_vel: Vec2) -> MatchState {
        MatchState {
            time: 0,
            play_mode: PlayMode::PlayOn,
            ball: BallState {
                pos: ball,
                vel: ball_vel,
            },
            players,
            referee: RefereeState {
                prev_ball: ball,
                ..RefereeState::default()
            },
        }
    }

    /// Index of a player in [`MatchState::players`].
    pub fn index_of(&self, id: PlayerId) -> Option<usize> {
        self.players.iter().position(|p| p.id == id)
    }

    /// The player with this id.
    pub fn player(&self, id: PlayerId) -> Option<&PlayerState> {
        self.players.iter().find(|p| p.id == id)
    }

    /// Whether any value in the state is NaN or infinite (an invariant that must never hold).
    pub fn has_non_finite(&self) -> bool {
        !self.ball.pos.is_finite()
            || !self.ball.vel.is_finite()
            || self.players.iter().any(|p| {
                !p.pos.is_finite()
                    || !p.vel.is_finite()
                    || !p.body.is_finite()
                    || !p.stamina.is_finite()
                    || !p.effort.is_finite()
                    || !p.recovery.is_finite()
            })
    }
}
