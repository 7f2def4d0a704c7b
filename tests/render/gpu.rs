//! GPU tests of the renderer: pixel properties, a golden image, GIF/MP4 output, heatmaps, bad input.
//!
//! They run on any Vulkan adapter, including Mesa's lavapipe (`mesa-vulkan-drivers`), which
//! `.ci/run` installs. On a machine with no adapter at all they skip loudly — except under CI
//! (`CI` set), where a missing adapter fails the test, so CI can never pass by skipping.
#![cfg(feature = "render")]

use std::path::Path;

use crate::common::{cli, known_state, run_cli};
use halffield::hfo::TaskConfig;
use halffield::logs::recording::{Recording, RecordingError, record, run_episodes};
use halffield::render::heatmap::{Entity, Heatmap};
use halffield::render::{
    AntiAliasing, Frame, RenderError, Renderer, Style, VideoConfig, open_sink, scene,
};
use halffield::sim::state::Vec2;

fn renderer() -> Option<Renderer> {
    renderer_with(AntiAliasing::Auto)
}

fn renderer_with(aa: AntiAliasing) -> Option<Renderer> {
    match Renderer::with_antialiasing(aa) {
        Ok(r) => Some(r),
        Err(e @ RenderError::NoAdapter(_)) => {
            if std::env::var_os("CI").is_some() {
                panic!("CI must run the GPU tests (install mesa-vulkan-drivers): {e}");
            }
            eprintln!("SKIPPING GPU TEST: {e}");
            None
        }
        Err(e) => panic!("{e}"),
    }
}

fn tmpdir() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

/// A video sink writing `out` at `width × height`, the default settings otherwise.
#[cfg(feature = "video")]
fn sized_sink(out: &Path, width: u32, height: u32) -> Box<dyn halffield::render::FrameSink> {
    let cfg = VideoConfig {
        width,
        height,
        ..VideoConfig::default()
    };
    open_sink(out, cfg).unwrap()
}

fn px_at(frame: &Frame, sc: &halffield::render::Scene, p: Vec2) -> [u8; 4] {
    let q = sc.to_px(p);
    frame.pixel(q[0].floor() as u32, q[1].floor() as u32)
}

fn check_colours(aa: AntiAliasing) {
    let Some(mut r) = renderer_with(aa) else {
        return;
    };
    let style = Style::default();
    let s = known_state();
    let sc = scene(&s, &style);
    let f = r.render(&sc).unwrap();
    assert_eq!((f.width, f.height, f.rgba.len()), (640, 416, 640 * 416 * 4));
    assert_eq!(px_at(&f, &sc, s.ball.pos), style.ball.0, "ball centre");
    assert_eq!(
        f.pixel(0, 415),
        style.grass.0,
        "background (grass) in a corner"
    );
    for post in [Vec2::new(52.44, -7.07), Vec2::new(52.44, 7.07)] {
        assert_eq!(px_at(&f, &sc, post), style.posts.0, "goal post at {post:?}");
    }
    // Player centres are covered by the body tick (pointing along +x here); behind it is fill.
    assert_eq!(px_at(&f, &sc, Vec2::new(19.6, -5.0)), style.offense.0);
    // The goalie's centre is covered by its body tick; one body radius/2 behind it is fill.
    assert_eq!(px_at(&f, &sc, Vec2::new(50.0, 0.5)), style.goalie.0);
    assert_eq!(
        px_at(&f, &sc, Vec2::new(53.5, 0.0)),
        style.goal.0,
        "goal mouth"
    );
    // Anti-aliasing: the ball's edge has intermediate shades, not only ball/outline/grass.
    let q = sc.to_px(s.ball.pos);
    let r_px = (style.ball_radius * sc.scale) as u32 + 2;
    let mut shades = std::collections::BTreeSet::new();
    for y in q[1] as u32 - r_px..=q[1] as u32 + r_px {
        for x in q[0] as u32 - r_px..=q[0] as u32 + r_px {
            shades.insert(f.pixel(x, y));
        }
    }
    assert!(shades.len() > 4, "{aa:?} should blend edges: {shades:?}");
    eprintln!("adapter: {}, samples {}", r.gpu().describe(), r.samples());
}

#[test]
fn ball_posts_players_and_background_have_their_colours_msaa() {
    check_colours(AntiAliasing::Msaa4);
}

#[test]
fn ball_posts_players_and_background_have_their_colours_feathered() {
    check_colours(AntiAliasing::Feather);
}

