//! `halffield trace` as an integration test: replay the HFO API calls of every oracle trace's
//! `agent_action` column through the full HFO layer (librcsc's command shaping, the step protocol,
//! the referee) and compare every row with the real server: the raw command the agent sent
//! (`agent_cmd_sent`, body command only), positions and velocities within 2e-4, body angle within
//! 2e-3°, stamina within 1e-2, the status `step()` returned and the referee message. The initial
//! state is searched inside the log's rounding box, as in `trace_conformance.rs` (see `common`).

use crate::common;

use std::path::Path;

use halffield::hfo::{Action, TaskConfig};
use halffield::logs::replay::{ReplayRow, replay};
use halffield::logs::trace::{TraceRow, read_trace};
use halffield::sim::{Command, Side};

fn task() -> TaskConfig {
    let mut t = TaskConfig::preset("empty-goal").unwrap();
    t.sim.deterministic = true;
    t
}

fn actions_of(rows: &[TraceRow]) -> (Vec<Action>, Vec<String>) {
    let texts: Vec<String> = rows
        .iter()
        .filter(|r| !r.agent_action.is_empty() && r.agent_action != "HiddenNoop")
        .map(|r| r.agent_action.clone())
        .collect();
    (
        texts.iter().map(|t| Action::parse(t).unwrap()).collect(),
        texts,
    )
}

fn commands_match(ours: &str, theirs: &str) -> bool {
    match (Command::parse_wire(ours), Command::parse_wire(theirs)) {
        (Ok(a), Ok(b)) => {
            let v = |c: Command| -> (u8, [f64; 2]) {
                match c {
                    Command::NoOp => (0, [0.0; 2]),
                    Command::Dash { power, dir } => (1, [power, dir]),
                    Command::Turn { moment } => (2, [moment, 0.0]),
                    Command::Kick { power, dir } => (3, [power, dir]),
                    Command::Tackle { dir } => (4, [dir, 0.0]),
                    Command::Catch { dir } => (5, [dir, 0.0]),
                    Command::Move { x, y } => (6, [x, y]),
                }
            };
            let (ka, pa) = v(a);
            let (kb, pb) = v(b);
            ka == kb && (pa[0] - pb[0]).abs() <= 1.5e-3 && (pa[1] - pb[1]).abs() <= 1.5e-3
        }
        _ => false,
    }
}

fn compare(name: &str, ours: &[ReplayRow], want: &[TraceRow]) -> common::Outcome {
    let mut worst: f64 = 0.0;
    let mut fails = Vec::new();
    if ours.len() != want.len() {
        fails.push(format!(
            "{name}: {} rows, trace has {}",
            ours.len(),
            want.len()
        ));
    }
    for (o, w) in ours.iter().zip(want) {
        let c = w.cycle;
        if o.cycle != c {
            fails.push(format!("{name}: row cycle {} vs trace {c}", o.cycle));
            break;
        }
        if !w.agent_action.is_empty() && !commands_match(&o.agent_cmd_sent, &w.agent_cmd_sent) {
            fails.push(format!(
                "{name} cycle {c}: sent `{}`, HFO sent `{}`",
                o.agent_cmd_sent, w.agent_cmd_sent
            ));
        }
        if !w.agent_action.is_empty() && o.status_after.trace_name() != w.agent_status_after_step {
            fails.push(format!(
                "{name} cycle {c}: status {:?}, trace {}",
                o.status_after, w.agent_status_after_step
            ));
        }
        if o.referee_msg != w.referee_msg {
            fails.push(format!(
                "{name} cycle {c}: referee `{}`, trace `{}`",
                o.referee_msg, w.referee_msg
            ));
        }
        let (Some(st), Some(wp), Some((bp, bv))) = (&o.state, &w.player, w.ball) else {
            continue;
        };
        let p = st
            .players
            .iter()
            .find(|p| p.id.side == Side::Left && p.id.unum == 11)
            .unwrap();
        let at = || format!("{name} cycle {c}");
        let mut check = |what: &str, got: f64, exp: f64, tol: f64| {
            common::check_traced(&mut worst, &mut fails, at, (what, got, exp, tol));
        };
        check("player_x", p.pos.x, wp.pos.x, 2e-4);
        check("player_y", p.pos.y, wp.pos.y, 2e-4);
        check("player_vx", p.vel.x, wp.vel.x, 2e-4);
        check("player_vy", p.vel.y, wp.vel.y, 2e-4);
        check(
            "player_body",
            common::angle_diff_deg(p.body.to_degrees(), wp.body_deg),
            0.0,
            2e-3,
        );
        check(
            "player_stamina",
            p.stamina,
            wp.stamina.unwrap_or(p.stamina),
            1e-2,
        );
        check("ball_x", st.ball.pos.x, bp.x, 2e-4);
        check("ball_y", st.ball.pos.y, bp.y, 2e-4);
        check("ball_vx", st.ball.vel.x, bv.x, 2e-4);
        check("ball_vy", st.ball.vel.y, bv.y, 2e-4);
    }
    if !fails.is_empty() && worst <= 1.0 {
        worst = f64::INFINITY;
    }
    (worst, fails)
}

