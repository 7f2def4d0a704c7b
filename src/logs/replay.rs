//! Replaying HFO API calls (`halffield trace`): an action file run from a trace's start states,
//! written back as a per-cycle CSV in the oracle traces' columns.
//!
//! # How it works
//! 1. [`episode_starts`] finds each episode's first row in a parsed HFO trace
//!    ([`crate::logs::trace`]); the replay puts the match into that state.
//! 2. [`replay`] runs the calls one agent step at a time on an [`Env`] with the faithful scripted
//!    players and keeps a [`ReplayRow`] per server cycle.
//! 3. [`write_csv`] writes the rows with the oracle's column names, so a replay and an HFO trace
//!    can be compared column by column, sealed with a first `#halffield trace` line and a last
//!    checksum line ([`crate::fsio::seal`]): [`crate::logs::trace::parse_trace`] checks it, so a
//!    flipped digit or a cut at a row boundary of a file we wrote is an error.

use crate::hfo::features::{self as feat, FeatureSet};
use crate::hfo::{Action, Env, EnvError, Status, TaskConfig};
use crate::logs::trace::{TraceRow, csv_field};
use crate::sim::state::{Holder, PlayerState};
use crate::sim::state::{MatchState, Side};

/// One output row of a replay: the state at `cycle` and what the agent sent during it.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayRow {
    /// Server cycle of the state.
    pub cycle: u64,
    /// Agent's episode counter.
    pub episode: u64,
    /// Agent's step index in the episode (`None` for hidden steps and the final state row).
    pub step_in_episode: Option<u64>,
    /// The HFO call (`HiddenNoop` for hidden steps, empty on the final row).
    pub agent_action: String,
    /// The body command sent, in `.rcl` notation (empty when nothing was sent).
    pub agent_cmd_sent: String,
    /// Status `step()` returned for this action (`InGame` on hidden rows).
    pub status_after: Status,
    /// Referee message broadcast at this cycle (`play_on` at cycle 0).
    pub referee_msg: String,
    /// The state at the cycle (`None` for cycle 0, as in HFO's logs, which have no `(show 0)`).
    pub state: Option<MatchState>,
    /// The goalie's command in `.rcl` notation, when there is a goalie.
    pub goalie_cmd_sent: Option<String>,
    /// The agent's features at the cycle, if asked for.
    pub features: Vec<f32>,
}

/// Errors of [`replay`].
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The env refused the task, a reset or a step.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// Start states were given (`--init-from`) but none for this episode: replaying it from the
    /// env's own random start would look like a valid replay and be wrong.
    #[error(
        "the start-state trace has no start state for episode {episode} (it starts episodes {have:?})"
    )]
    MissingStart {
        /// The 0-based episode with no start state.
        episode: u64,
        /// Episodes the trace does start.
        have: Vec<u64>,
    },
}

/// Where each recorded episode starts, taken from a trace: episode 0 from row `cycle=1`, later
/// episodes from the row of their first agent step.
pub fn episode_starts(rows: &[TraceRow]) -> Vec<(u64, TraceRow)> {
    let mut out: Vec<(u64, TraceRow)> = Vec::new();
    if let Some(r) = rows.iter().find(|r| r.cycle == 1 && r.player.is_some()) {
        out.push((r.episode, r.clone()));
    }
    for r in rows {
        if r.player.is_some()
            && r.step_in_episode.is_some()
            && out.iter().all(|(e, _)| *e != r.episode)
        {
            out.push((r.episode, r.clone()));
        }
    }
    out
}

/// Overwrites the recorded objects of `row` into the env's match and re-bases the referee's
/// bookkeeping on a fresh trial whose nobody-touched count matches the cycle. `offset` shifts the
/// agent's and the ball's positions (player dx, dy, ball dx, dy), e.g. inside the log's rounding.
fn apply_start(env: &mut Env, row: &TraceRow, agent_unum: u8, offset: [f64; 4]) {
    let Some(m) = env.sim_mut() else { return };
    let st = m.state_mut();
    row.apply_to(st, agent_unum);
    if let Some(p) = st
        .players
        .iter_mut()
        .find(|p| p.id.side == Side::Left && p.id.unum == agent_unum)
    {
        p.pos.x += offset[0];
        p.pos.y += offset[1];
    }
    st.ball.pos.x += offset[2];
    st.ball.pos.y += offset[3];
    let r = &mut st.referee;
    r.prev_ball = st.ball.pos;
    r.holder = Holder::Nobody;
    r.take_time = 0;
    r.untouched = (st.time.saturating_sub(r.trial_start)) as u32;
}