#[test]
fn msaa_and_feathering_agree_away_from_edges() {
    let (Some(mut a), Some(mut b)) = (
        renderer_with(AntiAliasing::Msaa4),
        renderer_with(AntiAliasing::Feather),
    ) else {
        return;
    };
    assert_eq!(a.samples(), 4);
    let sc = scene(&known_state(), &Style::default());
    let (fa, fb) = (a.render(&sc).unwrap(), b.render(&sc).unwrap());
    let same = fa
        .rgba
        .chunks(4)
        .zip(fb.rgba.chunks(4))
        .filter(|(x, y)| x == y)
        .count();
    assert!(
        same as f64 > 0.97 * (640.0 * 416.0),
        "{same} identical pixels"
    );
}

#[test]
fn batched_frames_equal_single_frames_and_odd_widths_unpad() {
    let Some(mut r) = renderer() else { return };
    // 333 px → 1332 bytes per row, padded to 1536: the unpadding must drop the tail.
    let style = Style::sized(333, 217);
    let mut scenes = Vec::new();
    let mut s = known_state();
    for t in 0..20 {
        s.time = t;
        s.ball.pos.x = 10.0 + t as f64;
        scenes.push(scene(&s, &style));
    }
    let batch = r.render_batch(&scenes).unwrap();
    assert_eq!(batch.len(), 20);
    for k in [0, 7, 19] {
        let one = r.render(&scenes[k]).unwrap();
        assert_eq!(one, batch[k], "frame {k}");
    }
    assert_ne!(batch[0], batch[1]);
    assert_eq!(
        batch[19].pixel(332, 216),
        style.grass.0,
        "last column and row unpadded"
    );
}

/// Golden image: bless with `HALFFIELD_BLESS=1 cargo test --release --test render_gpu golden`.
/// Tolerance: mean absolute channel difference ≤ 1.0 and ≤ 0.5 % of pixels off by more than 48 in
/// any channel (set on lavapipe, llvmpipe LLVM 15, feathered AA; see tests/golden/README.md).
/// The golden is drawn with `AntiAliasing::Feather`, which is deterministic CPU geometry, so a
/// hardware GPU must match it too.
#[test]
fn golden_known_state_320x208() {
    let Some(mut r) = renderer_with(AntiAliasing::Feather) else {
        return;
    };
    let sc = scene(&known_state(), &Style::sized(320, 208));
    let f = r.render(&sc).unwrap();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/known_state_320x208.png");
    if std::env::var_os("HALFFIELD_BLESS").is_some() {
        f.save_png(&path).unwrap();
        eprintln!("blessed {} on {}", path.display(), r.gpu().describe());
        return;
    }
    let img = image::open(&path)
        .unwrap_or_else(|e| {
            panic!(
                "missing golden {} ({e}); bless with HALFFIELD_BLESS=1",
                path.display()
            )
        })
        .to_rgba8();
    assert_eq!((img.width(), img.height()), (320, 208));
    let want = img.as_raw();
    let mut sum = 0u64;
    let mut bad = 0usize;
    for (a, b) in f.rgba.chunks(4).zip(want.chunks(4)) {
        let d = a.iter().zip(b).map(|(x, y)| x.abs_diff(*y) as u64);
        let m = d.clone().max().unwrap_or(0);
        sum += d.sum::<u64>();
        if m > 48 {
            bad += 1;
        }
    }
    let mean = sum as f64 / f.rgba.len() as f64;
    let bad_frac = bad as f64 / (320.0 * 208.0);
    if mean > 1.0 || bad_frac > 0.005 {
        let actual = path.with_file_name("known_state_320x208-actual.png");
        f.save_png(&actual).unwrap();
        panic!(
            "golden differs: mean {mean:.3}, {:.3}% pixels off; wrote {}",
            bad_frac * 100.0,
            actual.display()
        );
    }
}

#[cfg(feature = "video")]
fn episode_scenes(n: usize, style: &Style) -> Vec<halffield::render::Scene> {
    let rec = record(
        TaskConfig::preset("empty-goal").unwrap(),
        "chase",
        1,
        3,
        |_| {},
    )
    .unwrap();
    rec.states().take(n).map(|s| scene(s, style)).collect()
}

