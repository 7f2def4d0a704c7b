//! All-scripted NvM games against HFO's NPC-only games: goals, captured and out-of-bounds rates.
//!
//! HFO's measurement: `bin/HFO --offense-npcs N --defense-npcs M` without `--fullstate`, no agent,
//! noise on, default ball range, 3,000 trials per setting, on this project's reference machine
//! (issue 12). Ours: the controlled agent on `handcoded` (the same [`Attacker`] as the scripted
//! teammates, so every player is scripted), `fullstate` off as in HFO's runs, 3,000 episodes per
//! setting, seed 0, the five settings spread over two threads.
//!
//! **Test and power.** Each of the 15 rates is compared with HFO's by a two-proportion z test at
//! the 5 % level (|z| < 1.96). With 3,000 episodes against HFO's 3,000, the test detects a true
//! difference of 0.036 at p ≈ 0.5, 0.022 at p ≈ 0.1 and 0.007 at p ≈ 0.01 with probability 0.8.
//!
//! **Every row is asserted**, either to match HFO or to be one of the [`KNOWN_GAPS`], each with its
//! reason. The test fails if a rate not listed there differs significantly from HFO's, and also if a
//! listed gap closes (so the list is kept true). The games are seeded, so the outcome is
//! deterministic.
//!
//! [`Attacker`]: halffield::agents::npcs::Attacker

use halffield::agents;
use halffield::agents::evaluate;
use halffield::hfo::{Env, TaskConfig};

/// (task, goals, captured, out of bounds or out of time) of HFO's NPC-only games.
const HFO_NPC_GAMES: [(&str, f64, f64, f64); 5] = [
    ("1v0", 0.991, 0.0, 0.009),
    ("1v1", 0.824, 0.134, 0.042),
    ("2v2", 0.636, 0.267, 0.095),
    ("3v3", 0.321, 0.491, 0.186),
    ("4v4", 0.284, 0.495, 0.218),
];

/// Episodes per setting.
const EPISODES: u64 = 3000;

/// The rates that differ significantly from HFO's today: (task, rate). Why, as far as we know: in
/// 1v1 the goalie catches too little (0.06 against 0.134: its intercept of shots it could reach is
/// simplified — librcsc's `getBestIntercept` chooses among several plans per cycle where our
/// self-intercept table keeps one — and its tackle is, see `Goalie::tackle`, issue 12), so goals
/// are too high, and the same goalie lets in a few points too many in 2v2 and 3v3 (goals 0.667
/// and 0.374 against 0.636 and 0.321; they rose by 0.03–0.04 as librcsc's world model and
/// intercept table were modelled: the ball at rest while an opponent controls it, HFO's fork's
/// intercept table with the own goalie kept apart); 2v2 sends a few balls too few out (0.077
/// against 0.095; it has moved between 0.076 and 0.087 around the test's edge); from 3v3 on our
/// offense sends about half as many balls out as HFO's, and in 4v4 loses more to the defenders
/// (captured too high): `Body_HoldBall2008`'s keep-away, the pass messages (the receiver's
/// `doHeardPassReceive`) and the ball and opponents heard from teammates are left out, and
/// without the last our perceiving NPCs cannot use the through pass
/// (`AttackerConfig::through_pass`). (Putting the agent's seat on the NPC's perception too, as in
/// HFO's NPC-only games, measured before the shot generator was modelled, brought 1v1 nearer —
/// 0.803 / 0.101 / 0.094 — but 2v2 to 0.396 goals: without the teammates' messages our perceiving
/// offense loses far more than librcsc's.)
const KNOWN_GAPS: [(&str, &str); 8] = [
    ("1v1", "goals"),
    ("1v1", "captured"),
    ("2v2", "goals"),
    ("2v2", "out"),
    ("3v3", "goals"),
    ("3v3", "out"),
    ("4v4", "captured"),
    ("4v4", "out"),
];

/// Two-proportion z statistic of `k/n` against a reference rate measured over `n_ref` trials.
fn z_against(k: u64, n: u64, p_ref: f64, n_ref: f64) -> f64 {
    let p = k as f64 / n as f64;
    let var = p * (1.0 - p) / n as f64 + p_ref * (1.0 - p_ref) / n_ref;
    (p - p_ref) / var.sqrt().max(1e-12)
}

/// (goals, captured, out of bounds + out of time, episodes) of `task`, all scripted.
fn play(task: &str) -> [u64; 4] {
    let t = TaskConfig::preset(task).unwrap();
    assert!(
        !t.fullstate,
        "{task}: HFO's NPC-only games ran without --fullstate"
    );
    let mut env = Env::new(t).unwrap();
    let mut p = agents::builtin("handcoded").unwrap();
    let r = evaluate(&mut env, p.as_mut(), "handcoded", EPISODES, 0, |_| {}).unwrap();
    let c = r.status_counts["CAPTURED_BY_DEFENSE"];
    let o = r.status_counts["OUT_OF_BOUNDS"] + r.status_counts["OUT_OF_TIME"];
    [r.goals, c, o, r.episodes]
}

#[test]
fn all_scripted_games_end_as_hfos_npc_only_games() {
    // Two threads: the slow settings (4v4, 3v3) on different ones.
    let groups: [&[&str]; 2] = [&["4v4", "1v1", "1v0"], &["3v3", "2v2"]];
    let results: Vec<(&str, [u64; 4])> = std::thread::scope(|s| {
        let handles: Vec<_> = groups
            .iter()
            .map(|g| s.spawn(move || g.iter().map(|t| (*t, play(t))).collect::<Vec<_>>()))
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    let mut problems = Vec::new();
    for (task, goal_ref, cap_ref, out_ref) in HFO_NPC_GAMES {
        let [g, c, o, n] = results.iter().find(|(t, _)| *t == task).unwrap().1;
        for (what, count, reference) in [
            ("goals", g, goal_ref),
            ("captured", c, cap_ref),
            ("out", o, out_ref),
        ] {
            let z = z_against(count, n, reference, 3000.0);
            let differs = z.abs() >= 1.96;
            let known = KNOWN_GAPS.contains(&(task, what));
            let line = format!(
                "{task} {what}: {:.3} ({count} of {n}), HFO {reference:.3}, z = {z:.2}{}",
                count as f64 / n as f64,
                if known { " (known gap)" } else { "" }
            );
            println!("{line}");
            if differs != known {
                problems.push(if differs {
                    format!("{line}: differs from HFO")
                } else {
                    format!("{line}: matches HFO now; remove it from KNOWN_GAPS")
                });
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
