//! Where all-scripted NvM episodes end, and how: a diagnostic of the scripted players.
//!
//! What it shows, and why: the NvM goal / captured / out-of-bounds rates are aggregates; to see
//! which decision of the scripted offense or defense a gap comes from, this plays `--episodes`
//! all-scripted episodes of a task with cycle recording on and breaks the endings down:
//! - captured: by the goalie (the referee's immediate capture) or a field defender, and the last
//!   offense kick before it (kind by speed and direction: shot at the goal mouth, pass toward a
//!   teammate, dribble kick ≤ 1.2 m/cycle, other), with how many cycles before;
//! - out of bounds: over the goal line wide, over a side line, or back over the half line;
//! - the offense's kicks per episode by kind.
//!
//! ```sh
//! cargo run --release --example npc_breakdown -- 2v2 1000          # task, episodes
//! cargo run --release --example npc_breakdown -- 2v2 1000 full     # with fullstate on
//! ```

use std::collections::BTreeMap;

use halffield::agents::{self, Controls, rollout};
use halffield::hfo::{Env, Status, TaskConfig};
use halffield::sim::Command;
use halffield::sim::state::{MatchState, Side};

#[derive(Clone, Copy)]
struct Kick {
    cycle: u64,
    kicker: usize,
    kind: &'static str,
}

