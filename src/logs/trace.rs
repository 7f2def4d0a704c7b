//! HFO trace files: the per-cycle CSV format of `shared/oracle/hfo-traces/` (parsed from
//! rcssserver's `.rcg`/`.rcl` logs), read and written.
//!
//! # How it works
//! 1. [`read_trace`] parses the CSV (RFC 4180 quoting) into [`TraceRow`]s by column name, so extra or
//!    reordered columns are fine; state columns are optional (row 0 has none).
//! 2. [`TraceRow::apply_to`] writes a row's recorded objects (player, ball, goalie) into a
//!    [`MatchState`]: the way a replay starts each episode from the recorded state.
//! 3. Replaying HFO API calls from these start states is [`crate::logs::replay`]'s job.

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
///
/// Corruption is an error naming the line: every row must have the header's number of fields and
/// the text must end with a newline (a file cut inside its last row). A trace we wrote
/// ([`crate::logs::replay::write_csv`]) is sealed ([`crate::fsio::seal`]): its checksum is checked
/// first, so any changed byte and any cut is an error. HFO's own traces (`shared/oracle/`) carry
/// no seal, and their format has no length or checksum: for them a cut exactly at a row boundary
/// is a valid, shorter trace and a flipped digit can be a valid different number.
pub fn parse_trace(text: &str, name: &str) -> Result<Vec<TraceRow>, TraceError> {
    let sealed = crate::fsio::check_seal(text).map_err(|e| TraceError::Format {
        path: name.into(),
        line: text.lines().count().max(1),
        msg: e.to_string(),
    })?;
    if !text.is_empty() && !text.ends_with('\n') {
        return Err(TraceError::Format {
            path: name.into(),
            line: text.lines().count(),
            msg: format!(
                "the last line is cut short (byte {}: no final newline; truncated?)",
                text.len()
            ),
        });
    }
    let mut lines = text.lines().enumerate().filter(|(_, l)| {
        // A sealed file's mark and checksum lines are the only `#` lines in it.
        let seal_line = sealed && l.starts_with('#');
        !l.trim().is_empty() && !seal_line
    });
    let Some((_, header)) = lines.next() else {
        return Err(TraceError::Format {
            path: name.into(),
            line: 1,
            msg: "empty file".into(),
        });
    };
    let n_cols = split_csv_line(header).len();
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
        if f.len() != n_cols {
            return Err(err(format!("{} fields, the header has {n_cols}", f.len())));
        }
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
            episode: match get("episode") {
                "" => 0,
                s => s
                    .parse()
                    .map_err(|e| err(format!("column `episode`: `{s}`: {e}")))?,
            },
            step_in_episode: match get("step_in_episode") {
                "" => None,
                s => Some(
                    s.parse()
                        .map_err(|e| err(format!("column `step_in_episode`: `{s}`: {e}")))?,
                ),
            },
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
