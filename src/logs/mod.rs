//! `logs`: what runs leave behind and what replays read: HFO trace CSVs, replays of HFO API
//! calls, episode recordings and rcssserver game logs.
//!
//! # How it works
//! - [`trace`] parses the per-cycle CSV of the oracle traces (`shared/oracle/hfo-traces/`) and
//!   puts a match into a recorded row's state.
//! - [`replay`] runs HFO API calls from a trace's start states and writes the same columns back.
//! - [`recording`] records episodes of a policy as versioned JSON lines and re-runs them to
//!   verify they are reproduced bit for bit.
//! - [`rcg`] writes a recording as rcssserver's `.rcg` game log.
//!
//! Every writer goes through [`crate::fsio`]; every reader returns an error naming the file and
//! the line.

pub mod rcg;
pub mod recording;
pub mod replay;
pub mod trace;
