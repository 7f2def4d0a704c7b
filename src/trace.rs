//! HFO trace files: the per-cycle CSV format of `shared/oracle/hfo-traces/` (parsed from
//! rcssserver's `.rcg`/`.rcl` logs), read and written.
//!
//! # How it works
//! 1. [`read_trace`] parses the CSV (RFC 4180 quoting) into [`TraceRow`]s by column name, so extra or
//!    reordered columns are fine; state columns are optional (row 0 has none).
//! 2. [`TraceRow::apply_to`] writes a row's recorded objects (player, ball, goalie) into a
//!    [`MatchState`]: the way a replay starts each episode from the recorded state.
//! 3. [`replay`] runs a list of HFO API calls through an [`Env`] (hidden steps as HFO does them)
//!    and returns one row per server cycle; [`write_csv`] writes them in the same column layout.

use std::collections::HashMap;
use std::path::Path;

use crate::sim::state::{MatchState, Side, Vec2};

/// Errors reading a trace.
#[derive(Debug, thiserror::Error)]
pub enum TraceError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// Path.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// A required column is missing or a value does not parse.
    #[error("{path}:{line}: {msg}")]
    Format {
        /// Path.
        path: String,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        msg: String,
    },
}

/// One recorded object (player or goalie) of a row.
#[derive(Clone, Debug, PartialEq)]
pub struct TraceObject {
    /// Position, m.
    pub pos: Vec2,
    /// Velocity after decay, m/cycle.
    pub vel: Vec2,
    /// Body direction, degrees.
    pub body_deg: f64,
    /// Stamina (players only).
    pub stamina: Option<f64>,
    /// Effort.
    pub effort: Option<f64>,
    /// Recovery.
    pub recovery: Option<f64>,
    /// Stamina capacity.
    pub capacity: Option<f64>,
    /// rcssserver state bits.
    pub flags: Option<u32>,
}

/// One row (one server cycle) of a trace.
#[derive(Clone, Debug, PartialEq)]
pub struct TraceRow {
    /// Server cycle of the state columns.
    pub cycle: u64,
    /// Agent's 0-based episode counter.
    pub episode: u64,
    /// Agent's step index in the episode (`None` for hidden steps).
    pub step_in_episode: Option<u64>,
    /// HFO API call, e.g. `Dash(100,142.881)` or `HiddenNoop`.
    pub agent_action: String,
    /// Raw server commands sent this cycle, e.g. `(dash 100 135)(turn_neck 0)`.
    pub agent_cmd_sent: String,
    /// Status returned by `step()` for this action.
    pub agent_status_after_step: String,
    /// Referee message of this cycle.
    pub referee_msg: String,
    /// The offense agent, if the row has a state.
    pub player: Option<TraceObject>,
    /// The ball, if the row has a state.
    pub ball: Option<(Vec2, Vec2)>,
    /// The goalie `(r 1)`, in 1v1 traces.
    pub goalie: Option<TraceObject>,
    /// The goalie's raw commands, in 1v1 traces.
    pub goalie_cmd_sent: Option<String>,
    /// Feature columns `f0, f1, …` if present.
    pub features: Vec<f64>,
}

