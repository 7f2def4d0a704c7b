//! Per-cycle conformance of the Agent2D-like goalie against HFO's own (oracle trace L): a 1v1 with
//! HFO's Agent2D goalie, `--fullstate --deterministic`, the agent's recorded HFO calls replayed
//! through `halffield::logs::replay::replay` (each episode starts from its recorded state).
//!
//! Contract: both episodes end as HFO's did (status and referee message), at the same cycle, and
//! the goalie's position follows HFO's within [`GOALIE_TOL`] on every cycle until HFO's goalie
//! comes within [`NEAR_BALL`] of the ball. Episode 0 is then matched to the catch (cycle 83, the
//! same `(catch 6.966)` command); episode 1 through cycle 154, in the middle of the goalie's
//! back-pedalling chase of a ball rolling wide of the post: from cycle 154 HFO's goalie gives the
//! chase up one cycle before ours (its short-step intercept predictor, librcsc
//! `SelfInterceptV13::predictShortStep`, is approximated by the long-step one, which finds the
//! ball a cycle sooner), and both goalies let the ball go out of bounds at cycle 160.

use std::path::Path;

use halffield::hfo::{Action, TaskConfig};
use halffield::logs::replay::replay;
use halffield::logs::trace::read_trace;
use halffield::sim::Side;

const TRACE: &str = "L_1v1_dribble_kick20_goalie_2ep.csv";
/// Goalie position tolerance, m.
const GOALIE_TOL: f64 = 0.05;
/// The position check stops once HFO's goalie is this close to the ball, m.
const NEAR_BALL: f64 = 6.0;

fn task() -> TaskConfig {
    let mut t = TaskConfig::preset("1v1").unwrap();
    t.fullstate = true;
    t.sim.deterministic = true;
    t.sim.hfo.max_trial_time = 500;
    t.sim.hfo.ball_x_min = 0.6;
    t.sim.hfo.ball_x_max = 0.8;
    t
}

#[test]
fn the_goalie_follows_hfos_goalie_and_both_episodes_end_as_in_hfo() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/oracle/hfo-traces")
        .join(TRACE);
    let want = read_trace(&path).unwrap();
    let texts: Vec<String> = want
        .iter()
        .filter(|r| !r.agent_action.is_empty() && r.agent_action != "HiddenNoop")
        .map(|r| r.agent_action.clone())
        .collect();
    let actions: Vec<Action> = texts.iter().map(|t| Action::parse(t).unwrap()).collect();
    let rows = replay(task(), 9, &actions, &texts, &want, None, [0.0; 4]).unwrap();
    let mut fails = Vec::new();
    let mut near = [false; 2];
    let verbose = std::env::var("GOALIE_ORACLE_VERBOSE").is_ok();
    for (o, w) in rows.iter().zip(&want) {
        assert_eq!(o.cycle, w.cycle);
        if w.referee_msg != o.referee_msg
            && (w.referee_msg.starts_with("CAPTURED")
                || w.referee_msg.starts_with("OUT_OF")
                || w.referee_msg.starts_with("GOAL")
                || o.referee_msg.starts_with("CAPTURED")
                || o.referee_msg.starts_with("OUT_OF")
                || o.referee_msg.starts_with("GOAL"))
        {
            fails.push(format!(
                "cycle {}: referee `{}`, HFO `{}`",
                w.cycle, o.referee_msg, w.referee_msg
            ));
        }
        if !w.agent_action.is_empty()
            && w.agent_action != "HiddenNoop"
            && o.status_after.trace_name() != w.agent_status_after_step
        {
            fails.push(format!(
                "cycle {}: status {}, HFO {}",
                w.cycle,
                o.status_after.trace_name(),
                w.agent_status_after_step
            ));
        }
        let (Some(st), Some(wg), Some((wb, _))) = (&o.state, &w.goalie, w.ball) else {
            continue;
        };
        let g = st
            .players
            .iter()
            .find(|p| p.goalie && p.id.side == Side::Right)
            .unwrap();
        let ep = (w.episode as usize).min(1);
        if verbose {
            eprintln!(
                "{:>3} ours ({:8.4},{:8.4}) b{:8.3} `{}` | hfo ({:8.4},{:8.4}) b{:8.3} `{}`",
                w.cycle,
                g.pos.x,
                g.pos.y,
                g.body.to_degrees(),
                o.goalie_cmd_sent.as_deref().unwrap_or(""),
                wg.pos.x,
                wg.pos.y,
                wg.body_deg,
                w.goalie_cmd_sent
                    .as_deref()
                    .unwrap_or("")
                    .split("(turn_neck")
                    .next()
                    .unwrap_or("")
            );
        }
        near[ep] |= wg.pos.distance(wb) < NEAR_BALL;
        if !near[ep] && g.pos.distance(wg.pos) > GOALIE_TOL {
            fails.push(format!(
                "cycle {}: goalie at ({:.4}, {:.4}), HFO's at ({:.4}, {:.4})",
                w.cycle, g.pos.x, g.pos.y, wg.pos.x, wg.pos.y
            ));
        }
    }
    assert!(
        fails.is_empty(),
        "{} mismatches:\n{}",
        fails.len(),
        fails.join("\n")
    );
}
