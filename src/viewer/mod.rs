//! `halffield view`: a window that plays a live match or scrubs through a recording (feature
//! `viewer`).
//!
//! # How it works
//! 1. A [`session::Session`] is what is shown: a live env with a built-in policy per side, or a
//!    recording read from disk. It is built before any window opens, so a bad task, policy or
//!    recording path fails with a clear error even without a display.
//! 2. [`controller::Controller`] is the pure playback state machine (play / pause / step /
//!    speed / scrub / reset). Each frame it is told the elapsed time and answers how many cycles
//!    to advance; the session advances them (live) or moves to the cursor (replay).
//! 3. [`overlay::viewer_scene`] builds the field with `render::scene`'s building blocks plus the
//!    overlays, and [`crate::render::ScenePipeline`] — the headless renderer's drawing code —
//!    draws it into the window's surface texture, in the viewport left free by the panels.
//! 4. `app` is the only winit / egui code: one window, one wgpu surface on the same kind of
//!    device the headless renderer uses, egui panels drawn by egui-wgpu in a second pass on top.
//!    [`panels`] computes the panels' contents as plain data.
//! 5. `--screenshot PATH --exit-after-frames N` draws N frames in the real window, reads the last
//!    surface texture back ([`crate::render::read_texture`]) and writes it as PNG, for CI.
//!
//! The viewer reads states and never writes them: the simulation is advanced only through
//! [`crate::hfo::Env::step`], exactly as `halffield eval` does.

mod app;
pub mod controller;
pub mod overlay;
pub mod panels;
pub mod session;

use std::path::PathBuf;

use crate::hfo::{EnvError, TaskConfig};
use crate::logs::recording::RecordingError;
use crate::render::RenderError;

/// Policies the viewer offers: the built-ins `halffield eval` knows.
pub const POLICIES: [&str; 8] = [
    "chase",
    "chase-corner",
    "handcoded",
    "shoot-move",
    "dribble-shoot",
    "dribbleto-kickto",
    "random",
    "noop",
];

/// Everything that stops the viewer.
#[derive(Debug, thiserror::Error)]
pub enum ViewerError {
    /// No window system to open a window on.
    #[error(
        "no display: {0}. The viewer opens a window on X11 (Wayland desktops through XWayland); \
         on a machine without a screen run it under Xvfb: `xvfb-run -a halffield view …` \
         (apt-get install xvfb). The headless commands (`render`, `heatmap`) need no display"
    )]
    NoDisplay(String),
    /// The window or event loop failed.
    #[error("cannot open the viewer window: {0}")]
    Window(String),
    /// The GPU cannot present to the window.
    #[error("the GPU cannot draw into the window: {0}")]
    Surface(String),
    /// Adapter, device or readback error (shared with the headless renderer).
    #[error(transparent)]
    Render(#[from] RenderError),
    /// A recording could not be read.
    #[error(transparent)]
    Recording(#[from] RecordingError),
    /// The env failed.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// Unknown policy name.
    #[error("unknown policy `{0}`: built-in policies are {list}, or `checkpoint:PATH` (a `train` checkpoint, with the `learn` feature)", list = POLICIES.join(", "))]
    Policy(String),
    /// A `checkpoint:PATH` policy that cannot be used.
    #[error("policy `checkpoint:{0}`: {1}")]
    Checkpoint(String, String),
    /// The recording file is not there.
    #[error(
        "recording `{}` does not exist (make one with `halffield record --out FILE`)",
        .0.display()
    )]
    MissingRecording(PathBuf),
    /// A command-line value the viewer cannot use.
    #[error("{0}")]
    Options(String),
}

/// What to show.
#[derive(Clone, Debug)]
pub enum Source {
    /// A live match.
    Live {
        /// Task.
        task: Box<TaskConfig>,
        /// Policy of the offense agents.
        offense: String,
        /// Policy of the defense agents (if the task has any).
        defense: String,
        /// Root seed.
        seed: u64,
    },
    /// A recording (`halffield record`).
    Replay(PathBuf),
}

/// The options of `halffield view`.
#[derive(Clone, Debug)]
pub struct ViewerOptions {
    /// What to show.
    pub source: Source,
    /// Initial window size (logical px).
    pub size: (u32, u32),
    /// Initial [`controller::SPEEDS`] index.
    pub speed: usize,
    /// Save the last frame as PNG here (with `exit_after_frames`).
    pub screenshot: Option<PathBuf>,
    /// Close after this many frames.
    pub exit_after_frames: Option<u64>,
    /// Print frame-time statistics on exit.
    pub stats: bool,
    /// Wait for the display's refresh (off: draw as fast as possible).
    pub vsync: bool,
}

/// Opens the viewer and runs it until the window closes.
pub fn run(opts: ViewerOptions) -> Result<(), ViewerError> {
    if opts.screenshot.is_some() && opts.exit_after_frames.is_none() {
        return Err(ViewerError::Options(
            "--screenshot needs --exit-after-frames N (the frame to save)".into(),
        ));
    }
    if opts.exit_after_frames == Some(0) {
        return Err(ViewerError::Options(
            "--exit-after-frames must be at least 1".into(),
        ));
    }
    let session = session::Session::open(&opts.source)?;
    app::run(opts, session)
}
