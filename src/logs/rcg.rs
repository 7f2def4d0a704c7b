//! rcssserver's text game log (`.rcg`, version 5) from a [`Recording`], for rcssmonitor and
//! soccerwindow2.
//!
//! # How it works
//! 1. The `ULG5` line, then the header parameter lines (`server_param`, `player_param`,
//!    `player_type`) as the oracle's HFO runs wrote them ([`DEFAULT_RCG_HEADER`]).
//! 2. One `(show t ...)` line per recorded cycle, with times made strictly increasing across
//!    episodes, angles in degrees and positions rounded to 1e-4 as rcssserver prints them.

use std::path::Path;

use crate::logs::recording::{Recording, RecordingError};
use crate::sim::state::{MatchState, Side};

impl Recording {
    /// rcssserver's text game log, version 5.
    ///
    /// `header_params` are the `(server_param …)`, `(player_param …)` and `(player_type …)` lines
    /// (as in the oracle's `rcg_header_params.txt`); [`DEFAULT_RCG_HEADER`] is that file.
    /// Times are made strictly increasing across episodes (HFO's server time runs on through
    /// resets too). Angles are degrees, positions rounded to 1e-4 as rcssserver prints them.
    pub fn to_rcg(&self, header_params: &str) -> String {
        let mut s = String::with_capacity(1 << 20);
        s.push_str("ULG5\n");
        for l in header_params.lines().filter(|l| !l.trim().is_empty()) {
            s.push_str(l.trim());
            s.push('\n');
        }
        s.push_str("(playmode 0 play_on)\n");
        s.push_str("(team 0 base_left base_right 0 0)\n");
        let mut last: Option<u64> = None;
        for st in self.states() {
            if last.is_some_and(|t| st.time <= t) {
                continue;
            }
            last = Some(st.time);
            push_show(&mut s, st);
        }
        s
    }

    /// Writes [`Recording::to_rcg`] to `path` (atomically).
    pub fn write_rcg(&self, path: &Path, header_params: &str) -> Result<(), RecordingError> {
        let text = self.to_rcg(header_params);
        Ok(crate::fsio::write_atomic(path, text.as_bytes())?)
    }
}

/// The header parameter lines of the oracle's HFO runs (`shared/oracle/hfo-traces/rcg_header_params.txt`).
pub const DEFAULT_RCG_HEADER: &str = include_str!("rcg_header_params.txt");

fn q(x: f64) -> f64 {
    let v = (x * 1e4).round() / 1e4;
    if v == 0.0 { 0.0 } else { v }
}

fn push_show(s: &mut String, st: &MatchState) {
    use std::fmt::Write as _;
    let _ = write!(
        s,
        "(show {} ((b) {} {} {} {})",
        st.time,
        q(st.ball.pos.x),
        q(st.ball.pos.y),
        q(st.ball.vel.x),
        q(st.ball.vel.y)
    );
    for p in &st.players {
        let side = if p.id.side == Side::Left { 'l' } else { 'r' };
        let deg = |a: f64| {
            let v = (a.to_degrees() * 1e3).round() / 1e3;
            if v == 0.0 { 0.0 } else { v }
        };
        let _ = write!(
            s,
            " (({side} {}) {} {:#x} {} {} {} {} {} {} (v h 90) (s {} {} {} {}) (c 0 0 0 0 0 0 0 0 0 0 0))",
            p.id.unum,
            p.player_type,
            p.rcg_state_bits(),
            q(p.pos.x),
            q(p.pos.y),
            q(p.vel.x),
            q(p.vel.y),
            deg(p.body),
            deg(p.neck),
            q(p.stamina),
            q(p.effort),
            q(p.recovery),
            q(p.capacity)
        );
    }
    s.push_str(")\n");
}
