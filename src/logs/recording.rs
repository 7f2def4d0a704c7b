//! Episode recordings (versioned JSON lines) and rcssserver `.rcg` export.
//!
//! # How it works
//! 1. [`record`] runs a built-in policy on a task from a seed with the env's cycle recording on,
//!    and keeps, per episode, every server cycle (state before the cycle, every player's command,
//!    hidden-step flag, referee message) and every agent step (actions, status, rewards).
//! 2. [`Recording::write_jsonl`] writes one JSON object per line: a `header` line first (format
//!    name, [`FORMAT_VERSION`], task, policy, seed, episode count), then `cycle`, `step` and `end`
//!    lines tagged with their episode. States are `MatchState`s as serde writes them, so floats
//!    round-trip exactly.
//! 3. The episodes are reproducible: the simulation is deterministic in (task, policy, seed), and
//!    [`Recording::verify`] re-runs them and checks every recorded cycle is identical.
//! 4. [`Recording::to_rcg`] writes rcssserver's text game log v5 (`ULG5`, the `server_param`,
//!    `player_param` and `player_type` header lines, then one `(show t ...)` per cycle) for
//!    rcssmonitor and soccerwindow2.
//!
//! 5. Corruption (issue 16): the file must end with a newline and a checksum line (FNV-1a 64 of
//!    every byte before it), every episode needs its `end` line with the right step count and the
//!    header's episode count must match; each failure is an error naming the file and line.
//!
//! Format v3 (v2 plus the checksum line; vectors as `[x, y]`), one line each:
//! ```text
//! {"kind":"header","format":"halffield-recording","version":3,"task":{…},"policy":"chase","seed":0,"episodes":N}
//! {"kind":"cycle","episode":0,"state":{…MatchState…},"commands":[…],"hidden":false,"referee":…}
//! {"kind":"step","episode":0,"actions":[…],"status":"InGame","rewards":[…]}
//! {"kind":"end","episode":0,"status":"Goal","success":true,"steps":57}
//! #fnv1a64 0123456789abcdef
//! ```

use std::io::Read;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::agents::{self, Controls, StepView};
use crate::hfo::{Action, Env, EnvError, Status, TaskConfig};
use crate::sim::RefereeMessage;
use crate::sim::command::Command;
use crate::sim::state::MatchState;

/// The `format` field of the header line.
pub const FORMAT_NAME: &str = "halffield-recording";
/// The current format version. 3: an `end` line per episode with its step count, a final
/// newline and a checksum line; 2: vectors as `[x, y]` arrays (glam's serde form); 1 wrote
/// `{"x": …, "y": …}` objects.
pub const FORMAT_VERSION: u32 = 3;

/// Errors of recording, reading and exporting.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// The env failed.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// Unknown policy name.
    #[error("unknown policy `{0}`: built-in policies are {list}", list = agents::builtin_names())]
    Policy(String),
    /// Zero episodes asked for or found.
    #[error("a recording needs at least one episode")]
    NoEpisodes,
    /// A line that is not valid.
    #[error("corrupt recording `{path}` at line {line}: {reason}")]
    Corrupt {
        /// File.
        path: String,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// A version this build cannot read.
    #[error(
        "recording `{path}` has format version {found}; this build reads version {FORMAT_VERSION}"
    )]
    Version {
        /// File.
        path: String,
        /// Its version.
        found: u32,
    },
    /// A re-run differed.
    #[error("episode {episode} does not reproduce at cycle {cycle}")]
    Mismatch {
        /// Episode index.
        episode: u64,
        /// Cycle index within the episode.
        cycle: usize,
    },
    /// File-system error.
    #[error("{what} `{path}`: {source}")]
    Io {
        /// What was being done.
        what: &'static str,
        /// The path.
        path: String,
        /// The error.
        source: std::io::Error,
    },
}

/// The first line of a recording.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Always [`FORMAT_NAME`].
    pub format: String,
    /// [`FORMAT_VERSION`] when written by this build.
    pub version: u32,
    /// The task, in full (presets can change between versions; this cannot).
    pub task: TaskConfig,
    /// Built-in policy name.
    pub policy: String,
    /// Root seed.
    pub seed: u64,
    /// Number of episodes.
    pub episodes: u64,
}

