//! Gymnasium-style conformance of `hfo::Env` and `VecEnv` (a `check_env` analogue): specs before
//! reset, observations inside the spec, reset(seed) repeatable, terminated/truncated never both,
//! the autoreset table honoured in both step modes, bad actions rejected with typed errors.

use crate::common::{end_flags, random_action};
use halffield::agents;
use halffield::agents::evaluate;
use halffield::hfo::{Action, Env, EnvError, Status, StepMode, TaskConfig, VecEnv};
use halffield::seed::{Seed, Stream};

#[test]
fn readme_example_runs() {
    let mut env = Env::new(TaskConfig::preset("empty-goal").unwrap()).unwrap();
    let (obs, _info) = env.reset(Some(42)).unwrap();
    assert_eq!(obs.len(), 59);
    let step = env
        .step(&[Action::Dash {
            power: 100.0,
            direction: 0.0,
        }])
        .unwrap();
    assert!(!(step.terminated && step.truncated));
}

#[test]
fn specs_are_known_before_reset_and_observations_stay_inside() {
    for (task, dim) in [
        ("empty-goal", 59),
        ("against-keeper", 68),
        ("2v2", 58 + 9 + 18 + 1),
    ] {
        let env = Env::new(TaskConfig::preset(task).unwrap()).unwrap();
        let spec = env.observation_spec();
        assert_eq!(spec.dim, dim, "{task}");
        assert_eq!(env.obs_dim(), dim);
        let mut env = env;
        let mut r = Seed(3).stream(Stream::Policy, 0);
        let (obs, _) = env.reset(Some(1)).unwrap();
        assert!(spec.contains(obs), "{task}: first obs outside the spec");
        for _ in 0..3000 {
            let a = random_action(&mut r);
            let s = env.step(&[a]).unwrap();
            assert!(
                spec.contains(s.obs),
                "{task}: obs outside the spec: {:?}",
                s.obs
            );
            assert!(!(s.terminated && s.truncated));
            assert!(s.rewards.iter().all(|x| x.is_finite()));
        }
    }
}

#[test]
fn same_seed_same_trajectory_bitwise() {
    let run = |seed| {
        let mut env = Env::new(TaskConfig::preset("against-keeper").unwrap()).unwrap();
        let mut r = Seed(9).stream(Stream::Policy, 0);
        let mut bits = Vec::new();
        env.reset(Some(seed)).unwrap();
        for _ in 0..500 {
            let s = env.step(&[random_action(&mut r)]).unwrap();
            bits.extend(s.obs.iter().map(|v| v.to_bits()));
            bits.push(s.rewards[0].to_bits());
        }
        bits
    };
    assert_eq!(run(5), run(5));
    assert_ne!(run(5), run(6));
}

#[test]
fn hfo_mode_autoresets_with_hidden_steps_and_final_obs() {
    let mut env = Env::new(TaskConfig::preset("empty-goal").unwrap()).unwrap();
    env.reset(Some(2)).unwrap();
    let mut ended = 0;
    for _ in 0..20_000 {
        let s = env.step(&[Action::NoOp]).unwrap();
        if s.terminated || s.truncated {
            assert_eq!(s.info.hidden_steps, 3);
            assert!(s.info.final_obs.is_some());
            assert_eq!(s.info.status, Status::OutOfTime);
            assert!(s.truncated && !s.terminated);
            ended += 1;
            if ended == 3 {
                break;
            }
        }
    }
    assert_eq!(ended, 3);
}

#[test]
fn clean_mode_needs_reset_after_the_end() {
    let mut t = TaskConfig::preset("empty-goal").unwrap();
    t.step_mode = StepMode::Clean;
    let mut env = Env::new(t).unwrap();
    assert!(matches!(
        env.step(&[Action::NoOp]),
        Err(EnvError::NeedsReset)
    ));
    env.reset(Some(1)).unwrap();
    let mut steps = 0;
    loop {
        let s = env.step(&[Action::NoOp]).unwrap();
        steps += 1;
        assert_eq!(s.info.hidden_steps, 0);
        if s.terminated || s.truncated {
            break;
        }
    }
    // untouched limit 100: OUT_OF_TIME on the 102nd analysis after the last touch
    assert!((100..=103).contains(&steps), "{steps}");
    assert!(matches!(
        env.step(&[Action::NoOp]),
        Err(EnvError::NeedsReset)
    ));
    env.reset(None).unwrap();
    assert!(env.step(&[Action::NoOp]).is_ok());
}

#[test]
fn bad_actions_are_typed_errors() {
    let mut env = Env::new(TaskConfig::preset("empty-goal").unwrap()).unwrap();
    env.reset(Some(1)).unwrap();
    assert!(matches!(
        env.step(&[Action::Dash {
            power: f64::NAN,
            direction: 0.0
        }]),
        Err(EnvError::Action(_))
    ));
    assert!(matches!(
        env.step(&[Action::Turn {
            direction: f64::NEG_INFINITY
        }]),
        Err(EnvError::Action(_))
    ));
    assert!(matches!(env.step(&[]), Err(EnvError::ActionCount { .. })));
    // out of range clamps and runs
    assert!(
        env.step(&[Action::Kick {
            power: 1e9,
            direction: -1e9
        }])
        .is_ok()
    );
    let mut bad = TaskConfig::preset("empty-goal").unwrap();
    bad.offense_agents = 0;
    assert!(matches!(Env::new(bad), Err(EnvError::InvalidTask(_))));
}

