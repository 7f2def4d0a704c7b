//! Headless rendering: state → [`Scene`] → [`Renderer`] → [`Frame`] → PNG / GIF / MP4 / heatmap.
//!
//! # How it works
//! 1. [`scene()`] turns a [`MatchState`] and a [`Style`] into shapes in field metres, on the CPU.
//!    It reads the state and never writes it; this module imports only `sim::state` and
//!    `sim::field`.
//! 2. [`Renderer`] owns one wgpu device (a real GPU or Mesa's lavapipe), triangulates scenes on the
//!    CPU into one vertex buffer, draws with 4× MSAA into an off-screen texture and reads frames
//!    back in batches ([`Renderer::render_batch`]).
//! 3. [`video`] writes frames as a PNG sequence, GIF or MP4 (the last two behind the `video`
//!    feature), never leaving a partial file under the final name.
//! 4. [`heatmap`] accumulates positions on the CPU and becomes a scene like any other.
//!
//! ```no_run
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let mut env = halffield::hfo::Env::new(halffield::hfo::TaskConfig::preset("empty-goal").unwrap())?;
//! env.reset(Some(0))?;
//! let state = env.state().ok_or("no state after reset")?;
//! let frame = halffield::render::render_state(state, 640, 416)?; // Gymnasium's rgb_array
//! frame.save_png("frame.png")?;
//! # Ok(()) }
//! ```

pub(crate) mod font;
pub mod frame;
pub mod gpu;
pub mod heatmap;
pub mod plot;
pub mod scene;
pub mod style;
mod tess;
pub mod video;

pub use frame::{AntiAliasing, Frame, Renderer, ScenePipeline, SceneTarget, read_texture};
pub use gpu::{Gpu, RenderError};
pub use scene::{Scene, Shape, field_scene, scene, scene_with_trails};
pub use style::{Rgba, Style, View};
pub use tess::Vertex;
pub use video::{FrameSink, VideoConfig, open_sink};

use crate::sim::state::MatchState;
use std::cell::RefCell;

thread_local! {
    // One renderer per thread for the convenience API: creating a device costs tens of ms.
    static RENDERER: RefCell<Option<Renderer>> = const { RefCell::new(None) };
}

/// Runs `f` with this thread's shared renderer (created on first use).
pub fn with_renderer<T>(
    f: impl FnOnce(&mut Renderer) -> Result<T, RenderError>,
) -> Result<T, RenderError> {
    RENDERER.with(|r| {
        let mut r = r.borrow_mut();
        if r.is_none() {
            *r = Some(Renderer::new()?);
        }
        f(r.as_mut().expect("renderer was just created"))
    })
}

/// One RGBA frame of a state in the default style at `width`×`height` (Gymnasium's `rgb_array`).
pub fn render_state(state: &MatchState, width: u32, height: u32) -> Result<Frame, RenderError> {
    let sc = scene(state, &Style::sized(width, height));
    with_renderer(|r| r.render(&sc))
}
