//! `Env::snapshot` / `VecEnv::restore` (issue 16, exact resume of training): a snapshot taken
//! mid-episode, sent through JSON (as a checkpoint stores it) and restored into fresh envs on
//! another thread count continues bit for bit (observations, rewards, flags, episode counters)
//! with every kind of scripted player, perceiving (`fullstate = false`) or not, in both step modes,
//! across episode ends.

use crate::common::{end_flags, random_action};
use halffield::hfo::{EnvSnapshot, StepMode, TaskConfig, VecEnv};
use halffield::seed::{Seed, Stream};

fn tasks() -> Vec<TaskConfig> {
    let mut out = Vec::new();
    for (name, fullstate, mode) in [
        ("against-keeper", false, StepMode::Hfo),
        ("against-keeper", true, StepMode::Clean),
        ("2v2", false, StepMode::Hfo),
        ("2v2", true, StepMode::Hfo),
    ] {
        let mut t = TaskConfig::preset(name).unwrap();
        t.fullstate = fullstate;
        t.step_mode = mode;
        // Short trials, so that the 120 steps cross several episode ends.
        t.sim.hfo.max_trial_time = 30;
        out.push(t);
    }
    out
}

/// Bit patterns of everything a step returns: observations, rewards, terminated, truncated,
/// episode counters.
type Outputs = (Vec<u32>, Vec<u32>, Vec<bool>, Vec<bool>, Vec<u64>);

fn outputs(v: &VecEnv) -> Outputs {
    (
        v.obs().iter().map(|x| x.to_bits()).collect(),
        v.rewards().iter().map(|x| x.to_bits()).collect(),
        v.terminated().to_vec(),
        v.truncated().to_vec(),
        v.infos().iter().map(|i| i.episode).collect(),
    )
}

#[test]
fn a_snapshot_through_json_continues_bit_for_bit_on_any_thread_count() {
    let threads = if cfg!(feature = "parallel") { 2 } else { 1 };
    for task in tasks() {
        let n = 3;
        let mut a = VecEnv::new(&task, n, 1).unwrap();
        a.reset(Some(7)).unwrap();
        let agents = a.env(0).agent_ids().len();
        let mut rng = Seed(3).stream(Stream::Policy, 0);
        let acts = |r: &mut halffield::seed::Rng| -> Vec<_> {
            (0..n * agents).map(|_| random_action(r)).collect()
        };
        for _ in 0..45 {
            a.step(&acts(&mut rng)).unwrap();
        }
        let json = serde_json::to_string(&a.snapshot().unwrap()).unwrap();
        let snaps: Vec<EnvSnapshot> = serde_json::from_str(&json).unwrap();
        let mut b = VecEnv::new(&task, n, threads).unwrap();
        let obs = b.restore(&snaps).unwrap().to_vec();
        assert_eq!(
            obs.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            a.obs().iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            "{}: restored observation",
            task.name
        );
        let mut ends = 0;
        for step in 0..120 {
            let act = acts(&mut rng);
            a.step(&act).unwrap();
            b.step(&act).unwrap();
            ends += end_flags(&a);
            assert_eq!(
                outputs(&a),
                outputs(&b),
                "{} (fullstate {}): step {step} after the restore",
                task.name,
                task.fullstate
            );
        }
        assert!(ends > 0, "{}: no episode ended", task.name);
    }
}

#[test]
fn a_snapshot_of_another_task_is_a_clear_error() {
    let t1 = TaskConfig::preset("against-keeper").unwrap();
    let t2 = TaskConfig::preset("2v2").unwrap();
    let mut a = VecEnv::new(&t1, 2, 1).unwrap();
    a.reset(Some(1)).unwrap();
    let snaps = a.snapshot().unwrap();
    let mut b = VecEnv::new(&t2, 2, 1).unwrap();
    let e = b.restore(&snaps).unwrap_err().to_string();
    assert!(e.contains("env snapshot"), "{e}");
    let e = b.restore(&snaps[..1]).unwrap_err().to_string();
    assert!(e.contains("1 env snapshots for 2 envs"), "{e}");
}
