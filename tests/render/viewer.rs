//! The viewer in a real window: `halffield view --screenshot` under Xvfb on the software Vulkan
//! driver (lavapipe), checked pixel by pixel; and its clear errors without a display or file.
//!
//! Needs `Xvfb` (Debian: `apt-get install xvfb`). Without it the window test fails when `CI` is
//! set and is skipped with a message otherwise.
#![cfg(feature = "viewer")]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use halffield::render::Style;

const BIN: &str = env!("CARGO_BIN_EXE_halffield");

/// An Xvfb server on a free display number, killed on drop.
struct Xvfb {
    child: Child,
    display: String,
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn xvfb_available() -> bool {
    Command::new("Xvfb")
        .arg("-help")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok()
}

/// Starts Xvfb on the first display number without a lock file, waiting for its socket.
fn start_xvfb() -> Xvfb {
    for n in 90..140 {
        if Path::new(&format!("/tmp/.X{n}-lock")).exists()
            || Path::new(&format!("/tmp/.X11-unix/X{n}")).exists()
        {
            continue;
        }
        let child = Command::new("Xvfb")
            .args([
                format!(":{n}").as_str(),
                "-screen",
                "0",
                "1280x800x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("Xvfb starts");
        let mut x = Xvfb {
            child,
            display: format!(":{n}"),
        };
        let socket = PathBuf::from(format!("/tmp/.X11-unix/X{n}"));
        let t0 = Instant::now();
        while t0.elapsed() < Duration::from_secs(10) {
            if socket.exists() {
                return x;
            }
            if let Ok(Some(_)) = x.child.try_wait() {
                break; // lost a race for this display: try the next
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        let _ = x.child.kill();
    }
    panic!("could not start Xvfb on any display :90–:139");
}

fn viewer(display: Option<&str>) -> Command {
    let mut c = Command::new(BIN);
    c.env_remove("WAYLAND_DISPLAY").env_remove("DISPLAY");
    if let Some(d) = display {
        c.env("DISPLAY", d);
    }
    c
}

/// Whether a `side`×`side` block of exactly `rgb` (±3) exists.
fn has_block(img: &image::RgbaImage, rgb: [u8; 3], side: u32) -> bool {
    let near = |x: u32, y: u32| {
        let p = img.get_pixel(x, y).0;
        (0..3).all(|i| p[i].abs_diff(rgb[i]) <= 3)
    };
    let (w, h) = img.dimensions();
    (0..h.saturating_sub(side)).any(|y| {
        (0..w.saturating_sub(side))
            .any(|x| (0..side).all(|dy| (0..side).all(|dx| near(x + dx, y + dy))))
    })
}

#[test]
fn screenshot_in_a_real_window_under_xvfb() {
    if !xvfb_available() {
        if std::env::var_os("CI").is_some() {
            panic!("Xvfb is missing (apt-get install xvfb): the viewer test must run in CI");
        }
        eprintln!("skipping: Xvfb is not installed (apt-get install xvfb)");
        return;
    }
    let x = start_xvfb();
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("viewer.png");
    let out = viewer(Some(&x.display))
        .args(["view", "--task", "empty-goal", "--policy", "chase"])
        .args(["--size", "1280x800", "--exit-after-frames", "30", "--stats"])
        .arg("--screenshot")
        .arg(&png)
        .output()
        .expect("viewer runs");
    assert!(
        out.status.success(),
        "viewer failed: {}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("30 frames"), "{stdout}");
    let img = image::open(&png).expect("a PNG").to_rgba8();
    assert_eq!(img.dimensions(), (1280, 800), "the window's size");
    // The most common colour is the grass.
    let mut counts = std::collections::HashMap::new();
    for p in img.pixels() {
        *counts.entry([p.0[0], p.0[1], p.0[2]]).or_insert(0u32) += 1;
    }
    let (top, n) = counts.iter().max_by_key(|(_, n)| **n).unwrap();
    let style = Style::default();
    let grass = style.grass.0;
    assert_eq!(
        *top,
        [grass[0], grass[1], grass[2]],
        "dominant colour ({n} px)"
    );
    // The ball: a solid disc of its colour (lines are too thin and the penalty spot too small to
    // hold a 7×7 block).
    let ball = style.ball.0;
    assert!(
        has_block(&img, [ball[0], ball[1], ball[2]], 7),
        "no ball-coloured disc in the screenshot"
    );
    // The player (offense yellow) is drawn too.
    let off = style.offense.0;
    assert!(
        has_block(&img, [off[0], off[1], off[2]], 5),
        "no offense player"
    );
}

#[test]
fn no_display_is_a_clear_error() {
    let out = viewer(None)
        .args(["view", "--task", "empty-goal", "--policy", "chase"])
        .output()
        .expect("viewer runs");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no display"), "{err}");
    assert!(err.contains("xvfb-run"), "{err}");
}

#[test]
fn a_missing_recording_is_a_clear_error() {
    let out = viewer(Some(":99"))
        .args(["view", "--recording", "/nonexistent/rec.jsonl"])
        .output()
        .expect("viewer runs");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("/nonexistent/rec.jsonl") && err.contains("does not exist"),
        "{err}"
    );
}