/// One server cycle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CycleEntry {
    /// State when the cycle's commands were received.
    pub state: MatchState,
    /// Every player's command (index as in `state.players`).
    pub commands: Vec<Command>,
    /// A hidden NOOP cycle of HFO's terminal-step protocol.
    pub hidden: bool,
    /// Referee message after the cycle.
    pub referee: Option<RefereeMessage>,
}

/// One agent step (one or more cycles).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepEntry {
    /// One action per controlled agent.
    pub actions: Vec<Action>,
    /// HFO status after the step.
    pub status: Status,
    /// Rewards, one per agent.
    pub rewards: Vec<f32>,
}

/// One episode.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct EpisodeRecord {
    /// Server cycles in order.
    pub cycles: Vec<CycleEntry>,
    /// Agent steps in order.
    pub steps: Vec<StepEntry>,
    /// Terminal status.
    pub status: Status,
    /// Task success.
    pub success: bool,
}

/// A whole recording in memory.
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    /// Header.
    pub header: Header,
    /// Episodes.
    pub episodes: Vec<EpisodeRecord>,
}

#[derive(Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
enum Line {
    Header(Box<Header>),
    Cycle {
        episode: u64,
        #[serde(flatten)]
        entry: CycleEntry,
    },
    Step {
        episode: u64,
        #[serde(flatten)]
        entry: StepEntry,
    },
    End {
        episode: u64,
        status: Status,
        success: bool,
        steps: u64,
    },
}