#[test]
fn chase_scores_nearly_every_empty_goal_episode() {
    let mut env = Env::new(TaskConfig::preset("empty-goal").unwrap()).unwrap();
    let mut p = agents::builtin("chase").unwrap();
    let r = evaluate(&mut env, p.as_mut(), "chase", 300, 11, |_| {}).unwrap();
    assert_eq!(r.episodes, 300);
    assert!(r.success_rate >= 0.95, "{r:?}");
    assert!(
        r.avg_steps_to_goal > 40.0 && r.avg_steps_to_goal < 150.0,
        "{r:?}"
    );
}

#[test]
fn vec_env_is_bit_identical_and_autoresets() {
    let t = TaskConfig::preset("empty-goal").unwrap();
    let run = |threads: usize| {
        let mut v = VecEnv::new(&t, 4, threads).unwrap();
        v.reset(Some(3)).unwrap();
        let mut r = Seed(1).stream(Stream::Policy, 0);
        let mut bits = Vec::new();
        let mut ends = 0;
        for _ in 0..400 {
            let acts: Vec<Action> = (0..4).map(|_| random_action(&mut r)).collect();
            v.step(&acts).unwrap();
            bits.extend(v.obs().iter().map(|x| x.to_bits()));
            ends += end_flags(&v);
        }
        (bits, ends)
    };
    let (a, ends) = run(1);
    assert!(ends > 0);
    assert_eq!(a, run(1).0);
    #[cfg(feature = "parallel")]
    assert_eq!(a, run(2).0);
}

#[test]
fn offense_and_defense_agents_get_their_own_frames_and_rows() {
    let mut t = TaskConfig::preset("1v1").unwrap();
    t.defense_agents = 1; // a defense field player next to the goalie NPC
    let mut env = Env::new(t).unwrap();
    let ids = env.agent_ids().to_vec();
    assert_eq!(ids.len(), 2);
    assert_eq!((ids[0].side, ids[0].unum), (halffield::sim::Side::Left, 11));
    assert_eq!(ids[1].side, halffield::sim::Side::Right);
    assert_ne!(ids[1].unum, 1, "the goalie slot stays with the NPC");
    let dim = env.obs_dim();
    let (obs, _) = env.reset(Some(8)).unwrap();
    assert_eq!(obs.len(), 2 * dim);
    let mut r = Seed(2).stream(Stream::Policy, 0);
    for _ in 0..2000 {
        let a = [random_action(&mut r), random_action(&mut r)];
        let s = env.step(&a).unwrap();
        assert_eq!(s.rewards.len(), 2);
        assert!(
            s.obs
                .iter()
                .all(|v| v.is_finite() && (-1.0..=1.0).contains(v))
        );
    }
}

#[test]
fn mixed_side_high_level_tasks_are_rejected_clearly() {
    // 2 offense vs goalie + 2 (one an agent): offense sees T=1, O=3; defense T=2, O=2.
    let mut t = TaskConfig::preset("2v2").unwrap();
    t.defense_agents = 1;
    t.features = halffield::hfo::FeatureSet::High;
    assert!(matches!(Env::new(t), Err(EnvError::InvalidTask(m)) if m.contains("different sizes")));
}

/// HFO's `--agent-play-goalie`: the defense agent takes unum 1 and is the goalie, the NPCs take
/// field slots; without a defense agent the task is rejected.
#[test]
fn agent_play_goalie_makes_the_defense_agent_the_goalie() {
    let mut t = TaskConfig::preset("1v2").unwrap();
    t.defense_npcs = 1;
    t.defense_agents = 1;
    t.agent_play_goalie = true;
    let mut env = Env::new(t.clone()).unwrap();
    let ids = env.agent_ids().to_vec();
    assert_eq!((ids[1].side, ids[1].unum), (halffield::sim::Side::Right, 1));
    env.reset(Some(3)).unwrap();
    let st = env.state().unwrap();
    let me = st.index_of(ids[1]).unwrap();
    assert!(st.players[me].goalie, "unum 1 is the goalie");
    let npc = st
        .players
        .iter()
        .find(|p| p.id.side == halffield::sim::Side::Right && p.id != ids[1])
        .unwrap();
    assert!(
        !npc.goalie && npc.id.unum == 2,
        "the NPC defender takes unum 2"
    );
    let p = st.players[me].pos;
    assert!(
        (p.x - 52.5).abs() < 1e-9 && p.y.abs() < 1e-9,
        "resetField puts the goalie at the goal centre: {p:?}"
    );
    t.defense_agents = 0;
    assert!(matches!(
        Env::new(t),
        Err(EnvError::InvalidTask(m)) if m.contains("agent_play_goalie")
    ));
}
