//! Renderer throughput on this machine's adapter (lavapipe here): frames/s of 640×416 frames
//! rendered and read back, end to end into a PNG sequence and into an MP4, and the time to build
//! a 1,000-episode heatmap. Run with `cargo bench --bench render` (add `--features video` for MP4;
//! `HALFFIELD_BENCH_FRAMES` and `HALFFIELD_BENCH_EPISODES` change the sizes, `HALFFIELD_AA=msaa`
//! forces 4× MSAA instead of the CPU adapter's default feathering).
//!
//! A plain timing harness rather than criterion: each figure is one long run (hundreds of frames,
//! a thousand episodes), which is what an export costs; criterion's repeated sampling would take
//! minutes for the same numbers.

use std::time::Instant;

use halffield::hfo::TaskConfig;
use halffield::logs::recording::{record, run_episodes};
use halffield::render::heatmap::{Entity, Heatmap};
use halffield::render::{AntiAliasing, Renderer, Style, VideoConfig, open_sink, scene};

fn env_usize(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn main() {
    let n_frames = env_usize("HALFFIELD_BENCH_FRAMES", 960);
    let n_eps = env_usize("HALFFIELD_BENCH_EPISODES", 1000) as u64;
    // HALFFIELD_AA = auto (default) | msaa | feather | none.
    let aa = match std::env::var("HALFFIELD_AA").as_deref() {
        Ok("msaa") => AntiAliasing::Msaa4,
        Ok("feather") => AntiAliasing::Feather,
        Ok("none") => AntiAliasing::None,
        _ => AntiAliasing::Auto,
    };
    let mut r = match Renderer::with_antialiasing(aa) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("no adapter: {e}");
            return;
        }
    };
    println!(
        "adapter: {}, anti-aliasing {:?}",
        r.gpu().describe(),
        r.antialiasing()
    );
    let style = Style::default();
    // Real states: episodes of `chase` on empty-goal, cycled to the wanted length.
    let rec = record(
        TaskConfig::preset("empty-goal").unwrap(),
        "chase",
        20,
        0,
        |_| {},
    )
    .unwrap();
    let states: Vec<_> = rec.states().cloned().collect();
    let scenes: Vec<_> = (0..n_frames)
        .map(|i| scene(&states[i % states.len()], &style))
        .collect();
    // Warm-up (pipeline compile, buffer growth).
    r.render_batch(&scenes[..r.batch_size().min(scenes.len())])
        .unwrap();

    let t = Instant::now();
    let mut nv = 0usize;
    for sc in &scenes {
        nv += sc
            .tessellate(r.antialiasing() == halffield::render::AntiAliasing::Feather)
            .len();
    }
    let s = t.elapsed().as_secs_f64();
    println!(
        "CPU triangulation alone: {:.0} scenes/s ({} vertices per frame)",
        n_frames as f64 / s,
        nv / n_frames.max(1)
    );

    let t = Instant::now();
    let mut bytes = 0usize;
    for chunk in scenes.chunks(r.batch_size()) {
        for f in r.render_batch(chunk).unwrap() {
            bytes += f.rgba.len();
        }
    }
    let s = t.elapsed().as_secs_f64();
    println!(
        "render + readback, 640x416, batched {}: {n_frames} frames in {s:.2} s = {:.0} frames/s ({} MB read back)",
        r.batch_size(),
        n_frames as f64 / s,
        bytes / 1_000_000
    );

    // Fixed cost: clear + resolve + copy + map with nothing drawn.
    let empty: Vec<_> = scenes
        .iter()
        .map(|sc| halffield::render::Scene {
            shapes: Vec::new(),
            ..sc.clone()
        })
        .collect();
    let t = Instant::now();
    for chunk in empty.chunks(r.batch_size()) {
        r.render_batch(chunk).unwrap();
    }
    println!(
        "empty scenes (clear, resolve, copy, read back only): {:.0} frames/s",
        n_frames as f64 / t.elapsed().as_secs_f64()
    );

    let t = Instant::now();
    for sc in scenes.iter().take(n_frames / 4) {
        r.render(sc).unwrap();
    }
    let s = t.elapsed().as_secs_f64();
    println!(
        "render + readback, one frame per submission: {:.0} frames/s",
        (n_frames / 4) as f64 / s
    );

    let dir = tempfile::tempdir().unwrap();
    for (what, out) in [
        ("PNG sequence", dir.path().join("frames")),
        ("MP4 (H.264, 2 Mbit/s)", dir.path().join("ep.mp4")),
    ] {
        let t = Instant::now();
        let mut sink = match open_sink(&out, VideoConfig::default()) {
            Ok(s) => s,
            Err(e) => {
                println!("{what}: skipped ({e})");
                continue;
            }
        };
        for chunk in scenes.chunks(r.batch_size()) {
            for f in r.render_batch(chunk).unwrap() {
                sink.push(&f).unwrap();
            }
        }
        sink.finish().unwrap();
        let s = t.elapsed().as_secs_f64();
        println!(
            "end to end into {what}: {:.0} frames/s",
            n_frames as f64 / s
        );
    }

    let t = Instant::now();
    let mut h = Heatmap::new(1.0);
    run_episodes(
        TaskConfig::preset("empty-goal").unwrap(),
        "chase",
        n_eps,
        0,
        true,
        |v| {
            for c in &v.cycles {
                h.add(
                    &c.state_before,
                    Entity::Player(c.state_before.players[0].id),
                );
            }
        },
    )
    .unwrap();
    let sim = t.elapsed().as_secs_f64();
    let sc = h.to_scene("BENCH", 800, 640);
    let f = r.render(&sc).unwrap();
    f.save_png(dir.path().join("h.png")).unwrap();
    h.write_csv(&dir.path().join("h.csv")).unwrap();
    let total = t.elapsed().as_secs_f64();
    println!(
        "heatmap, {n_eps} episodes of chase on empty-goal ({} samples): {total:.2} s total ({sim:.2} s simulating, {:.3} s figure + PNG + CSV)",
        h.samples,
        total - sim
    );
}