/// Runs `episodes` episodes of a built-in policy (every controlled agent uses it) through the
/// [`agents::rollout`] loop, calling `f` after every step. `record_cycles` turns on the env's
/// per-cycle log.
pub fn run_episodes(
    task: TaskConfig,
    policy: &str,
    episodes: u64,
    seed: u64,
    record_cycles: bool,
    f: impl FnMut(StepView<'_>),
) -> Result<Vec<crate::sim::state::PlayerId>, RecordingError> {
    if episodes == 0 {
        return Err(RecordingError::NoEpisodes);
    }
    let mut pol = agents::builtin(policy).ok_or_else(|| RecordingError::Policy(policy.into()))?;
    let mut env = Env::new(task)?;
    agents::rollout(
        &mut env,
        pol.as_mut(),
        Controls::AllAgents,
        episodes,
        seed,
        record_cycles,
        f,
    )?;
    Ok(env.agent_ids().to_vec())
}

/// Start of a recording's last line: the FNV-1a 64 checksum of every byte before it, in hex.
pub const CHECKSUM_PREFIX: &str = "#fnv1a64 ";

/// FNV-1a, 64 bits.
struct Fnv(u64);

impl Fnv {
    fn new() -> Fnv {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn eat(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

/// Records `episodes` episodes.
pub fn record(
    task: TaskConfig,
    policy: &str,
    episodes: u64,
    seed: u64,
    mut progress: impl FnMut(u64),
) -> Result<Recording, RecordingError> {
    let header = Header {
        format: FORMAT_NAME.into(),
        version: FORMAT_VERSION,
        task: task.clone(),
        policy: policy.into(),
        seed,
        episodes,
    };
    let mut eps: Vec<EpisodeRecord> = Vec::new();
    let mut cur = EpisodeRecord::default();
    run_episodes(task, policy, episodes, seed, true, |v| {
        let done = v.done();
        cur.cycles.extend(v.cycles.into_iter().map(|c| CycleEntry {
            state: c.state_before,
            commands: c.commands,
            hidden: c.hidden,
            referee: c.referee,
        }));
        cur.steps.push(StepEntry {
            actions: v.actions.to_vec(),
            status: v.info.status,
            rewards: v.rewards.to_vec(),
        });
        if done {
            cur.status = v.info.status;
            cur.success = v.info.success;
            eps.push(std::mem::take(&mut cur));
            progress(eps.len() as u64);
        }
    })?;
    let mut header = header;
    header.episodes = eps.len() as u64;
    Ok(Recording {
        header,
        episodes: eps,
    })
}

fn io_err<'a>(
    what: &'static str,
    path: &'a Path,
) -> impl FnOnce(std::io::Error) -> RecordingError + 'a {
    move |source| RecordingError::Io {
        what,
        path: path.display().to_string(),
        source,
    }
}

impl From<crate::fsio::WriteError> for RecordingError {
    fn from(e: crate::fsio::WriteError) -> RecordingError {
        RecordingError::Io {
            what: e.what,
            path: e.path.display().to_string(),
            source: e.source,
        }
    }
}

impl Recording {
    /// All cycle states of all episodes, in order.
    pub fn states(&self) -> impl Iterator<Item = &MatchState> {
        self.episodes
            .iter()
            .flat_map(|e| e.cycles.iter().map(|c| &c.state))
    }

    /// Writes the JSON-lines file (atomically).
    pub fn write_jsonl(&self, path: &Path) -> Result<(), RecordingError> {
        Ok(crate::fsio::write_with(path, |w| {
            let mut hash = Fnv::new();
            let mut line = |l: &Line| -> std::io::Result<()> {
                let mut bytes = serde_json::to_vec(l)?;
                bytes.push(b'\n');
                hash.eat(&bytes);
                w.write_all(&bytes)
            };
            line(&Line::Header(Box::new(self.header.clone())))?;
            for (i, e) in self.episodes.iter().enumerate() {
                let episode = i as u64;
                // Cycles first, then steps: the reader regroups by episode.
                for c in &e.cycles {
                    line(&Line::Cycle {
                        episode,
                        entry: c.clone(),
                    })?;
                }
                for st in &e.steps {
                    line(&Line::Step {
                        episode,
                        entry: st.clone(),
                    })?;
                }
                line(&Line::End {
                    episode,
                    status: e.status,
                    success: e.success,
                    steps: e.steps.len() as u64,
                })?;
            }
            writeln!(w, "{CHECKSUM_PREFIX}{:016x}", hash.0)
        })?)
    }

    /// Reads a JSON-lines recording, with a clear error for a bad header, version or line.
    pub fn read_jsonl(path: &Path) -> Result<Recording, RecordingError> {
        let f = std::fs::File::open(path).map_err(io_err("cannot open", path))?;
        let p = path.display().to_string();
        let corrupt = |line: usize, reason: String| RecordingError::Corrupt {
            path: p.clone(),
            line,
            reason,
        };
        let mut header: Option<Header> = None;
        let mut eps: Vec<EpisodeRecord> = Vec::new();
        // Per episode: whether its `End` line was read (nothing of it may follow, and every
        // episode needs one: a file cut at a line boundary must not read as a shorter episode).
        let mut ended: Vec<bool> = Vec::new();
        let mut text = String::new();
        std::io::BufReader::new(f)
            .read_to_string(&mut text)
            .map_err(io_err("cannot read", path))?;
        let n_lines = text.lines().count();
        // The checksum line (FNV-1a 64 of every byte before it), when it is the last line; it is
        // checked after the lines, so that a line that does not parse is named first.
        let at = text
            .trim_end()
            .rfind(CHECKSUM_PREFIX)
            .filter(|&at| at == 0 || text.as_bytes()[at - 1] == b'\n')
            .filter(|&at| !text[at..].trim_end().contains('\n'));
        let body = at.map_or(text.as_str(), |at| &text[..at]);
        for (i, l) in body.lines().enumerate() {
            if l.trim().is_empty() {
                continue;
            }
            if header.is_none() {
                let v: serde_json::Value = serde_json::from_str(l)
                    .map_err(|e| corrupt(i + 1, format!("not JSON: {e}")))?;
                if v.get("format").and_then(|f| f.as_str()) != Some(FORMAT_NAME) {
                    return Err(corrupt(i + 1, format!("not a {FORMAT_NAME} header")));
                }
                let ver = v.get("version").and_then(|x| x.as_u64()).unwrap_or(0) as u32;
                if ver != FORMAT_VERSION {
                    return Err(RecordingError::Version {
                        path: p.clone(),
                        found: ver,
                    });
                }
            }
            let line: Line = serde_json::from_str(l).map_err(|e| corrupt(i + 1, e.to_string()))?;
            let ep = |eps: &mut Vec<EpisodeRecord>,
                      ended: &mut Vec<bool>,
                      k: u64|
             -> Result<usize, RecordingError> {
                let k = usize::try_from(k).unwrap_or(usize::MAX);
                if k > eps.len() || (k + 1 < eps.len()) || ended.get(k) == Some(&true) {
                    return Err(corrupt(i + 1, format!("episode {k} out of order")));
                }
                if k == eps.len() {
                    eps.push(EpisodeRecord::default());
                    ended.push(false);
                }
                Ok(k)
            };
            match line {
                Line::Header(h) => {
                    if header.is_some() {
                        return Err(corrupt(i + 1, "a second header".into()));
                    }
                    header = Some(*h);
                }
                Line::Cycle { episode, entry } => {
                    let k = ep(&mut eps, &mut ended, episode)?;
                    eps[k].cycles.push(entry);
                }
                Line::Step { episode, entry } => {
                    let k = ep(&mut eps, &mut ended, episode)?;
                    eps[k].steps.push(entry);
                }
                Line::End {
                    episode,
                    status,
                    success,
                    steps,
                } => {
                    let k = ep(&mut eps, &mut ended, episode)?;
                    if eps[k].steps.len() as u64 != steps {
                        return Err(corrupt(
                            i + 1,
                            format!(
                                "episode {k} ends after {steps} steps but {} were read",
                                eps[k].steps.len()
                            ),
                        ));
                    }
                    ended[k] = true;
                    eps[k].status = status;
                    eps[k].success = success;
                }
            }
        }
        if !text.is_empty() && !text.ends_with('\n') {
            return Err(corrupt(
                n_lines,
                format!(
                    "the last line is cut short (byte {}: no final newline; truncated?)",
                    text.len()
                ),
            ));
        }
        match at {
            Some(at) => {
                let want = text[at + CHECKSUM_PREFIX.len()..].trim_end();
                let mut h = Fnv::new();
                h.eat(&text.as_bytes()[..at]);
                if format!("{:016x}", h.0) != want {
                    return Err(corrupt(
                        n_lines,
                        format!(
                            "checksum mismatch: the file says `{want}`, bytes 0..{at} hash to {:016x}",
                            h.0
                        ),
                    ));
                }
            }
            None if !text.is_empty() => {
                return Err(corrupt(
                    n_lines,
                    format!(
                        "no `{}` checksum line at the end (truncated?)",
                        CHECKSUM_PREFIX.trim()
                    ),
                ));
            }
            None => {}
        }
        let header = header.ok_or_else(|| corrupt(1, "empty file (no header)".into()))?;
        if eps.is_empty() || eps.iter().all(|e| e.cycles.is_empty()) {
            return Err(corrupt(
                n_lines,
                "no recorded cycle after the header (truncated?)".into(),
            ));
        }
        if let Some(k) = ended.iter().position(|e| !e) {
            return Err(corrupt(
                n_lines,
                format!("episode {k} has no end line (truncated?)"),
            ));
        }
        if eps.len() as u64 != header.episodes {
            return Err(corrupt(
                0,
                format!(
                    "header says {} episodes, file has {} (truncated?)",
                    header.episodes,
                    eps.len()
                ),
            ));
        }
        Ok(Recording {
            header,
            episodes: eps,
        })
    }

    /// Re-runs the header's task, policy and seed and checks every cycle is identical.
    pub fn verify(&self) -> Result<(), RecordingError> {
        let again = record(
            self.header.task.clone(),
            &self.header.policy,
            self.header.episodes,
            self.header.seed,
            |_| {},
        )?;
        for (i, (a, b)) in self.episodes.iter().zip(&again.episodes).enumerate() {
            if let Some(c) = (0..a.cycles.len().max(b.cycles.len()))
                .find(|&c| a.cycles.get(c) != b.cycles.get(c))
            {
                return Err(RecordingError::Mismatch {
                    episode: i as u64,
                    cycle: c,
                });
            }
            if a.steps != b.steps || a.status != b.status || a.success != b.success {
                return Err(RecordingError::Mismatch {
                    episode: i as u64,
                    cycle: a.cycles.len(),
                });
            }
        }
        if self.episodes.len() != again.episodes.len() {
            return Err(RecordingError::Mismatch {
                episode: self.episodes.len().min(again.episodes.len()) as u64,
                cycle: 0,
            });
        }
        Ok(())
    }
}
