//! The viewer's playback controller: play / pause, single steps, speed, replay scrubbing and
//! resets, as a pure state machine (no window, GPU or egui types), so it is unit-tested.
//!
//! # How it works
//! 1. Inputs ([`Input`]) come from buttons and keyboard shortcuts; [`Controller::handle`] applies
//!    them to the state (playing flag, speed index, queued single steps, replay cursor, reset
//!    request).
//! 2. Once per rendered frame, [`Controller::tick`] is given the frame's wall-clock duration and
//!    answers how many cycles to advance ([`Tick`]): at a finite speed, cycles accrue at
//!    [`CYCLES_PER_SECOND`] × the multiplier (HFO's real time is 10 cycles/s) and whole cycles
//!    are paid out, at most [`MAX_CYCLES_PER_FRAME`] (a stalled frame drops its debt instead of
//!    racing afterwards); at [`Speed::Max`] every frame advances [`MAX_CYCLES_PER_FRAME`].
//! 3. Live, the caller runs the cycles and any reset itself. In a replay the controller owns a
//!    [`Timeline`] (cursor over every cycle of every episode) and moves the cursor: playing stops
//!    at the last cycle, scrubbing jumps anywhere.

/// HFO's real time: one server cycle per 100 ms.
pub const CYCLES_PER_SECOND: f64 = 10.0;

/// Cycles per frame at [`Speed::Max`], and the most any frame advances at a finite speed.
pub const MAX_CYCLES_PER_FRAME: u32 = 50;

/// A playback speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Speed {
    /// A multiple of real time (1.0 = 10 cycles/s).
    Times(f64),
    /// [`MAX_CYCLES_PER_FRAME`] cycles every frame: as fast as the window draws.
    Max,
}

impl Speed {
    /// "0.25×", "1×", "max".
    pub fn label(self) -> String {
        match self {
            Speed::Times(x) => format!("{x}×"),
            Speed::Max => "max".into(),
        }
    }
}

/// The selectable speeds, slowest first.
pub const SPEEDS: [Speed; 9] = [
    Speed::Times(0.25),
    Speed::Times(0.5),
    Speed::Times(1.0),
    Speed::Times(2.0),
    Speed::Times(4.0),
    Speed::Times(8.0),
    Speed::Times(16.0),
    Speed::Times(32.0),
    Speed::Max,
];

/// Index of real time (1×) in [`SPEEDS`]: the default.
pub const REAL_TIME: usize = 2;

/// The [`SPEEDS`] index of a speed given on the command line: `max` or a multiplier such as
/// `0.25`, `1`, `4x`.
pub fn parse_speed(text: &str) -> Option<usize> {
    let t = text.trim();
    if t.eq_ignore_ascii_case("max") {
        return Some(SPEEDS.len() - 1);
    }
    let t = t.trim_end_matches(['x', '×']);
    let x: f64 = t.parse().ok()?;
    SPEEDS
        .iter()
        .position(|s| matches!(*s, Speed::Times(m) if (m - x).abs() < 1e-9))
}

/// A user command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Input {
    /// Play if paused, pause if playing.
    TogglePlay,
    /// Pause and advance one cycle.
    Step,
    /// Pause and go back one cycle (replay only).
    StepBack,
    /// Next faster speed.
    Faster,
    /// Next slower speed.
    Slower,
    /// A [`SPEEDS`] index (clamped).
    SetSpeed(usize),
    /// Live: a new match from a new seed. Replay: back to the first cycle.
    Reset,
    /// Replay: jump to a cycle of the whole timeline (clamped).
    Seek(usize),
    /// Replay: the first cycle of the next episode.
    NextEpisode,
    /// Replay: the first cycle of this episode, or of the previous one when already there.
    PrevEpisode,
}

/// What one frame must do.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Tick {
    /// Live: cycles to run. Replay: cycles the cursor moved forward by playing or stepping.
    pub cycles: u32,
    /// Live: restart from this seed before running `cycles`.
    pub reset: Option<u64>,
}

/// A recording's cycles as one line: episode `e` occupies `starts[e] .. starts[e] + lengths[e]`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Timeline {
    starts: Vec<usize>,
    len: usize,
    cursor: usize,
}