/// Splits one CSV line (RFC 4180 quotes, no embedded newlines).
pub fn split_csv_line(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// Quotes a CSV field when needed.
pub fn csv_field(s: &str) -> String {
    if s.contains(',') || s.contains('"') {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Reads a trace CSV.
pub fn read_trace(path: &Path) -> Result<Vec<TraceRow>, TraceError> {
    let p = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| TraceError::Io {
        path: p.clone(),
        source,
    })?;
    parse_trace(&text, &p)
}

/// Parses trace CSV text (`name` is used in error messages).
pub fn parse_trace(text: &str, name: &str) -> Result<Vec<TraceRow>, TraceError> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((_, header)) = lines.next() else {
        return Err(TraceError::Format {
            path: name.into(),
            line: 1,
            msg: "empty file".into(),
        });
    };
    let cols: HashMap<String, usize> = split_csv_line(header)
        .into_iter()
        .enumerate()
        .map(|(i, c)| (c, i))
        .collect();
    for required in ["cycle", "agent_cmd_sent", "player_x", "ball_x"] {
        if !cols.contains_key(required) {
            return Err(TraceError::Format {
                path: name.into(),
                line: 1,
                msg: format!("missing column `{required}`"),
            });
        }
    }
    let mut feature_cols: Vec<(usize, usize)> = cols
        .iter()
        .filter_map(|(c, &i)| {
            c.strip_prefix('f')
                .and_then(|n| n.parse::<usize>().ok())
                .map(|n| (n, i))
        })
        .collect();
    feature_cols.sort_unstable();
    let mut rows = Vec::new();
    for (ln, line) in lines {
        let f = split_csv_line(line);
        let err = |msg: String| TraceError::Format {
            path: name.into(),
            line: ln + 1,
            msg,
        };
        let get = |c: &str| {
            cols.get(c)
                .and_then(|&i| f.get(i))
                .map(|s| s.trim())
                .unwrap_or("")
        };
        let num = |c: &str| -> Result<Option<f64>, TraceError> {
            let s = get(c);
            if s.is_empty() {
                return Ok(None);
            }
            s.parse::<f64>()
                .map(Some)
                .map_err(|e| err(format!("column `{c}`: `{s}`: {e}")))
        };
        let hex = |c: &str| -> Result<Option<u32>, TraceError> {
            let s = get(c);
            if s.is_empty() {
                return Ok(None);
            }
            let v = match s.strip_prefix("0x") {
                Some(h) => u32::from_str_radix(h, 16),
                None => s.parse::<u32>(),
            };
            v.map(Some)
                .map_err(|e| err(format!("column `{c}`: `{s}`: {e}")))
        };
        let object = |prefix: &str| -> Result<Option<TraceObject>, TraceError> {
            let (Some(x), Some(y)) = (num(&format!("{prefix}_x"))?, num(&format!("{prefix}_y"))?)
            else {
                return Ok(None);
            };
            Ok(Some(TraceObject {
                pos: Vec2::new(x, y),
                vel: Vec2::new(
                    num(&format!("{prefix}_vx"))?.unwrap_or(0.0),
                    num(&format!("{prefix}_vy"))?.unwrap_or(0.0),
                ),
                body_deg: num(&format!("{prefix}_body_deg"))?.unwrap_or(0.0),
                stamina: num(&format!("{prefix}_stamina"))?,
                effort: num(&format!("{prefix}_effort"))?,
                recovery: num(&format!("{prefix}_recovery"))?,
                capacity: num(&format!("{prefix}_capacity"))?,
                flags: hex(&format!("{prefix}_state_flags"))?,
            }))
        };
        let cycle = get("cycle")
            .parse::<u64>()
            .map_err(|e| err(format!("cycle: {e}")))?;
        let ball = match (num("ball_x")?, num("ball_y")?) {
            (Some(x), Some(y)) => Some((
                Vec2::new(x, y),
                Vec2::new(
                    num("ball_vx")?.unwrap_or(0.0),
                    num("ball_vy")?.unwrap_or(0.0),
                ),
            )),
            _ => None,
        };
        let mut features = Vec::with_capacity(feature_cols.len());
        for &(n, i) in &feature_cols {
            let s = f.get(i).map(|s| s.trim()).unwrap_or("");
            features.push(
                s.parse::<f64>()
                    .map_err(|e| err(format!("column f{n}: `{s}`: {e}")))?,
            );
        }
        rows.push(TraceRow {
            cycle,
            episode: get("episode").parse().unwrap_or(0),
            step_in_episode: get("step_in_episode").parse().ok(),
            agent_action: get("agent_action").to_string(),
            agent_cmd_sent: get("agent_cmd_sent").to_string(),
            agent_status_after_step: get("agent_status_after_step").to_string(),
            referee_msg: get("referee_msg").to_string(),
            player: object("player")?,
            ball,
            goalie: object("goalie")?,
            goalie_cmd_sent: cols
                .get("goalie_cmd_sent")
                .map(|_| get("goalie_cmd_sent").to_string()),
            features,
        });
    }
    Ok(rows)
}

impl TraceRow {
    /// Writes the recorded objects into `state`: the left player `agent_unum`, the ball and, if
    /// recorded, the right goalie (unum 1). Positions, velocities and body angles are set; stamina,
    /// effort, recovery and capacity too where the row has them. Objects the state lacks are skipped.
    pub fn apply_to(&self, state: &mut MatchState, agent_unum: u8) {
        let set = |p: &mut crate::sim::state::PlayerState, o: &TraceObject| {
            p.pos = o.pos;
            p.vel = o.vel;
            p.body = crate::sim::state::normalize_angle(o.body_deg.to_radians());
            if let Some(s) = o.stamina {
                p.stamina = s;
            }
            if let Some(e) = o.effort {
                p.effort = e;
            }
            if let Some(r) = o.recovery {
                p.recovery = r;
            }
            if let Some(c) = o.capacity {
                p.capacity = c;
            }
        };
        for p in &mut state.players {
            if p.id.side == Side::Left && p.id.unum == agent_unum {
                if let Some(o) = &self.player {
                    set(p, o);
                }
            } else if p.id.side == Side::Right
                && p.id.unum == 1
                && let Some(o) = &self.goalie
            {
                set(p, o);
            }
        }
        if let Some((pos, vel)) = self.ball {
            state.ball.pos = pos;
            state.ball.vel = vel;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splits_quoted_fields() {
        assert_eq!(
            split_csv_line(r#"1,"Dash(100,0)",x"#),
            vec!["1", "Dash(100,0)", "x"]
        );
        assert_eq!(split_csv_line(r#""a""b",,"#), vec!["a\"b", "", ""]);
        assert_eq!(csv_field("Dash(1,2)"), "\"Dash(1,2)\"");
    }
}

// ---------------------------------------------------------------------------------------------
// Replaying HFO API calls (`halffield trace`).

use crate::hfo::features::{self as feat, FeatureSet};
use crate::hfo::{Action, Env, EnvError, Status, TaskConfig};
use crate::sim::state::{Holder, PlayerState};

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
pub fn replay(
    task: TaskConfig,
    seed: u64,
    actions: &[Action],
    texts: &[String],
    init: &[TraceRow],
    features: Option<FeatureSet>,
    offset: [f64; 4],
) -> Result<Vec<ReplayRow>, EnvError> {
    let mut env = crate::hfo::Env::new(task)?;
    if env.agent_ids().len() != 1 || env.agent_ids()[0].side != Side::Left {
        return Err(EnvError::InvalidTask(
            "trace replays need exactly one offense agent".into(),
        ));
    }
    let agent = env.agent_ids()[0];
    let starts = episode_starts(init);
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
            if let Some((_, r)) = starts.iter().find(|(e, _)| *e == episode) {
                apply_start(&mut env, r, agent.unum, [0.0; 4]);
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
/// and `f0…` when features were computed).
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
    out
}
