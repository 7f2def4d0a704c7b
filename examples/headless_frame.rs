//! # One frame, no window
//!
//! This example resets an HFO task, steps the `chase` baseline for a few cycles, and writes what
//! the pitch looks like at that moment to `headless_frame.png` — without a display server, a
//! window or even a GPU: on a machine without one, wgpu picks Mesa's software Vulkan driver
//! (lavapipe, `apt-get install mesa-vulkan-drivers`).
//!
//! It shows the renderer's three stages, which are also the three places to hook into from a
//! training loop:
//!
//! 1. `render::scene(&state, &style)` is a pure function of the match state. It returns shapes in
//!    field metres (pitch, goal with its posts, players with body ticks and kickable rings, the
//!    ball, a cycle label) and can be inspected or tested without a GPU.
//! 2. `Renderer::render(&scene)` triangulates on the CPU, draws with 4× MSAA into an off-screen
//!    texture and reads the pixels back as a `Frame { width, height, rgba }` — the same array
//!    Gymnasium's `render_mode="rgb_array"` returns.
//! 3. The frame is saved as PNG; `render::open_sink` would instead stream frames into a PNG
//!    sequence, a GIF or an MP4.
//!
//! Run it with `cargo run --release --example headless_frame`.

use halffield::agents::{self, PolicyInput};
use halffield::hfo::{Env, TaskConfig};
use halffield::render::{Renderer, Style, scene};
use halffield::seed::{Seed, Stream};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut env = Env::new(TaskConfig::preset("empty-goal").ok_or("no such preset")?)?;
    let mut policy = agents::builtin("chase").ok_or("no such policy")?;
    let mut rng = Seed(7).stream(Stream::Policy, 0);
    let mut obs = env.reset(Some(7))?.0.to_vec();
    for _ in 0..25 {
        let action = policy.act(&PolicyInput::for_agent(&env, 0, &obs)?, &mut rng);
        let step = env.step(&[action])?;
        obs.copy_from_slice(step.obs);
        if step.terminated || step.truncated {
            break;
        }
    }
    let state = env.state().ok_or("env not reset")?;

    let style = Style {
        trail_len: 0,
        ..Style::sized(640, 416)
    };
    let sc = scene(state, &style);
    let mut renderer = Renderer::new()?; // a clear error names the package to install if no adapter
    let frame = renderer.render(&sc)?;
    frame.save_png("headless_frame.png")?;
    println!(
        "cycle {} rendered on {} -> headless_frame.png ({}x{})",
        state.time,
        renderer.gpu().describe(),
        frame.width,
        frame.height
    );
    Ok(())
}
