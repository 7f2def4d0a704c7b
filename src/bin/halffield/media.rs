//! The `render` and `heatmap` subcommands (the binary's side of `halffield::render`).
#![cfg_attr(
    not(feature = "render"),
    allow(
        dead_code,
        unused_imports,
        reason = "without `render` the two commands only report the missing feature"
    )
)]

use std::path::PathBuf;

use anyhow::{Result, bail};

use crate::util::{bar, load_task};
use halffield::logs::recording::{Recording, record, run_episodes};

/// The arguments of `halffield render`.
#[derive(clap::Args)]
pub struct RenderArgs {
    /// Recording to replay (else the episodes are simulated live).
    #[arg(long)]
    pub recording: Option<PathBuf>,
    /// Task (live mode).
    #[arg(long, default_value = "empty-goal")]
    pub task: String,
    /// Policy (live mode).
    #[arg(long, default_value = "chase")]
    pub policy: String,
    /// Episodes (live mode).
    #[arg(long, default_value_t = 1)]
    pub episodes: u64,
    /// Root seed (live mode).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output: a directory (PNG sequence), FILE.gif or FILE.mp4.
    #[arg(long)]
    pub out: PathBuf,
    /// Frames per second of the video (HFO runs 10 cycles/s).
    #[arg(long, default_value_t = 10.0)]
    pub fps: f64,
    /// Frame width, px.
    #[arg(long, default_value_t = 640)]
    pub width: u32,
    /// Frame height, px.
    #[arg(long, default_value_t = 416)]
    pub height: u32,
    /// Trail length in cycles (0 = none).
    #[arg(long, default_value_t = 0)]
    pub trail: usize,
    /// Show the whole pitch instead of the HFO half.
    #[arg(long)]
    pub full_field: bool,
    /// H.264 bitrate, kbit/s.
    #[arg(long, default_value_t = 2000)]
    pub kbps: u32,
    /// Anti-aliasing: auto (MSAA on GPUs, feathering on CPU adapters), msaa, feather, none.
    #[arg(long, default_value = "auto")]
    pub aa: String,
}

/// The arguments of `halffield heatmap`.
#[derive(clap::Args)]
pub struct HeatmapArgs {
    /// Recordings to pool (else episodes are simulated live).
    #[arg(long)]
    pub recording: Vec<PathBuf>,
    /// Task (live mode).
    #[arg(long, default_value = "empty-goal")]
    pub task: String,
    /// Policy (live mode).
    #[arg(long, default_value = "chase")]
    pub policy: String,
    /// Episodes (live mode).
    #[arg(long, default_value_t = 1000)]
    pub episodes: u64,
    /// Root seed (live mode).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// What to count: agent, ball, goalie, offense or defense.
    #[arg(long, default_value = "agent")]
    pub entity: String,
    /// Bin size, m.
    #[arg(long, default_value_t = 1.0)]
    pub bin: f64,
    /// Output PNG (the CSV goes beside it with the extension `.csv`).
    #[arg(long)]
    pub out: PathBuf,
    /// Figure width, px.
    #[arg(long, default_value_t = 800)]
    pub width: u32,
    /// Figure height, px.
    #[arg(long, default_value_t = 640)]
    pub height: u32,
    /// Title (default: task, policy, entity, episodes).
    #[arg(long)]
    pub title: Option<String>,
}

fn load_or_record(
    recording: Option<&std::path::Path>,
    task: &str,
    policy: &str,
    episodes: u64,
    seed: u64,
) -> Result<Recording> {
    match recording {
        Some(p) => Ok(Recording::read_jsonl(p)?),
        None => {
            if episodes == 0 {
                bail!("--episodes must be at least 1");
            }
            let t = load_task(task)?;
            Ok(record(t, policy, episodes, seed, |_| {})?)
        }
    }
}