/// Replays `actions` (the agent's HFO calls, hidden steps excluded) in `task`, starting each
/// episode from its recorded first state in `init` (if given), and returns one row per server
/// cycle, hidden steps included. `texts[k]` is the spelling written into `agent_action`.
///
/// When `init` is not empty, every episode the actions reach must have a start state in it:
/// otherwise [`ReplayError::MissingStart`] names the episode (checked before the first step).
pub fn replay(
    task: TaskConfig,
    seed: u64,
    actions: &[Action],
    texts: &[String],
    init: &[TraceRow],
    features: Option<FeatureSet>,
    offset: [f64; 4],
) -> Result<Vec<ReplayRow>, ReplayError> {
    let mut env = crate::hfo::Env::new(task)?;
    if env.agent_ids().len() != 1 || env.agent_ids()[0].side != Side::Left {
        return Err(
            EnvError::InvalidTask("trace replays need exactly one offense agent".into()).into(),
        );
    }
    let agent = env.agent_ids()[0];
    let starts = episode_starts(init);
    let missing = |episode: u64| -> ReplayError {
        let mut have: Vec<u64> = starts.iter().map(|(e, _)| *e).collect();
        have.sort_unstable();
        ReplayError::MissingStart { episode, have }
    };
    if !init.is_empty() && !actions.is_empty() && starts.iter().all(|(e, _)| *e != 0) {
        return Err(missing(0));
    }
    env.set_recording(true);
    env.reset(Some(seed))?;
    let me = env.agent_index(0).unwrap_or(0);
    let goalie_idx = env.state().and_then(|s| {
        s.players
            .iter()
            .position(|p| p.goalie && p.id.side == Side::Right)
    });
    let mut rows: Vec<ReplayRow> = Vec::new();
    let mut last_msg = "play_on".to_string();
    let mut last_ok = false;
    let mut episode = 0u64;
    let mut step_in_ep = 0u64;
    for (k, a) in actions.iter().enumerate() {
        let (status, ok, ended) = {
            let s = env.step(std::slice::from_ref(a))?;
            (
                s.info.status,
                s.info.last_action_ok[0],
                s.terminated || s.truncated,
            )
        };
        let log = env.take_cycle_log();
        let cfg = env.sim().map(|m| m.config().clone()).unwrap_or_default();
        for rec in log {
            let st = &rec.state_before;
            let mut f = Vec::new();
            if let Some(set) = features {
                if st.time > 0 {
                    feat::extract(set, st, &cfg, me, last_ok, &mut f);
                } else {
                    // HFO's first observation is the world before the trainer placed the agent.
                    let (t, o) = feat::slot_counts(st, me);
                    feat::step0_features(set, &cfg, agent.side, agent.unum, t, o, &mut f);
                }
            }
            rows.push(ReplayRow {
                cycle: st.time,
                episode,
                step_in_episode: if rec.hidden { None } else { Some(step_in_ep) },
                agent_action: if rec.hidden {
                    "HiddenNoop".into()
                } else {
                    texts.get(k).cloned().unwrap_or_default()
                },
                agent_cmd_sent: rec.commands[me].to_wire(),
                status_after: if rec.hidden { Status::InGame } else { status },
                referee_msg: std::mem::replace(
                    &mut last_msg,
                    rec.referee.map(|m| m.to_string()).unwrap_or_default(),
                ),
                state: if st.time == 0 { None } else { Some(st.clone()) },
                goalie_cmd_sent: goalie_idx.map(|g| rec.commands[g].to_wire()),
                features: f,
            });
            last_ok = if rec.hidden { false } else { ok };
        }
        step_in_ep += 1;
        if k == 0
            && episode == 0
            && let Some((_, r)) = starts.iter().find(|(e, _)| *e == 0)
        {
            apply_start(&mut env, r, agent.unum, offset);
        }
        if ended {
            episode += 1;
            step_in_ep = 0;
            last_ok = false;
            match starts.iter().find(|(e, _)| *e == episode) {
                Some((_, r)) => apply_start(&mut env, r, agent.unum, [0.0; 4]),
                // Only an error if an action of that episode follows.
                None if !init.is_empty() && k + 1 < actions.len() => return Err(missing(episode)),
                None => {}
            }
        }
    }
    // The final state row.
    if let Some(st) = env.state().cloned() {
        let cfg = env.sim().map(|m| m.config().clone()).unwrap_or_default();
        let mut f = Vec::new();
        if let Some(set) = features {
            feat::extract(set, &st, &cfg, me, last_ok, &mut f);
        }
        rows.push(ReplayRow {
            cycle: st.time,
            episode,
            step_in_episode: None,
            agent_action: String::new(),
            agent_cmd_sent: String::new(),
            status_after: Status::InGame,
            referee_msg: last_msg,
            state: Some(st),
            goalie_cmd_sent: goalie_idx.map(|_| String::new()),
            features: f,
        });
    }
    Ok(rows)
}