fn kick_kind(before: &MatchState, after: &MatchState, kicker: usize) -> &'static str {
    let v = after.ball.vel;
    let speed = (v.x * v.x + v.y * v.y).sqrt();
    let b = after.ball.pos;
    if v.x > 0.5 {
        let t = (52.5 - b.x) / v.x;
        let y = b.y + v.y * t;
        if y.abs() < 9.0 && speed > 1.8 {
            return "shot";
        }
    }
    if speed <= 1.2 {
        return "dribble";
    }
    let side = before.players[kicker].id.side;
    let dir = v.y.atan2(v.x);
    for (j, p) in before.players.iter().enumerate() {
        if j != kicker && p.id.side == side {
            let d = p.pos - b;
            let a = d.y.atan2(d.x);
            let diff = (a - dir + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
                - std::f64::consts::PI;
            if diff.abs() < 0.5 {
                return "pass";
            }
        }
    }
    "other"
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let task = args.get(1).map_or("2v2", String::as_str);
    let episodes: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1000);
    let mut t = TaskConfig::preset(task).expect("task");
    if args.get(3).map(String::as_str) == Some("full") {
        t.fullstate = true;
    }
    let mut env = Env::new(t).expect("env");
    let mut policy = agents::builtin("handcoded").expect("policy");
    let mut counts: BTreeMap<String, u64> = BTreeMap::new();
    let mut last: Option<Kick> = None;
    // The defense's last tackle or kick (cycle, kind): which endings follow a defense touch.
    let mut last_def: Option<(u64, &'static str)> = None;
    // The offense's last shot of the episode: its distance to the goal centre and the goalie's
    // distance from the ball at the kick, m.
    let mut last_shot: Option<(f64, Option<f64>)> = None;
    let mut prev: Option<MatchState> = None;
    let verbose: u64 = std::env::var("VERBOSE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let mut shown = 0u64;
    let mut hist: Vec<(MatchState, Vec<Command>)> = Vec::new();
    let mut bump = |k: String| *counts.entry(k).or_insert(0) += 1;
    rollout(
        &mut env,
        policy.as_mut(),
        Controls::FirstAgent,
        episodes,
        0,
        true,
        |v| {
            for c in &v.cycles {
                if c.hidden {
                    continue;
                }
                hist.push((c.state_before.clone(), c.commands.clone()));
                for (i, cmd) in c.commands.iter().enumerate() {
                    if matches!(cmd, Command::Tackle { .. }) {
                        let side = c.state_before.players[i].id.side;
                        bump(format!("tackle by {side:?}"));
                        if side == Side::Right {
                            last_def = Some((c.state_before.time, "tackle"));
                        }
                    }
                    if matches!(cmd, Command::Kick { .. })
                        && c.state_before.players[i].id.side == Side::Right
                    {
                        last_def = Some((c.state_before.time, "kick"));
                    }
                    if matches!(cmd, Command::Kick { .. })
                        && c.state_before.players[i].id.side == Side::Right
                        && !c.state_before.players[i].goalie
                    {
                        bump("kick by defender".to_string());
                    }
                    if matches!(cmd, Command::Kick { .. })
                        && c.state_before.players[i].id.side == Side::Left
                    {
                        prev = Some(c.state_before.clone());
                        last = Some(Kick {
                            cycle: c.state_before.time,
                            kicker: i,
                            kind: "?",
                        });
                    }
                }
                // classify the kick once its effect is visible (next cycle's state)
                if let (Some(k), Some(p)) = (last.as_mut(), prev.as_ref())
                    && k.kind == "?"
                    && c.state_before.time == k.cycle + 1
                {
                    k.kind = kick_kind(p, &c.state_before, k.kicker);
                    bump(format!("kick {}", k.kind));
                    if k.kind == "shot" {
                        let d = p.ball.pos.distance(halffield::sim::Vec2::new(52.5, 0.0));
                        last_shot = Some((
                            d,
                            p.players
                                .iter()
                                .find(|q| q.goalie)
                                .map(|g| g.pos.distance(p.ball.pos)),
                        ));
                    }
                }
            }
            if v.done() {
                let s = v.info.status;
                if format!("{s:?}") == std::env::var("SHOW").unwrap_or("CapturedByDefense".into())
                    && shown < verbose
                {
                    shown += 1;
                    println!("--- captured episode {} ({} cycles)", v.episode, hist.len());
                    let cfg = v.env.sim().expect("sim").config().clone();
                    for (st, cmds) in hist.iter().rev().take(25).rev() {
                        if let Some(gi) = st.players.iter().position(|p| p.goalie) {
                            let mut g = halffield::agents::npcs::Goalie::new(Default::default());
                            let mut r = halffield::seed::Rng::from_key(0);
                            let (d, _) = g.decide(st, &cfg, gi, &mut r);
                            print!("[{d:?}] ");
                        }
                        print!(
                            "t{:4} ball ({:5.1},{:5.1}) v({:5.2},{:5.2}) |",
                            st.time, st.ball.pos.x, st.ball.pos.y, st.ball.vel.x, st.ball.vel.y
                        );
                        for (p, c) in st.players.iter().zip(cmds) {
                            let cs = match c {
                                Command::Dash { power, dir } => format!("D{power:.0}/{dir:.0}"),
                                Command::Turn { moment } => format!("T{moment:.0}"),
                                Command::Kick { power, dir } => format!("K{power:.0}/{dir:.0}"),
                                Command::Tackle { .. } => "TK".to_string(),
                                Command::Catch { .. } => "CATCH".to_string(),
                                Command::NoOp => "-".to_string(),
                                _ => "?".to_string(),
                            };
                            print!(
                                " {}{}{} ({:5.1},{:5.1}) d{:4.1} {:9}|",
                                if p.id.side == Side::Left { "O" } else { "D" },
                                p.id.unum,
                                if p.goalie { "g" } else { "" },
                                p.pos.x,
                                p.pos.y,
                                p.pos.distance(st.ball.pos),
                                cs
                            );
                        }
                        println!();
                    }
                }
                hist.clear();
                if let Some((d, g)) = last_shot.take() {
                    let band = |x: f64| {
                        format!(
                            "{:02}-{:02}",
                            (x / 4.0).floor() as u32 * 4,
                            (x / 4.0).floor() as u32 * 4 + 4
                        )
                    };
                    bump(format!("end {s:?} last shot from {} m", band(d)));
                    if let Some(g) = g {
                        bump(format!("end {s:?} last shot goalie at {} m", band(g)));
                    }
                }
                if let Some((t, kind)) = last_def
                    && last.is_none_or(|k| k.cycle < t)
                {
                    bump(format!("end {s:?} after defense {kind}"));
                }
                last_def = None;
                let end = v
                    .cycles
                    .iter()
                    .rev()
                    .find(|c| !c.hidden)
                    .map(|c| c.state_before.clone());
                match (s, end) {
                    (Status::CapturedByDefense, Some(st)) => {
                        let b = st.ball.pos;
                        let goalie = st.players.iter().any(|p| {
                            p.goalie && p.id.side == Side::Right && p.pos.distance(b) < 1.3
                        });
                        let who = if goalie { "goalie" } else { "defender" };
                        let (kind, ago) = match last {
                            Some(k) => (k.kind, st.time.saturating_sub(k.cycle)),
                            None => ("none", 0),
                        };
                        let ago_b = match ago {
                            0..=3 => "0-3",
                            4..=10 => "4-10",
                            11..=30 => "11-30",
                            _ => ">30",
                        };
                        bump(format!("captured {who} after {kind}"));
                        bump(format!("captured {who} ago {ago_b}"));
                        let xb = if b.x > 40.0 {
                            "x>40"
                        } else if b.x > 25.0 {
                            "x25-40"
                        } else {
                            "x<25"
                        };
                        bump(format!("captured {who} at {xb}"));
                    }
                    (Status::OutOfBounds, Some(st)) => {
                        let b = st.ball.pos + st.ball.vel;
                        let where_ = if b.x > 52.0 {
                            "goal line"
                        } else if b.x < 1.0 {
                            "half line"
                        } else {
                            "side line"
                        };
                        let kind = last.map_or("none", |k| k.kind);
                        bump(format!("out {where_} after {kind}"));
                    }
                    (s, _) => bump(format!("{s:?}")),
                }
                bump("episodes".into());
                last = None;
                prev = None;
            }
        },
    )
    .expect("rollout");
    for (k, n) in &counts {
        println!("{k:40} {n:6} {:.3}", *n as f64 / episodes as f64);
    }
}