impl Timeline {
    /// A timeline over episodes of the given cycle counts (empty episodes take no room).
    pub fn new(episode_lengths: &[usize]) -> Timeline {
        let mut starts = Vec::with_capacity(episode_lengths.len());
        let mut len = 0;
        for &n in episode_lengths {
            starts.push(len);
            len += n;
        }
        Timeline {
            starts,
            len,
            cursor: 0,
        }
    }

    /// Total cycles.
    pub fn len(&self) -> usize {
        self.len
    }

    /// No cycles at all.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Number of episodes.
    pub fn episodes(&self) -> usize {
        self.starts.len()
    }

    /// The cycle shown (0-based over the whole timeline).
    pub fn cursor(&self) -> usize {
        self.cursor
    }

    /// (episode, cycle within the episode) of a timeline position.
    pub fn locate(&self, pos: usize) -> (usize, usize) {
        // The last episode starting at or before `pos` (empty episodes share a start with the
        // next one, so the later wins).
        let e = self.starts.partition_point(|&s| s <= pos).saturating_sub(1);
        (e, pos - self.starts.get(e).copied().unwrap_or(0))
    }

    /// Timeline position of an episode's first cycle.
    pub fn episode_start(&self, episode: usize) -> usize {
        self.starts
            .get(episode)
            .copied()
            .unwrap_or(self.len)
            .min(self.last())
    }

    fn last(&self) -> usize {
        self.len.saturating_sub(1)
    }

    fn seek(&mut self, pos: usize) {
        self.cursor = pos.min(self.last());
    }
}

/// The playback state machine.
#[derive(Clone, Debug, PartialEq)]
pub struct Controller {
    playing: bool,
    speed: usize,
    owed: f64,
    queued_steps: u32,
    seed: u64,
    pending_reset: Option<u64>,
    timeline: Option<Timeline>,
}

impl Controller {
    /// Live play from `seed`, playing at real time.
    pub fn live(seed: u64) -> Controller {
        Controller {
            playing: true,
            speed: REAL_TIME,
            owed: 0.0,
            queued_steps: 0,
            seed,
            pending_reset: None,
            timeline: None,
        }
    }

    /// Replay of episodes of the given cycle counts, playing at real time from the first cycle.
    pub fn replay(episode_lengths: &[usize]) -> Controller {
        Controller {
            timeline: Some(Timeline::new(episode_lengths)),
            ..Controller::live(0)
        }
    }

    /// Playing (not paused).
    pub fn playing(&self) -> bool {
        self.playing
    }

    /// The [`SPEEDS`] index in use.
    pub fn speed_index(&self) -> usize {
        self.speed
    }

    /// The speed in use.
    pub fn speed(&self) -> Speed {
        SPEEDS[self.speed]
    }

    /// Live: the seed of the match shown.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The replay timeline (`None` live).
    pub fn timeline(&self) -> Option<&Timeline> {
        self.timeline.as_ref()
    }

    /// Applies one command.
    pub fn handle(&mut self, input: Input) {
        match input {
            Input::TogglePlay => {
                self.playing = !self.playing;
                self.owed = 0.0;
                // Play at the end of a replay starts it over.
                if let Some(t) = &mut self.timeline
                    && self.playing
                    && t.cursor >= t.last()
                {
                    t.seek(0);
                }
            }
            Input::Step => {
                self.playing = false;
                self.queued_steps = self.queued_steps.saturating_add(1);
            }
            Input::StepBack => {
                self.playing = false;
                if let Some(t) = &mut self.timeline {
                    t.seek(t.cursor.saturating_sub(1));
                }
            }
            Input::Faster => self.speed = (self.speed + 1).min(SPEEDS.len() - 1),
            Input::Slower => self.speed = self.speed.saturating_sub(1),
            Input::SetSpeed(i) => self.speed = i.min(SPEEDS.len() - 1),
            Input::Reset => match &mut self.timeline {
                Some(t) => t.seek(0),
                None => {
                    self.seed = self.seed.wrapping_add(1);
                    self.pending_reset = Some(self.seed);
                    self.queued_steps = 0;
                    self.owed = 0.0;
                }
            },
            Input::Seek(pos) => {
                if let Some(t) = &mut self.timeline {
                    t.seek(pos);
                }
            }
            Input::NextEpisode => {
                if let Some(t) = &mut self.timeline {
                    let (e, _) = t.locate(t.cursor);
                    t.seek(t.episode_start(e + 1));
                }
            }
            Input::PrevEpisode => {
                if let Some(t) = &mut self.timeline {
                    let (e, c) = t.locate(t.cursor);
                    // At an episode's first cycle: the episode holding the cycle before it
                    // (empty episodes have no cycles to land on).
                    let target = if c == 0 {
                        t.locate(t.cursor.saturating_sub(1)).0
                    } else {
                        e
                    };
                    t.seek(t.episode_start(target));
                }
            }
        }
    }