fn fmt4(v: f64) -> String {
    let r = (v * 1e4).round() / 1e4;
    let s = format!("{r}");
    if s == "-0" { "0".into() } else { s }
}

fn object_cols(p: Option<&PlayerState>, with_stamina: bool) -> Vec<String> {
    match p {
        None => vec![String::new(); if with_stamina { 11 } else { 6 }],
        Some(p) => {
            let body = (p.body.to_degrees() * 1000.0).round() / 1000.0;
            let mut v = vec![
                fmt4(p.pos.x),
                fmt4(p.pos.y),
                fmt4(p.vel.x),
                fmt4(p.vel.y),
                format!("{body}"),
            ];
            if with_stamina {
                v.push(format!("{}", (p.neck.to_degrees()).round()));
                v.push(format!("{}", (p.stamina * 100.0).round() / 100.0));
                v.push(format!("{}", (p.effort * 1e6).round() / 1e6));
                v.push(format!("{}", (p.recovery * 1e6).round() / 1e6));
                v.push(format!("{}", (p.capacity * 100.0).round() / 100.0));
            }
            v.push(format!("{:#x}", p.rcg_state_bits()));
            v
        }
    }
}

/// Writes replay rows as CSV with the oracle traces' columns (plus `goalie_*` when there is a goalie
/// and `f0…` when features were computed), sealed (module doc, step 3).
pub fn write_csv(rows: &[ReplayRow], agent_unum: u8) -> String {
    let has_goalie = rows.iter().any(|r| r.goalie_cmd_sent.is_some());
    let nf = rows.iter().map(|r| r.features.len()).max().unwrap_or(0);
    let mut head: Vec<String> = "cycle,episode,step_in_episode,agent_action,agent_cmd_sent,agent_status_after_step,referee_msg,player_x,player_y,player_vx,player_vy,player_body_deg,player_neck_deg,player_stamina,player_effort,player_recovery,player_capacity,player_state_flags,ball_x,ball_y,ball_vx,ball_vy"
        .split(',')
        .map(String::from)
        .collect();
    if has_goalie {
        head.extend(
            [
                "goalie_x",
                "goalie_y",
                "goalie_vx",
                "goalie_vy",
                "goalie_body_deg",
                "goalie_state_flags",
                "goalie_cmd_sent",
            ]
            .map(String::from),
        );
    }
    head.extend((0..nf).map(|i| format!("f{i}")));
    let mut out = head.join(",");
    out.push('\n');
    for r in rows {
        let agent = r.state.as_ref().and_then(|s| {
            s.players
                .iter()
                .find(|p| p.id.side == Side::Left && p.id.unum == agent_unum)
        });
        let goalie = r.state.as_ref().and_then(|s| {
            s.players
                .iter()
                .find(|p| p.goalie && p.id.side == Side::Right)
        });
        let mut f: Vec<String> = vec![
            r.cycle.to_string(),
            r.episode.to_string(),
            r.step_in_episode.map(|s| s.to_string()).unwrap_or_default(),
            csv_field(&r.agent_action),
            csv_field(&r.agent_cmd_sent),
            if r.agent_action.is_empty() {
                String::new()
            } else {
                r.status_after.trace_name().into()
            },
            r.referee_msg.clone(),
        ];
        f.extend(object_cols(agent, true));
        match &r.state {
            Some(s) => f.extend([
                fmt4(s.ball.pos.x),
                fmt4(s.ball.pos.y),
                fmt4(s.ball.vel.x),
                fmt4(s.ball.vel.y),
            ]),
            None => f.extend(vec![String::new(); 4]),
        }
        if has_goalie {
            f.extend(object_cols(goalie, false));
            f.push(csv_field(r.goalie_cmd_sent.as_deref().unwrap_or("")));
        }
        for i in 0..nf {
            f.push(
                r.features
                    .get(i)
                    .map(|v| format!("{v}"))
                    .unwrap_or_default(),
            );
        }
        out.push_str(&f.join(","));
        out.push('\n');
    }
    crate::fsio::seal("trace", &out)
}