#[cfg(feature = "video")]
#[test]
fn gif_has_the_right_frame_count() {
    let Some(mut r) = renderer() else { return };
    let style = Style::sized(160, 104);
    let scenes = episode_scenes(12, &style);
    assert_eq!(scenes.len(), 12);
    let dir = tmpdir();
    let out = dir.path().join("ep.gif");
    let mut sink = sized_sink(&out, 160, 104);
    for f in r.render_batch(&scenes).unwrap() {
        sink.push(&f).unwrap();
    }
    assert!(!out.exists(), "nothing under the final name before finish");
    sink.finish().unwrap();
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts.read_info(std::fs::File::open(&out).unwrap()).unwrap();
    assert_eq!((dec.width(), dec.height()), (160, 104));
    let mut n = 0;
    while let Some(fr) = dec.read_next_frame().unwrap() {
        assert_eq!(fr.delay, 10, "10 fps = 10 centiseconds");
        n += 1;
    }
    assert_eq!(n, 12);
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "no partial file left"
    );
}

#[cfg(feature = "video")]
#[test]
fn mp4_decodes_to_the_right_frame_count_and_size() {
    let Some(mut r) = renderer() else { return };
    let style = Style::sized(320, 208);
    let scenes = episode_scenes(15, &style);
    let dir = tmpdir();
    let out = dir.path().join("ep.mp4");
    let mut sink = sized_sink(&out, 320, 208);
    let frames = r.render_batch(&scenes).unwrap();
    for f in &frames {
        sink.push(f).unwrap();
    }
    sink.finish().unwrap();
    let size = std::fs::metadata(&out).unwrap().len();
    let mut rd = mp4::Mp4Reader::read_header(
        std::io::BufReader::new(std::fs::File::open(&out).unwrap()),
        size,
    )
    .unwrap();
    let track_id = *rd.tracks().keys().next().unwrap();
    let (w, h, count) = {
        let t = &rd.tracks()[&track_id];
        (t.width(), t.height(), t.sample_count())
    };
    assert_eq!((w, h, count), (320, 208, 15));
    // Decode every sample with openh264 (length-prefixed NALs → Annex B).
    let mut dec = openh264::decoder::Decoder::new().unwrap();
    let mut decoded = 0;
    let mut last = Vec::new();
    for i in 1..=count {
        let s = rd.read_sample(track_id, i).unwrap().unwrap();
        let mut annexb = Vec::new();
        if i == 1 {
            let t = &rd.tracks()[&track_id];
            for ps in [
                t.sequence_parameter_set().unwrap(),
                t.picture_parameter_set().unwrap(),
            ] {
                annexb.extend_from_slice(&[0, 0, 0, 1]);
                annexb.extend_from_slice(ps);
            }
        }
        let mut b = &s.bytes[..];
        while b.len() >= 4 {
            let n = u32::from_be_bytes([b[0], b[1], b[2], b[3]]) as usize;
            annexb.extend_from_slice(&[0, 0, 0, 1]);
            annexb.extend_from_slice(&b[4..4 + n]);
            b = &b[4 + n..];
        }
        if let Some(yuv) = dec.decode(&annexb).unwrap() {
            use openh264::formats::YUVSource;
            assert_eq!(yuv.dimensions(), (320, 208));
            last = vec![0u8; 320 * 208 * 3];
            yuv.write_rgb8(&mut last);
            decoded += 1;
        }
    }
    decoded += dec.flush_remaining().unwrap().len();
    assert_eq!(decoded, 15);
    // The last decoded frame is close to the last rendered one (lossy, so on average).
    let src = &frames[14].rgba;
    let mut err = 0u64;
    for (i, px) in last.chunks(3).enumerate() {
        for c in 0..3 {
            err += px[c].abs_diff(src[i * 4 + c]) as u64;
        }
    }
    let mean = err as f64 / (320.0 * 208.0 * 3.0);
    eprintln!("mean absolute error of the decoded frame: {mean:.2}");
    assert!(mean < 6.0, "decoded frame too far from the source: {mean}");
    // The decoded grass is close to the rendered grass (lossy, so within a tolerance).
    let g = style.grass.0;
    let p = &last[(200 * 320 + 5) * 3..(200 * 320 + 5) * 3 + 3];
    for c in 0..3 {
        assert!(p[c].abs_diff(g[c]) < 24, "grass {p:?} vs {g:?}");
    }
}

