//! Referee rules. With `hfo = 1` rcssserver runs only `HFORef`; every standard referee (offside,
//! free kick, catch, fouls, half time, ball stuck, touch line) returns immediately, so they are not
//! modelled. Each rule is a pure-ish function over the state that returns a decision.

pub mod hfo_referee;
