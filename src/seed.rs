//! Seeds and named random streams.
//!
//! # How it works
//! 1. A run has one root [`Seed`] (a `u64`). Nothing in the crate reads a global or thread RNG.
//! 2. Every consumer asks for its own stream: `seed.stream(Stream::BallNoise, index)`. The stream's
//!    state is derived from `(root, stream tag, index)` through SplitMix64 finalisers, so streams never
//!    overlap the way `seed + env_id` schemes do, and adding a consumer never shifts another's draws.
//! 3. A stream is a [`Rng`]: xoshiro256++ (Blackman & Vigna). We own these ~40 lines instead of taking a
//!    generator crate so that the bit stream, and with it every recorded trajectory and golden value,
//!    cannot change under a dependency upgrade. The state is plain data (`serde`), so a snapshot
//!    restores the generator exactly.
//!
//! The distributions used by the simulation are the few that rcssserver uses: uniform reals on an
//! interval, a Bernoulli draw, uniform integers and a Fisher–Yates shuffle.

use serde::{Deserialize, Serialize};

/// The root seed of a run. Split it into named streams with [`Seed::stream`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
pub struct Seed(pub u64);

/// The named random streams. Each tag is a fixed constant: renaming a variant never changes a stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Stream {
    /// Player movement noise (`player_rand`).
    PlayerNoise,
    /// Ball movement noise (`ball_rand`).
    BallNoise,
    /// Turn noise (`player_rand`, multiplicative).
    TurnNoise,
    /// Kick noise (`kick_rand`, v12+ model).
    KickNoise,
    /// Tackle noise (`kick_rand * tackle_rand_factor`).
    TackleNoise,
    /// Tackle success draws (random even with `deterministic`, as in rcssserver).
    TackleRoll,
    /// Random separation directions for exactly coincident objects.
    Collision,
    /// Order in which the server processes the players' commands.
    Order,
    /// HFO referee placements at each trial reset.
    Placement,
    /// Scripted players' (NPC) own decisions, e.g. the goalie's no-op draw.
    Npc,
    /// A policy's own sampling (random baseline, stochastic learners).
    Policy,
    /// Environment-level draws (per-env seeds of a VecEnv, reset seeds).
    Env,
    /// Learner initialisation and minibatch shuffling.
    Learner,
}

impl Stream {
    /// Fixed tag mixed into the stream's state.
    pub const fn tag(self) -> u64 {
        match self {
            Stream::PlayerNoise => 0x01,
            Stream::BallNoise => 0x02,
            Stream::TurnNoise => 0x03,
            Stream::KickNoise => 0x04,
            Stream::TackleNoise => 0x05,
            Stream::TackleRoll => 0x06,
            Stream::Collision => 0x07,
            Stream::Order => 0x08,
            Stream::Placement => 0x09,
            Stream::Npc => 0x0a,
            Stream::Policy => 0x0b,
            Stream::Env => 0x0c,
            Stream::Learner => 0x0d,
        }
    }
}

/// SplitMix64's finaliser: a bijective 64-bit mixer.
const fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl Seed {
    /// The stream `stream` number `index` of this seed.
    pub fn stream(self, stream: Stream, index: u64) -> Rng {
        let key = mix64(
            mix64(self.0 ^ 0x6861_6c66_6669_656c)
                ^ stream.tag().wrapping_mul(0x9e37_79b9_7f4a_7c15),
        );
        Rng::from_key(mix64(key ^ index.wrapping_mul(0xd1b5_4a32_d192_ed03)))
    }

    /// A child seed, for handing a whole seed tree to a sub-component (e.g. env `i` of a VecEnv).
    pub fn child(self, stream: Stream, index: u64) -> Seed {
        Seed(self.stream(stream, index).next_u64())
    }
}

/// A xoshiro256++ generator. Plain data: `Clone`, `PartialEq`, `serde`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Rng {
    s: [u64; 4],
}

impl Rng {
    /// Seeds the four state words from one key with SplitMix64, as the xoshiro authors recommend.
    pub fn from_key(key: u64) -> Rng {
        let mut x = key;
        let mut s = [0u64; 4];
        for w in &mut s {
            x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
            *w = mix64(x);
        }
        if s == [0; 4] {
            s[0] = 1;
        }
        Rng { s }
    }

    /// Next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in [0, 1) with 53 random bits.
    #[inline]
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi). Returns `lo` when the interval is empty.
    #[inline]
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        if hi <= lo {
            return lo;
        }
        lo + (hi - lo) * self.next_f64()
    }

    /// `true` with probability `p` (clamped to [0, 1]).
    #[inline]
    pub fn bernoulli(&mut self, p: f64) -> bool {
        self.next_f64() < p
    }

    /// Uniform integer in [0, n) (Lemire's method, unbiased). `n = 0` returns 0.
    #[inline]
    pub fn below(&mut self, n: u64) -> u64 {
        if n == 0 {
            return 0;
        }
        let threshold = n.wrapping_neg() % n;
        loop {
            let m = (self.next_u64() as u128) * (n as u128);
            if (m as u64) >= threshold {
                return (m >> 64) as u64;
            }
        }
    }

    /// Fisher–Yates shuffle.
    pub fn shuffle<T>(&mut self, items: &mut [T]) {
        for i in (1..items.len()).rev() {
            let j = self.below(i as u64 + 1) as usize;
            items.swap(i, j);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let s = Seed(7);
        let a: Vec<u64> = (0..4)
            .map(|_| s.stream(Stream::BallNoise, 0).next_u64())
            .collect();
        assert!(a.windows(2).all(|w| w[0] == w[1]));
        let mut b = s.stream(Stream::BallNoise, 1);
        let mut c = s.stream(Stream::PlayerNoise, 0);
        let mut d = Seed(8).stream(Stream::BallNoise, 0);
        let x = s.stream(Stream::BallNoise, 0).next_u64();
        assert_ne!(x, b.next_u64());
        assert_ne!(x, c.next_u64());
        assert_ne!(x, d.next_u64());
    }

    #[test]
    fn uniform_and_below_stay_in_range() {
        let mut r = Seed(1).stream(Stream::Env, 0);
        for _ in 0..10_000 {
            let u = r.uniform(-2.0, 3.0);
            assert!((-2.0..3.0).contains(&u));
            assert!(r.below(7) < 7);
        }
        let mean: f64 = (0..100_000).map(|_| r.next_f64()).sum::<f64>() / 100_000.0;
        assert!((mean - 0.5).abs() < 0.01, "mean {mean}");
    }

    #[test]
    fn xoshiro_reference_vector() {
        // Guards the bit stream: recorded trajectories and goldens depend on it.
        let mut r = Rng { s: [1, 2, 3, 4] };
        assert_eq!(r.next_u64(), 41943041);
        assert_eq!(r.next_u64(), 58720359);
        assert_eq!(r.next_u64(), 3588806011781223);
    }
}