#[test]
fn go_to_ball_agent_mass_sits_near_the_ball_start() {
    let Some(mut r) = renderer() else { return };
    let task = TaskConfig::preset("empty-goal").unwrap();
    let mut per_episode: Vec<(Heatmap, Option<Vec2>)> = Vec::new();
    let mut h = Heatmap::new(1.0);
    let mut all = Heatmap::new(1.0);
    let mut start: Option<Vec2> = None;
    let agents = run_episodes(task, "chase", 8, 11, true, |v| {
        for c in &v.cycles {
            let me = c.state_before.players[0].id;
            if start.is_none() {
                start = Some(c.state_before.ball.pos);
            }
            h.add(&c.state_before, Entity::Player(me));
            all.add(&c.state_before, Entity::Player(me));
        }
        if v.done() {
            per_episode.push((std::mem::replace(&mut h, Heatmap::new(1.0)), start.take()));
        }
    })
    .unwrap();
    assert_eq!(agents.len(), 1);
    assert_eq!(per_episode.len(), 8);
    // Uniform mass in a 3 m disc would be π·9 / (52.5·68) ≈ 0.8 %.
    let mut near = 0.0;
    for (hm, s) in &per_episode {
        near += hm.mass_near(s.unwrap(), 3.0);
    }
    near /= per_episode.len() as f64;
    assert!(
        near > 0.08,
        "mean agent mass within 3 m of the ball start: {near}"
    );
    let total: f64 = all.distribution().iter().sum();
    assert!((total - 1.0).abs() < 1e-9);
    // The figure renders: white margins, viridis inside, the goal on the right.
    let sc = all.to_scene("EMPTY-GOAL CHASE AGENT", 800, 640);
    let f = r.render(&sc).unwrap();
    assert_eq!(f.pixel(2, 2), [255, 255, 255, 255]);
    let dir = tmpdir();
    let png = dir.path().join("h.png");
    f.save_png(&png).unwrap();
    all.write_csv(&png.with_extension("csv")).unwrap();
    let csv = std::fs::read_to_string(png.with_extension("csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + all.nx * all.ny);
}

#[test]
fn bad_outputs_give_clear_errors_and_leave_nothing_behind() {
    let dir = tmpdir();
    let cfg = VideoConfig::default();
    let e = open_sink(&dir.path().join("x.avi"), cfg).err().unwrap();
    assert!(matches!(e, RenderError::UnknownExtension { .. }));
    assert!(
        e.to_string().contains(".avi") && e.to_string().contains(".mp4"),
        "{e}"
    );
    let e = open_sink(Path::new("/proc/no/such/dir/out.gif"), cfg)
        .err()
        .unwrap();
    let msg = e.to_string();
    assert!(
        msg.contains("/proc/no/such/dir/out.gif") || msg.contains("video"),
        "{msg}"
    );
    // A frame of the wrong size fails, and dropping the sink removes the partial output.
    let out = dir.path().join("seq");
    let mut sink = open_sink(&out, cfg).unwrap();
    let wrong = Frame {
        width: 2,
        height: 2,
        rgba: vec![0; 16],
    };
    assert!(matches!(
        sink.push(&wrong),
        Err(RenderError::FrameSize { .. })
    ));
    drop(sink);
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "nothing left behind"
    );
}

#[test]
fn recordings_reproduce_and_bad_recordings_are_rejected() {
    let task = TaskConfig::preset("empty-goal").unwrap();
    assert!(matches!(
        record(task.clone(), "chase", 0, 0, |_| {}),
        Err(RecordingError::NoEpisodes)
    ));
    assert!(matches!(
        record(task.clone(), "no-such-policy", 1, 0, |_| {}),
        Err(RecordingError::Policy(_))
    ));
    let rec = record(task, "chase", 2, 5, |_| {}).unwrap();
    assert_eq!(rec.episodes.len(), 2);
    let dir = tmpdir();
    let p = dir.path().join("r.jsonl");
    rec.write_jsonl(&p).unwrap();
    let back = Recording::read_jsonl(&p).unwrap();
    assert_eq!(back, rec, "JSON lines round-trip exactly");
    back.verify().unwrap();
    // Truncated file.
    let text = std::fs::read_to_string(&p).unwrap();
    let cut: String = text.lines().take(5).collect::<Vec<_>>().join("\n");
    let q = dir.path().join("cut.jsonl");
    std::fs::write(&q, cut).unwrap();
    let e = Recording::read_jsonl(&q).unwrap_err();
    assert!(e.to_string().contains("truncated"), "{e}");
    // Garbage line.
    let mut lines: Vec<&str> = text.lines().collect();
    lines[3] = "{\"kind\":\"cycle\",\"episode\":0,\"state\":42}";
    std::fs::write(&q, lines.join("\n")).unwrap();
    let e = Recording::read_jsonl(&q).unwrap_err();
    assert!(matches!(e, RecordingError::Corrupt { line: 4, .. }), "{e}");
    std::fs::write(&q, "not json\n").unwrap();
    assert!(matches!(
        Recording::read_jsonl(&q).unwrap_err(),
        RecordingError::Corrupt { line: 1, .. }
    ));
    // .rcg export: ULG5, three header lines, one show per cycle with increasing times.
    let rcg = rec.to_rcg(halffield::logs::rcg::DEFAULT_RCG_HEADER);
    let mut l = rcg.lines();
    assert_eq!(l.next(), Some("ULG5"));
    assert!(l.next().unwrap().starts_with("(server_param "));
    let shows: Vec<&str> = rcg.lines().filter(|l| l.starts_with("(show ")).collect();
    assert!(shows.len() > 10);
    assert!(shows[0].contains("((b) ") && shows[0].contains("((l "));
}

/// Whether a run of the binary succeeded, and what it printed (stdout, then stderr).
fn said(o: &std::process::Output) -> (bool, String) {
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr),
    )
}