/// The oracle trace `name` (in `tests/oracle/hfo-traces`), its actions and their texts.
fn oracle(name: &str) -> (Vec<TraceRow>, Vec<Action>, Vec<String>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/oracle/hfo-traces")
        .join(name);
    let want = read_trace(&path).unwrap();
    let (actions, texts) = actions_of(&want);
    (want, actions, texts)
}

fn check(name: &str) -> usize {
    let (want, actions, texts) = oracle(name);
    let run = |o: [f64; 4]| {
        let rows = replay(task(), 1, &actions, &texts, &want, None, o).unwrap();
        compare(name, &rows, &want)
    };
    match common::search_rounding_box(run) {
        Ok(_) => want.len(),
        Err((o, w, f)) => panic!(
            "{name}: best offset {o:?}, worst {w:.2}x tolerance, {} mismatches:\n{}",
            f.len(),
            f.join("\n")
        ),
    }
}

macro_rules! replay_test {
    ($fn:ident, $file:literal) => {
        #[test]
        fn $fn() {
            assert!(check($file) > 10);
        }
    };
}

replay_test!(replay_a_dash100_x30, "A_dash100_x30.csv");
replay_test!(replay_b_dash_then_turn90, "B_dash100_x10_turn90_x5.csv");
replay_test!(
    replay_c_chase_kick_noop,
    "C_chase_then_kick100_0_noop40.csv"
);
replay_test!(replay_d_back_dash, "D_dash-100_x20.csv");
replay_test!(replay_e_side_dash, "E_dash100_dir90_x20.csv");
replay_test!(replay_h_player_ball_collision, "H_dash_through_ball.csv");
replay_test!(replay_j_player_post_collision, "J_dash_into_post.csv");

#[test]
fn replay_writes_the_trace_columns() {
    let (want, actions, texts) = oracle("A_dash100_x30.csv");
    let rows = replay(
        task(),
        1,
        &actions,
        &texts,
        &want,
        Some(halffield::hfo::FeatureSet::Low),
        [0.0; 4],
    )
    .unwrap();
    let csv = halffield::logs::replay::write_csv(&rows, 11);
    let back = halffield::logs::trace::parse_trace(&csv, "replay").unwrap();
    assert_eq!(back.len(), want.len());
    assert_eq!(
        back[1].player.as_ref().unwrap().pos,
        want[1].player.as_ref().unwrap().pos
    );
    assert_eq!(back[5].features.len(), 59);
    assert_eq!(back[0].referee_msg, "play_on");
}

/// Regression (issue 16): `trace --init-from` with a file lacking an episode's start state used to
/// replay that episode from the env's random start and succeed. Both the first episode (a trace whose
/// rows are all relabelled episode 1) and a later one (episode 0 ends by the untouched timer, the
/// trace has nothing for episode 1) must be errors naming the episode.
#[test]
fn trace_init_from_without_an_episode_start_is_an_error_naming_it() {
    use halffield::logs::replay::ReplayError;
    let (want, actions, texts) = oracle("A_dash100_x30.csv");
    let mut relabelled = want.clone();
    for r in &mut relabelled {
        r.episode = 1;
    }
    match replay(task(), 1, &actions, &texts, &relabelled, None, [0.0; 4]) {
        Err(ReplayError::MissingStart { episode: 0, have }) => assert_eq!(have, vec![1]),
        other => panic!(
            "expected MissingStart for episode 0, got {:?}",
            other.map(|r| r.len())
        ),
    }
    // 300 no-ops: episode 0 ends OUT_OF_TIME after 100 untouched cycles; episode 1 has no start.
    let noops: Vec<Action> = (0..300).map(|_| Action::NoOp).collect();
    let texts: Vec<String> = (0..300).map(|_| "No-op()".to_string()).collect();
    let e = replay(task(), 1, &noops, &texts, &want, None, [0.0; 4])
        .map(|r| r.len())
        .unwrap_err();
    assert!(
        matches!(e, ReplayError::MissingStart { episode: 1, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("episode 1"), "{e}");
    // Without --init-from the env's own starts are the documented behaviour.
    assert!(replay(task(), 1, &noops, &texts, &[], None, [0.0; 4]).is_ok());
}
