//! `halffield fuzz` in CI: a short seeded run of the fuzz and soak harness ([`halffield::hfo::fuzz`])
//! must find no panic and no broken invariant, replay its determinism windows bit for bit, and
//! every case must be reproducible on its own; the checker itself must catch a broken state.

use halffield::hfo::fuzz::{self, FuzzConfig};
use halffield::hfo::{Env, TaskConfig};

#[test]
fn a_short_fuzz_run_keeps_every_invariant() {
    for seed in [1u64, 2] {
        let rep = fuzz::run(
            &FuzzConfig {
                seed,
                steps: 40_000,
                ..FuzzConfig::default()
            },
            |_| {},
        );
        assert!(rep.violations.is_empty(), "{:#?}", rep.violations);
        assert_eq!(rep.panics, 0);
        assert!(rep.steps >= 40_000 && rep.cases > 10, "{rep:?}");
        // The run exercised what it is meant to: VecEnvs, typed errors, resets, episode ends,
        // determinism replays.
        assert!(rep.vec_env_cases > 0 && rep.typed_errors > 0 && rep.resets > rep.cases);
        assert!(rep.episodes > 0 && rep.determinism_checks > 0, "{rep:?}");
    }
}

#[test]
fn a_case_replays_alone_with_the_same_counts() {
    let all = fuzz::run(
        &FuzzConfig {
            seed: 3,
            steps: 5_000,
            ..FuzzConfig::default()
        },
        |_| {},
    );
    let last = FuzzConfig {
        seed: 3,
        case: Some(all.cases - 1),
        ..FuzzConfig::default()
    };
    let one = fuzz::run(&last, |_| {});
    assert_eq!(one.cases, 1);
    assert!(one.violations.is_empty());
    // The same case run twice gives the same counts.
    let again = fuzz::run(&last, |_| {});
    assert_eq!(
        (one.steps, one.resets, one.episodes, one.typed_errors),
        (
            again.steps,
            again.resets,
            again.episodes,
            again.typed_errors
        )
    );
}

#[test]
fn the_checker_catches_a_broken_state() {
    let mut env = Env::new(TaskConfig::preset("against-keeper").unwrap()).unwrap();
    env.reset(Some(1)).unwrap();
    let m = env.sim().unwrap();
    let (st, cfg) = (m.state().clone(), m.config().clone());
    assert!(fuzz::check_state(&st, &cfg).is_ok());
    type Break = fn(&mut halffield::sim::MatchState);
    let broken: [(&str, Break); 5] = [
        ("non-finite", |s| s.ball.pos.x = f64::NAN),
        ("ball at", |s| s.ball.pos.y = 60.0),
        ("stamina", |s| s.players[0].stamina = -1.0),
        ("effort", |s| s.players[0].effort = 2.0),
        ("speed", |s| s.players[0].vel.x = 5.0),
    ];
    for (what, f) in broken {
        let mut s = st.clone();
        f(&mut s);
        let e = fuzz::check_state(&s, &cfg).unwrap_err();
        assert!(e.contains(what), "{what}: {e}");
    }
    assert!(fuzz::resident_kib() > 0);
}