/// `halffield CMD --recording REC --out OUT EXTRA…`, as [`said`].
fn on_recording(cmd: &str, rec: &Path, out: &Path, extra: &[&str]) -> (bool, String) {
    let mut c = cli();
    c.args([cmd, "--recording"]).arg(rec).arg("--out").arg(out);
    said(&c.args(extra).output().unwrap())
}

#[test]
fn cli_record_render_export_heatmap() {
    if renderer().is_none() {
        return;
    }
    let dir = tmpdir();
    let d = dir.path();
    let rec = d.join("r.jsonl");
    let (ok, out) = said(&run_cli([
        "record",
        "--task",
        "empty-goal",
        "--policy",
        "chase",
        "--episodes",
        "2",
        "--seed",
        "1",
        "--out",
        rec.to_str().unwrap(),
    ]));
    assert!(ok, "{out}");
    let frames = d.join("frames");
    let (ok, out) = on_recording(
        "render",
        &rec,
        &frames,
        &["--width", "128", "--height", "96"],
    );
    assert!(ok, "{out}");
    let n = std::fs::read_dir(&frames).unwrap().count();
    let cycles: usize = Recording::read_jsonl(&rec)
        .unwrap()
        .episodes
        .iter()
        .map(|e| e.cycles.len())
        .sum();
    assert_eq!(n, cycles);
    let (ok, out) = on_recording("render", &rec, &d.join("x.webm"), &[]);
    assert!(!ok && out.contains("unknown output extension"), "{out}");
    let (ok, out) = said(&run_cli([
        "render",
        "--episodes",
        "0",
        "--out",
        d.join("y").to_str().unwrap(),
    ]));
    assert!(!ok && out.contains("at least 1"), "{out}");
    let rcg = d.join("game.rcg");
    let (ok, out) = on_recording("export", &rec, &rcg, &[]);
    assert!(
        ok && std::fs::read_to_string(&rcg).unwrap().starts_with("ULG5\n"),
        "{out}"
    );
    let png = d.join("heat.png");
    let heat = ["--entity", "ball", "--width", "400", "--height", "320"];
    let (ok, out) = on_recording("heatmap", &rec, &png, &heat);
    assert!(
        ok && png.exists() && png.with_extension("csv").exists(),
        "{out}"
    );
    std::fs::write(d.join("bad.jsonl"), "{\"garbage\": 1}\n").unwrap();
    let (ok, out) = on_recording("export", &d.join("bad.jsonl"), &d.join("b.rcg"), &[]);
    assert!(!ok && out.contains("corrupt recording"), "{out}");
    assert!(!d.join("b.rcg").exists());
}

#[test]
fn render_state_is_the_rgb_array_one_liner() {
    if renderer().is_none() {
        return;
    }
    let f = halffield::render::render_state(&known_state(), 128, 84).unwrap();
    assert_eq!((f.width, f.height, f.rgba.len()), (128, 84, 128 * 84 * 4));
    assert_eq!(f.pixel(0, 83), Style::default().grass.0);
    let e = halffield::render::render_state(&known_state(), 0, 84).unwrap_err();
    assert!(matches!(e, RenderError::Size { .. }), "{e}");
}