    /// Live: a new match from `seed` (e.g. after choosing another task), as [`Input::Reset`] does.
    pub fn restart(&mut self, seed: u64) {
        self.seed = seed;
        self.pending_reset = Some(seed);
        self.queued_steps = 0;
        self.owed = 0.0;
    }

    /// Advances the clock by one frame of `dt` seconds.
    pub fn tick(&mut self, dt: f64) -> Tick {
        let dt = if dt.is_finite() { dt.max(0.0) } else { 0.0 };
        let mut cycles = std::mem::take(&mut self.queued_steps);
        if self.playing {
            cycles += match self.speed() {
                Speed::Max => MAX_CYCLES_PER_FRAME,
                Speed::Times(x) => {
                    self.owed += dt * CYCLES_PER_SECOND * x;
                    let whole = self.owed.floor();
                    if whole >= MAX_CYCLES_PER_FRAME as f64 {
                        self.owed = 0.0;
                        MAX_CYCLES_PER_FRAME
                    } else {
                        self.owed -= whole;
                        whole as u32
                    }
                }
            };
        }
        let cycles = cycles.min(MAX_CYCLES_PER_FRAME);
        match &mut self.timeline {
            None => Tick {
                cycles,
                reset: self.pending_reset.take(),
            },
            Some(t) => {
                let before = t.cursor;
                t.seek(before + cycles as usize);
                if t.cursor >= t.last() {
                    self.playing = false;
                }
                Tick {
                    cycles: (t.cursor - before) as u32,
                    reset: None,
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn real_time_pays_ten_cycles_per_second() {
        let mut c = Controller::live(7);
        assert!(c.playing());
        assert_eq!(c.speed(), Speed::Times(1.0));
        let total: u32 = (0..60).map(|_| c.tick(1.0 / 60.0).cycles).sum();
        assert!((9..=10).contains(&total), "{total}");
        let total: u32 = (0..600).map(|_| c.tick(1.0 / 60.0).cycles).sum();
        assert!((99..=101).contains(&total), "{total}");
    }

    #[test]
    fn pause_stops_and_step_advances_exactly_one() {
        let mut c = Controller::live(0);
        c.handle(Input::TogglePlay);
        assert!(!c.playing());
        assert_eq!(c.tick(10.0).cycles, 0);
        c.handle(Input::Step);
        assert_eq!(c.tick(0.0).cycles, 1);
        assert_eq!(c.tick(1.0).cycles, 0);
        // Step while playing pauses.
        c.handle(Input::TogglePlay);
        c.handle(Input::Step);
        assert!(!c.playing());
        assert_eq!(c.tick(1.0).cycles, 1);
    }

    #[test]
    fn speeds_clamp_and_max_is_a_fixed_batch() {
        let mut c = Controller::live(0);
        for _ in 0..20 {
            c.handle(Input::Slower);
        }
        assert_eq!(c.speed(), Speed::Times(0.25));
        // 0.25× = 2.5 cycles/s.
        let total: u32 = (0..40).map(|_| c.tick(0.1).cycles).sum();
        assert_eq!(total, 10);
        for _ in 0..20 {
            c.handle(Input::Faster);
        }
        assert_eq!(c.speed(), Speed::Max);
        assert_eq!(c.tick(0.0).cycles, MAX_CYCLES_PER_FRAME);
        c.handle(Input::SetSpeed(99));
        assert_eq!(c.speed(), Speed::Max);
        c.handle(Input::SetSpeed(REAL_TIME));
        assert_eq!(c.speed().label(), "1×");
    }

    #[test]
    fn a_stalled_frame_does_not_race_afterwards() {
        let mut c = Controller::live(0);
        c.handle(Input::SetSpeed(SPEEDS.len() - 2)); // 32×
        assert_eq!(c.tick(60.0).cycles, MAX_CYCLES_PER_FRAME);
        assert!(c.tick(0.01).cycles <= 4);
        assert_eq!(c.tick(f64::NAN).cycles, 0);
    }

    #[test]
    fn live_reset_takes_the_next_seed_once() {
        let mut c = Controller::live(41);
        c.handle(Input::Step);
        c.handle(Input::Reset);
        let t = c.tick(0.0);
        assert_eq!(t.reset, Some(42));
        assert_eq!(c.seed(), 42);
        assert_eq!(c.tick(0.0).reset, None);
        c.restart(5);
        assert_eq!(c.tick(0.0).reset, Some(5));
        // Replay-only inputs do nothing live.
        c.handle(Input::Seek(10));
        c.handle(Input::NextEpisode);
        assert!(c.timeline().is_none());
    }

    #[test]
    fn replay_plays_to_the_end_and_stops() {
        let mut c = Controller::replay(&[3, 4]);
        let t = c.timeline().unwrap();
        assert_eq!((t.len(), t.episodes(), t.cursor()), (7, 2, 0));
        c.handle(Input::SetSpeed(SPEEDS.len() - 1));
        assert_eq!(c.tick(0.0).cycles, 6);
        assert_eq!(c.timeline().unwrap().cursor(), 6);
        assert!(!c.playing());
        assert_eq!(c.tick(1.0).cycles, 0);
        // Play at the end restarts.
        c.handle(Input::TogglePlay);
        assert_eq!(c.timeline().unwrap().cursor(), 0);
        assert!(c.playing());
    }

    #[test]
    fn scrubbing_and_episode_jumps() {
        let mut c = Controller::replay(&[3, 0, 4, 2]);
        let t = c.timeline().unwrap();
        assert_eq!(t.locate(0), (0, 0));
        assert_eq!(t.locate(2), (0, 2));
        assert_eq!(t.locate(3), (2, 0)); // the empty episode 1 is skipped
        assert_eq!(t.locate(8), (3, 1));
        c.handle(Input::Seek(100));
        assert_eq!(c.timeline().unwrap().cursor(), 8);
        c.handle(Input::Seek(4));
        // Each input and the cursor after it.
        for (input, cursor) in [
            (Input::PrevEpisode, 3),
            (Input::PrevEpisode, 0),
            (Input::NextEpisode, 3),
            (Input::NextEpisode, 7),
            (Input::NextEpisode, 8),
            (Input::StepBack, 7),
        ] {
            c.handle(input);
            assert_eq!(c.timeline().unwrap().cursor(), cursor, "after {input:?}");
        }
        assert!(!c.playing());
        c.handle(Input::Step);
        assert_eq!(c.tick(0.0).cycles, 1);
        assert_eq!(c.timeline().unwrap().cursor(), 8);
        c.handle(Input::Reset);
        assert_eq!(c.timeline().unwrap().cursor(), 0);
        assert_eq!(c.tick(0.0).reset, None);
    }

    #[test]
    fn empty_replay_is_safe() {
        let mut c = Controller::replay(&[]);
        c.handle(Input::NextEpisode);
        c.handle(Input::PrevEpisode);
        c.handle(Input::StepBack);
        assert_eq!(c.tick(1.0).cycles, 0);
        assert_eq!(c.timeline().unwrap().cursor(), 0);
    }

    #[test]
    fn speeds_parse_from_the_command_line() {
        assert_eq!(parse_speed("max"), Some(SPEEDS.len() - 1));
        assert_eq!(parse_speed("1"), Some(REAL_TIME));
        assert_eq!(parse_speed("0.25"), Some(0));
        assert_eq!(parse_speed("4x"), Some(4));
        assert_eq!(parse_speed("3"), None);
        assert_eq!(parse_speed("fast"), None);
    }
}