#[cfg(feature = "render")]
pub fn cmd_render(a: RenderArgs) -> Result<()> {
    use halffield::render::{
        AntiAliasing, Renderer, Style, VideoConfig, View, open_sink, scene_with_trails,
    };
    let aa = match a.aa.as_str() {
        "auto" => AntiAliasing::Auto,
        "msaa" => AntiAliasing::Msaa4,
        "feather" => AntiAliasing::Feather,
        "none" => AntiAliasing::None,
        other => bail!("unknown --aa `{other}`: auto, msaa, feather or none"),
    };
    if !(a.fps.is_finite() && a.fps > 0.0) {
        bail!("--fps must be positive");
    }
    let style = Style {
        width: a.width,
        height: a.height,
        view: if a.full_field {
            View::FullField
        } else {
            View::HalfField
        },
        trail_len: a.trail,
        ..Style::default()
    };
    let config = VideoConfig {
        width: a.width,
        height: a.height,
        fps: a.fps,
        bitrate: a.kbps.saturating_mul(1000),
    };
    // Open the output first: a bad path or extension fails before any simulation.
    let mut sink = open_sink(&a.out, config)?;
    let rec = load_or_record(
        a.recording.as_deref(),
        &a.task,
        &a.policy,
        a.episodes,
        a.seed,
    )?;
    let total: usize = rec.episodes.iter().map(|e| e.cycles.len()).sum();
    if total == 0 {
        bail!("the recording holds no cycles");
    }
    let mut renderer = Renderer::with_antialiasing(aa)?;
    let batch = renderer.batch_size();
    let pb = bar(total as u64, "frames");
    let mut scenes = Vec::with_capacity(batch);
    let mut flush =
        |scenes: &mut Vec<_>, sink: &mut Box<dyn halffield::render::FrameSink>| -> Result<()> {
            for f in renderer.render_batch(scenes)? {
                sink.push(&f)?;
            }
            pb.inc(scenes.len() as u64);
            scenes.clear();
            Ok(())
        };
    for (k, ep) in rec.episodes.iter().enumerate() {
        let states: Vec<_> = ep.cycles.iter().map(|c| c.state.clone()).collect();
        for i in 0..states.len() {
            let from = (i + 1).saturating_sub(style.trail_len + 1);
            let sc = scene_with_trails(&states[from..=i], &style)
                .expect("non-empty history")
                .with_caption(
                    &style,
                    1,
                    &format!("EPISODE {}  {}", k, ep.status.hfo_name().replace('_', " ")),
                );
            scenes.push(sc);
            if scenes.len() == batch {
                flush(&mut scenes, &mut sink)?;
            }
        }
    }
    flush(&mut scenes, &mut sink)?;
    pb.finish_and_clear();
    let n = sink.frames();
    let path = sink.finish()?;
    println!(
        "{n} frames ({}x{}, {} fps) written to {} on {}, {:?} anti-aliasing",
        a.width,
        a.height,
        a.fps,
        path.display(),
        renderer.gpu().describe(),
        renderer.antialiasing()
    );
    Ok(())
}

#[cfg(not(feature = "render"))]
pub fn cmd_render(_a: RenderArgs) -> Result<()> {
    bail!(
        "`halffield render` needs the `render` feature (on by default): rebuild with `--features render`"
    )
}

#[cfg(feature = "render")]
pub fn cmd_heatmap(a: HeatmapArgs) -> Result<()> {
    use halffield::render::heatmap::{Entity, Heatmap};
    use halffield::render::with_renderer;
    let ext = a
        .out
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    if ext.as_deref() != Some("png") {
        bail!(
            "heatmap output must be a .png file (the CSV goes beside it), got `{}`",
            a.out.display()
        );
    }
    let entity_for = |agent: Option<halffield::sim::PlayerId>| -> Result<Entity> {
        Ok(match a.entity.as_str() {
            "agent" => Entity::Player(
                agent.ok_or_else(|| anyhow::anyhow!("the task has no controlled agent"))?,
            ),
            "ball" => Entity::Ball,
            "goalie" => Entity::Goalie,
            "offense" => Entity::Offense,
            "defense" => Entity::Defense,
            other => bail!("unknown --entity `{other}`: agent, ball, goalie, offense or defense"),
        })
    };
    let mut h = Heatmap::new(a.bin);
    let mut episodes = 0u64;
    let what = if a.recording.is_empty() {
        if a.episodes == 0 {
            bail!("--episodes must be at least 1");
        }
        let t = load_task(&a.task)?;
        let agent = halffield::hfo::Env::new(t.clone())?
            .agent_ids()
            .first()
            .copied();
        let entity = entity_for(agent)?;
        let pb = bar(a.episodes, "episodes");
        // Live: count the state before every cycle, as a recording would.
        run_episodes(t, &a.policy, a.episodes, a.seed, true, |v| {
            for c in &v.cycles {
                h.add(&c.state_before, entity);
            }
            if v.done() {
                episodes += 1;
                pb.set_position(episodes);
            }
        })?;
        pb.finish_and_clear();
        format!("{} {}", a.task, a.policy)
    } else {
        let mut names = Vec::new();
        for p in &a.recording {
            let rec = Recording::read_jsonl(p)?;
            let agent = halffield::hfo::Env::new(rec.header.task.clone())?
                .agent_ids()
                .first()
                .copied();
            let entity = entity_for(agent)?;
            for s in rec.states() {
                h.add(s, entity);
            }
            episodes += rec.episodes.len() as u64;
            names.push(format!("{} {}", rec.header.task.name, rec.header.policy));
        }
        names.dedup();
        names.join(" + ")
    };
    if h.samples == 0 {
        bail!("no positions to count");
    }
    let title = a
        .title
        .clone()
        .unwrap_or_else(|| format!("{what}: {} POSITIONS, {episodes} EPISODES", a.entity));
    let sc = h.to_scene(&title, a.width, a.height);
    let frame = with_renderer(|r| r.render(&sc))?;
    frame.save_png(&a.out)?;
    let csv = a.out.with_extension("csv");
    h.write_csv(&csv)?;
    println!(
        "{} samples over {episodes} episodes: {} and {}",
        h.samples,
        a.out.display(),
        csv.display()
    );
    Ok(())
}

#[cfg(not(feature = "render"))]
pub fn cmd_heatmap(_a: HeatmapArgs) -> Result<()> {
    bail!(
        "`halffield heatmap` needs the `render` feature (on by default): rebuild with `--features render`"
    )
}
