//! `halffield._native`: the Rust side of the `halffield` Python package.
//!
//! # How it works
//! 1. Tasks: [`task_json`] builds a [`TaskConfig`] from a preset name (or a task TOML) plus keyword
//!    overrides. The overrides arrive as JSON (Python's `json.dumps` of the keyword arguments) and
//!    are merged key by key into the task's own serde tree before it is deserialised back, so an
//!    unknown key or a wrong type is the serde error of `TaskConfig` (`deny_unknown_fields`), and
//!    the result is validated by [`TaskConfig::validate`]. Every error becomes a
//!    `halffield.HalffieldError` (a `ValueError`) carrying the Rust message.
//! 2. Actions: every env takes, per controlled agent, one integer `kind` and one float row
//!    `params`; [`ActionMode`] says how the pair becomes an HFO [`Action`] (HFO's parameterized
//!    low- or mid-level space, gym-soccer's flat vector raw or scaled from [−1, 1], or a table of
//!    high-level actions). The Python layer maps each Gymnasium space onto that pair.
//! 3. [`NativeEnv`] wraps one [`Env`] with the Agent2D-like scripted players
//!    (`Env::new`) and returns fresh numpy arrays per step (a single env is
//!    dominated by Python anyway).
//! 4. [`NativeVecEnv`] steps N envs without a Python loop: it is the Rust `hfo::VecEnv` (with its
//!    persistent worker threads for `threads > 1`), whose outputs it copies into numpy arrays the
//!    caller owns (in place), with the GIL released while Rust steps. The two autoreset modes are
//!    `VecEnv`'s ([`Autoreset`], the Gymnasium 1.x names):
//!    - `next-step` (Gymnasium's default, `Autoreset::NextStep`): the step that ends an episode
//!      returns its terminal observation; the env's next step ignores its action, resets the env
//!      (`Env::reset(None)`: in HFO step mode the episode HFO already began) and returns the
//!      first observation with reward 0 and both flags false. Bit for bit a loop of single envs
//!      that calls `reset()` after each episode (tests/test_vector.py, and tests/hfo/vec_env.rs
//!      on the Rust side), for any thread count.
//!    - `same-step` (`Autoreset::SameStep`): the ending step returns the next episode's first
//!      observation and the terminal one goes to `final_obs`.
//!
//!    Env `i` of a batch seeded with `root` is seeded `Seed(root).child(Stream::Env, i)` in both
//!    modes (what `hfo::VecEnv::reset` does); [`child_seed`] exposes it for tests.

use halffield::hfo::PRESETS;
use halffield::hfo::spec::{ActionSpec, ObservationSpec};
use halffield::hfo::{Action, Autoreset, Env, EnvError, StepInfo, TaskConfig, VecEnv};
use halffield::seed::{Seed, Stream};
use halffield::sim::Side;
use numpy::{PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2, PyReadwriteArray1};
use numpy::{PyArrayMethods, PyReadwriteArray2, PyUntypedArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::sync::Mutex;

create_exception!(
    halffield,
    HalffieldError,
    PyValueError,
    "An error reported by the halffield library (bad task, option, action or state)."
);

fn err(e: impl std::fmt::Display) -> PyErr {
    HalffieldError::new_err(e.to_string())
}

fn env_err(e: EnvError) -> PyErr {
    err(e)
}

/// Merges `over` into `base` key by key (objects recursively, everything else replaced).
fn merge(base: &mut serde_json::Value, over: serde_json::Value, path: &str) -> Result<(), String> {
    match (base, over) {
        (serde_json::Value::Object(b), serde_json::Value::Object(o)) => {
            for (k, v) in o {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                match b.get_mut(&k) {
                    Some(slot) if slot.is_object() => merge(slot, v, &p)?,
                    Some(slot) => *slot = v,
                    None => {
                        let mut known: Vec<&String> = b.keys().collect();
                        known.sort();
                        let known: Vec<&str> = known.iter().map(|s| s.as_str()).collect();
                        return Err(format!(
                            "unknown task option `{p}` (known here: {})",
                            known.join(", ")
                        ));
                    }
                }
            }
            Ok(())
        }
        (_, v) => Err(format!(
            "task option `{path}` must be a table of options, got {v}"
        )),
    }
}

/// Builds a task: `toml_text` (a whole task) if given, else the preset `name`; then `overrides`.
fn build_task(name: &str, toml_text: Option<&str>, overrides: &str) -> Result<TaskConfig, String> {
    let base = match toml_text {
        Some(t) => TaskConfig::from_toml_str(t).map_err(|e| format!("task TOML: {e}"))?,
        None => TaskConfig::preset(name).ok_or_else(|| {
            format!(
                "unknown task `{name}`: one of {} or NvM (1–10 offense, 0–11 defense players, e.g. 2v2)",
                PRESETS.join(", ")
            )
        })?,
    };
    let over: serde_json::Value =
        serde_json::from_str(overrides).map_err(|e| format!("task options: {e}"))?;
    if over.as_object().is_some_and(|o| o.is_empty()) {
        return Ok(base);
    }
    let mut tree = serde_json::to_value(&base).map_err(|e| e.to_string())?;
    merge(&mut tree, over, "")?;
    let t: TaskConfig = serde_json::from_value(tree).map_err(|e| format!("task options: {e}"))?;
    t.validate().map_err(|e| format!("invalid task: {e}"))?;
    Ok(t)
}

/// The task (preset `name`, or the TOML text) with `overrides_json` applied, as TOML.
#[pyfunction]
#[pyo3(signature = (name, toml_text, overrides_json))]
fn task_toml(name: &str, toml_text: Option<&str>, overrides_json: &str) -> PyResult<String> {
    build_task(name, toml_text, overrides_json)
        .map(|t| t.to_toml())
        .map_err(err)
}

/// The task's fields as JSON (for Python-side introspection).
#[pyfunction]
#[pyo3(signature = (name, toml_text, overrides_json))]
fn task_json(name: &str, toml_text: Option<&str>, overrides_json: &str) -> PyResult<String> {
    let t = build_task(name, toml_text, overrides_json).map_err(err)?;
    serde_json::to_string(&t).map_err(err)
}

/// The named presets (without the `NvM` family).
#[pyfunction]
fn presets() -> Vec<String> {
    PRESETS.iter().map(|s| s.to_string()).collect()
}

/// The seed of env `index` in a batch reset from `root` (`hfo::VecEnv`'s rule).
#[pyfunction]
fn child_seed(root: u64, index: u64) -> u64 {
    Seed(root).child(Stream::Env, index).0
}

/// How (kind, params) becomes an action.
#[derive(Clone, Debug)]
enum ActionMode {
    /// HFO's parameterized space: `kind` picks a choice, `params` is the flat vector of every
    /// choice's parameters (only the chosen one's slots are read).
    Parameterized(ActionSpec),
    /// gym-soccer's `[a, dash_power, dash_dir, turn_dir, kick_power, kick_dir]`, raw values.
    Flat,
    /// The same vector in [−1, 1]⁶, each slot mapped linearly onto its raw range.
    FlatUnit,
    /// `kind` indexes a table of high-level actions, one table per controlled agent (offense and
    /// defense agents have different ones); row `r` of a step uses table `r % agents`.
    Discrete(Vec<Vec<Action>>),
}

/// Raw ranges of gym-soccer's flat action vector.
const FLAT_LOW: [f64; 6] = [0.0, 0.0, -180.0, -180.0, 0.0, -180.0];
const FLAT_HIGH: [f64; 6] = [2.0, 100.0, 180.0, 180.0, 100.0, 180.0];

/// HFO's high-level actions for an agent: offense (MOVE, SHOOT, DRIBBLE, NOOP, PASS to each
/// teammate by uniform number) or defense (MOVE, GO_TO_BALL, REDUCE_ANGLE_TO_GOAL, DEFEND_GOAL,
/// NOOP, MARK_PLAYER for each opponent).
fn discrete_table(task: &TaskConfig, env: &Env, agent: usize) -> (Vec<Action>, Vec<String>) {
    let off_order: [u8; 10] = [11, 7, 8, 9, 10, 6, 3, 2, 4, 5];
    let n_off = task.offense_agents + task.offense_npcs;
    let me = env.agent_ids()[agent];
    let mut acts = Vec::new();
    let mut names = Vec::new();
    let mut push = |a: Action, n: String| {
        acts.push(a);
        names.push(n);
    };
    match me.side {
        Side::Left => {
            push(Action::Move, "MOVE".into());
            push(Action::Shoot, "SHOOT".into());
            push(Action::Dribble, "DRIBBLE".into());
            push(Action::NoOp, "NOOP".into());
            let mut mates: Vec<u8> = off_order[..n_off]
                .iter()
                .copied()
                .filter(|&u| u != me.unum)
                .collect();
            mates.sort_unstable();
            for u in mates {
                push(Action::Pass { unum: u as f64 }, format!("PASS({u})"));
            }
        }
        Side::Right => {
            push(Action::Move, "MOVE".into());
            push(Action::GoToBall, "GO_TO_BALL".into());
            push(Action::ReduceAngleToGoal, "REDUCE_ANGLE_TO_GOAL".into());
            push(Action::DefendGoal, "DEFEND_GOAL".into());
            push(Action::NoOp, "NOOP".into());
            let mut opps: Vec<u8> = off_order[..n_off].to_vec();
            opps.sort_unstable();
            for u in opps {
                push(
                    Action::MarkPlayer { unum: u as f64 },
                    format!("MARK_PLAYER({u})"),
                );
            }
        }
    }
    (acts, names)
}

impl ActionMode {
    fn parse(name: &str, task: &TaskConfig, env: &Env) -> Result<ActionMode, String> {
        Ok(match name {
            "parameterized" => ActionMode::Parameterized(ActionSpec::hfo_low_level()),
            "parameterized-mid" => ActionMode::Parameterized(ActionSpec::hfo_mid_level()),
            "flat" => ActionMode::Flat,
            "flat-unit" => ActionMode::FlatUnit,
            "discrete" => ActionMode::Discrete(
                (0..env.agent_ids().len())
                    .map(|k| discrete_table(task, env, k).0)
                    .collect(),
            ),
            other => {
                return Err(format!(
                    "unknown action_space `{other}`: one of parameterized, parameterized-mid, flat, flat-unit, discrete"
                ));
            }
        })
    }

    /// Number of float parameters per agent row.
    fn param_width(&self) -> usize {
        match self {
            ActionMode::Parameterized(s) => s.param_len(),
            ActionMode::Flat | ActionMode::FlatUnit => 6,
            ActionMode::Discrete(_) => 0,
        }
    }

    fn decode(&self, row: usize, kind: i64, params: &[f64]) -> Result<Action, String> {
        match self {
            ActionMode::Parameterized(s) => usize::try_from(kind)
                .ok()
                .and_then(|k| s.decode(k, params))
                .ok_or_else(|| {
                    format!(
                        "action kind {kind} is out of range (0..{})",
                        s.choices.len()
                    )
                }),
            ActionMode::Flat => ActionSpec::decode_gym_soccer(params)
                .ok_or_else(|| format!("flat action {params:?}: the action type must be finite")),
            ActionMode::FlatUnit => {
                let mut raw = [0.0; 6];
                for (i, r) in raw.iter_mut().enumerate() {
                    let x = params.get(i).copied().unwrap_or(0.0);
                    if !x.is_finite() {
                        return Err(format!("flat action slot {i} is {x} (must be finite)"));
                    }
                    let x = x.clamp(-1.0, 1.0);
                    *r = FLAT_LOW[i] + (x + 1.0) / 2.0 * (FLAT_HIGH[i] - FLAT_LOW[i]);
                }
                ActionSpec::decode_gym_soccer(&raw).ok_or_else(|| "bad flat action".to_string())
            }
            ActionMode::Discrete(tables) => {
                let t = &tables[row % tables.len()];
                usize::try_from(kind)
                    .ok()
                    .and_then(|k| t.get(k).copied())
                    .ok_or_else(|| format!("action {kind} is out of range (0..{})", t.len()))
            }
        }
    }
}

/// Decodes `rows` agent actions into `out`.
fn decode_rows(
    mode: &ActionMode,
    kinds: &PyReadonlyArray1<'_, i64>,
    params: &PyReadonlyArray2<'_, f64>,
    rows: usize,
    out: &mut Vec<Action>,
) -> PyResult<()> {
    let k = kinds.as_slice().map_err(err)?;
    let shape = params.shape();
    let w = mode.param_width();
    if k.len() != rows || shape[0] != rows || shape[1] < w {
        return Err(err(format!(
            "expected {rows} actions: kinds of shape ({rows},) and params of shape ({rows}, {w}), got {:?} and {:?}",
            kinds.shape(),
            shape
        )));
    }
    let p = params.as_array();
    out.clear();
    let mut row = Vec::with_capacity(shape[1]);
    for (i, &kind) in k.iter().enumerate() {
        row.clear();
        row.extend(p.row(i).iter().copied());
        out.push(mode.decode(i, kind, &row).map_err(err)?);
    }
    Ok(())
}

fn terms_dict<'py>(py: Python<'py>, info: &StepInfo) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for t in &info.reward_terms {
        let d = PyDict::new(py);
        d.set_item("move_to_ball", t.move_to_ball)?;
        d.set_item("kickable_bonus", t.kickable_bonus)?;
        d.set_item("kick_to_goal", t.kick_to_goal)?;
        d.set_item("end_of_trial", t.end_of_trial)?;
        d.set_item("total", t.total)?;
        list.append(d)?;
    }
    Ok(list)
}

fn status_code(s: halffield::hfo::Status) -> i8 {
    halffield::hfo::Status::ALL
        .iter()
        .position(|x| *x == s)
        .unwrap_or(0) as i8
}

fn info_dict<'py>(py: Python<'py>, info: &StepInfo, dim: usize) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("status", status_code(info.status))?;
    d.set_item("status_name", info.status.hfo_name())?;
    d.set_item("success", info.success)?;
    d.set_item("cycle", info.cycle)?;
    // Not `episode`: SB3's Monitor and Gymnasium's RecordEpisodeStatistics own that key.
    d.set_item("episode_index", info.episode)?;
    d.set_item("episode_steps", info.episode_steps)?;
    d.set_item("hidden_steps", info.hidden_steps)?;
    d.set_item("last_action_ok", info.last_action_ok.clone())?;
    d.set_item("reward_terms", terms_dict(py, info)?)?;
    match &info.final_obs {
        Some(f) => {
            let rows = f.len() / dim.max(1);
            let a = PyArray1::from_slice(py, f).reshape([rows, dim])?;
            d.set_item("final_obs", a)?;
        }
        None => d.set_item("final_obs", py.None())?,
    }
    Ok(d)
}

/// A value only ever reached through `&mut` (so no lock is taken): the `Mutex` only makes the
/// pyclass `Sync` (PyO3 requires it; an `Env`'s scripted players are `Send`, not `Sync`).
struct Excl<T>(Mutex<T>);

impl<T> Excl<T> {
    fn new(v: T) -> Self {
        Excl(Mutex::new(v))
    }
    fn get(&mut self) -> &mut T {
        self.0.get_mut().unwrap_or_else(|p| p.into_inner())
    }
    fn with<R>(&self, f: impl FnOnce(&T) -> R) -> R {
        let g = self.0.lock().unwrap_or_else(|p| p.into_inner());
        f(&g)
    }
}

/// One HFO env with the Agent2D-like scripted players.
#[pyclass(module = "halffield._native")]
struct NativeEnv {
    env: Excl<Env>,
    mode: ActionMode,
    actions: Vec<Action>,
}

#[pymethods]
impl NativeEnv {
    #[new]
    #[pyo3(signature = (task_toml, action_space))]
    fn new(task_toml: &str, action_space: &str) -> PyResult<Self> {
        let task = TaskConfig::from_toml_str(task_toml).map_err(err)?;
        let env = Env::new(task.clone()).map_err(env_err)?;
        let mode = ActionMode::parse(action_space, &task, &env).map_err(err)?;
        Ok(NativeEnv {
            env: Excl::new(env),
            mode,
            actions: Vec::new(),
        })
    }

    /// Controlled agents as (side, unum), side "left" (offense) or "right" (defense).
    fn agent_ids(&self) -> Vec<(String, u8)> {
        self.env.with(agent_ids)
    }

    fn obs_dim(&self) -> usize {
        self.env.with(|e| e.obs_dim())
    }

    /// (low, high) of every observation value.
    fn obs_bounds(&self) -> (f32, f32) {
        let s: ObservationSpec = self.env.with(|e| e.observation_spec());
        (s.low, s.high)
    }

    /// The parameterized space: [(choice name, [(param name, low, high)])].
    fn param_spec(&self) -> Vec<ChoiceSpec> {
        match &self.mode {
            ActionMode::Parameterized(s) => spec_list(s),
            _ => Vec::new(),
        }
    }

    /// Names of agent `agent`'s discrete actions (the `discrete` space).
    #[pyo3(signature = (agent=0))]
    fn discrete_names(&self, agent: usize) -> PyResult<Vec<String>> {
        self.env.with(|e| {
            if agent >= e.agent_ids().len() {
                return Err(err(format!("no agent {agent}")));
            }
            Ok(discrete_table(e.task(), e, agent).1)
        })
    }

    fn param_width(&self) -> usize {
        self.mode.param_width()
    }

    /// Starts an episode; returns (obs `[agents, dim]`, info).
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(Bound<'py, PyArray2<f32>>, Bound<'py, PyDict>)> {
        let env = self.env.get();
        let dim = env.obs_dim();
        let (obs, info) = env.reset(seed).map_err(env_err)?;
        let rows = obs.len() / dim.max(1);
        let o = PyArray1::from_slice(py, obs).reshape([rows, dim])?;
        Ok((o, info_dict(py, info, dim)?))
    }

    /// One step; returns (obs, rewards, terminated, truncated, info).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        kinds: PyReadonlyArray1<'py, i64>,
        params: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f32>>,
        bool,
        bool,
        Bound<'py, PyDict>,
    )> {
        let env = self.env.get();
        let rows = env.agent_ids().len();
        decode_rows(&self.mode, &kinds, &params, rows, &mut self.actions)?;
        let dim = env.obs_dim();
        let s = env.step(&self.actions).map_err(env_err)?;
        let o = PyArray1::from_slice(py, s.obs).reshape([rows, dim])?;
        let r = PyArray1::from_slice(py, s.rewards);
        Ok((o, r, s.terminated, s.truncated, info_dict(py, s.info, dim)?))
    }

    /// The current state as an RGB frame `[height, width, 3]` (the wgpu renderer).
    fn render<'py>(
        &self,
        py: Python<'py>,
        width: u32,
        height: u32,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let state = self
            .env
            .with(|e| e.state().cloned())
            .ok_or_else(|| err("nothing to render before the first reset()"))?;
        let frame = py
            .detach(|| halffield::render::render_state(&state, width, height))
            .map_err(err)?;
        let (w, h) = (frame.width as usize, frame.height as usize);
        let mut rgb = Vec::with_capacity(w * h * 3);
        for px in frame.rgba.chunks_exact(4) {
            rgb.extend_from_slice(&px[..3]);
        }
        PyArray1::from_vec(py, rgb).reshape([h, w, 3])
    }
}

fn agent_ids(env: &Env) -> Vec<(String, u8)> {
    env.agent_ids()
        .iter()
        .map(|id| {
            let side = match id.side {
                Side::Left => "left",
                Side::Right => "right",
            };
            (side.to_string(), id.unum)
        })
        .collect()
}

fn spec_list(s: &ActionSpec) -> Vec<ChoiceSpec> {
    s.choices
        .iter()
        .map(|c| {
            (
                c.name.clone(),
                c.params
                    .iter()
                    .map(|p| (p.name.clone(), p.low, p.high))
                    .collect(),
            )
        })
        .collect()
}

/// One parameterized choice: (HFO name, [(parameter name, low, high)]).
type ChoiceSpec = (String, Vec<(String, f64, f64)>);

/// The output slices of one batch step (row-major, `ope` observation values per env).
struct OutBufs<'a> {
    obs: &'a mut [f32],
    rew: &'a mut [f32],
    term: &'a mut [bool],
    trunc: &'a mut [bool],
    status: &'a mut [i8],
    success: &'a mut [bool],
    final_obs: &'a mut [f32],
}

/// N envs stepped together (see the module docs for the autoreset modes).
#[pyclass(module = "halffield._native")]
struct NativeVecEnv {
    venv: Excl<VecEnv>,
    mode: ActionMode,
    actions: Vec<Action>,
    n: usize,
    agents: usize,
    dim: usize,
}

#[pymethods]
impl NativeVecEnv {
    #[new]
    #[pyo3(signature = (task_toml, action_space, num_envs, autoreset_mode, threads=1))]
    fn new(
        task_toml: &str,
        action_space: &str,
        num_envs: usize,
        autoreset_mode: &str,
        threads: usize,
    ) -> PyResult<Self> {
        if num_envs == 0 {
            return Err(err("num_envs must be at least 1"));
        }
        if threads == 0 {
            return Err(err("threads must be at least 1"));
        }
        let task = TaskConfig::from_toml_str(task_toml).map_err(err)?;
        let autoreset = match autoreset_mode {
            "next-step" => Autoreset::NextStep,
            "same-step" => Autoreset::SameStep,
            other => {
                return Err(err(format!(
                    "unknown autoreset_mode `{other}`: next-step or same-step"
                )));
            }
        };
        let venv = VecEnv::new(&task, num_envs, threads)
            .map_err(env_err)?
            .with_autoreset(autoreset);
        let probe = venv.env(0);
        let mode = ActionMode::parse(action_space, &task, probe).map_err(err)?;
        let agents = probe.agent_ids().len();
        let dim = probe.obs_dim();
        Ok(NativeVecEnv {
            venv: Excl::new(venv),
            mode,
            actions: Vec::new(),
            n: num_envs,
            agents,
            dim,
        })
    }

    fn obs_dim(&self) -> usize {
        self.dim
    }

    fn agents(&self) -> usize {
        self.agents
    }

    fn threads(&self) -> usize {
        self.venv.with(|v| v.threads())
    }

    /// Resets env `i` from `child_seed(seed, i)`, writing `obs` `[n, agents·dim]`.
    fn reset(
        &mut self,
        py: Python<'_>,
        seed: u64,
        mut obs: PyReadwriteArray2<'_, f32>,
        mut status: PyReadwriteArray1<'_, i8>,
    ) -> PyResult<()> {
        let ope = self.agents * self.dim;
        check_shape("obs", obs.shape(), &[self.n, ope])?;
        check_shape("status", status.shape(), &[self.n])?;
        let obs = obs.as_slice_mut().map_err(err)?;
        let status = status.as_slice_mut().map_err(err)?;
        let v = self.venv.get();
        py.detach(|| -> Result<(), EnvError> {
            let o = v.reset(Some(seed))?;
            obs.copy_from_slice(o);
            for (s, info) in status.iter_mut().zip(v.infos()) {
                *s = status_code(info.status);
            }
            Ok(())
        })
        .map_err(env_err)
    }

    /// Steps every env with `kinds` `[n·agents]` and `params` `[n·agents, width]`, writing the
    /// outputs in place. In `same-step` mode `final_obs[i]` gets env `i`'s terminal observation
    /// when its episode ended (other rows are left alone).
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        py: Python<'_>,
        kinds: PyReadonlyArray1<'_, i64>,
        params: PyReadonlyArray2<'_, f64>,
        mut obs: PyReadwriteArray2<'_, f32>,
        mut rewards: PyReadwriteArray2<'_, f32>,
        mut terminated: PyReadwriteArray1<'_, bool>,
        mut truncated: PyReadwriteArray1<'_, bool>,
        mut status: PyReadwriteArray1<'_, i8>,
        mut success: PyReadwriteArray1<'_, bool>,
        mut final_obs: PyReadwriteArray2<'_, f32>,
    ) -> PyResult<()> {
        let (n, a) = (self.n, self.agents);
        let ope = a * self.dim;
        decode_rows(&self.mode, &kinds, &params, n * a, &mut self.actions)?;
        check_shape("obs", obs.shape(), &[n, ope])?;
        check_shape("rewards", rewards.shape(), &[n, a])?;
        check_shape("terminated", terminated.shape(), &[n])?;
        check_shape("truncated", truncated.shape(), &[n])?;
        check_shape("status", status.shape(), &[n])?;
        check_shape("success", success.shape(), &[n])?;
        check_shape("final_obs", final_obs.shape(), &[n, ope])?;
        let out = OutBufs {
            obs: obs.as_slice_mut().map_err(err)?,
            rew: rewards.as_slice_mut().map_err(err)?,
            term: terminated.as_slice_mut().map_err(err)?,
            trunc: truncated.as_slice_mut().map_err(err)?,
            status: status.as_slice_mut().map_err(err)?,
            success: success.as_slice_mut().map_err(err)?,
            final_obs: final_obs.as_slice_mut().map_err(err)?,
        };
        let actions = &self.actions;
        let v = self.venv.get();
        py.detach(move || -> Result<(), EnvError> {
            // On an error every other env is still stepped and the failing env's outputs keep
            // their previous values (`VecEnv`'s rule), so the copies are made either way.
            let r = v.step(actions);
            out.obs.copy_from_slice(v.obs());
            out.rew.copy_from_slice(v.rewards());
            out.term.copy_from_slice(v.terminated());
            out.trunc.copy_from_slice(v.truncated());
            let same_step = v.autoreset() == Autoreset::SameStep;
            for (i, info) in v.infos().iter().enumerate() {
                out.status[i] = status_code(info.status);
                out.success[i] = info.success;
                if same_step && let Some(f) = &info.final_obs {
                    out.final_obs[i * ope..(i + 1) * ope].copy_from_slice(f);
                }
            }
            r
        })
        .map_err(env_err)
    }
}

fn check_shape(name: &str, got: &[usize], want: &[usize]) -> PyResult<()> {
    if got != want {
        return Err(err(format!(
            "buffer `{name}` has shape {got:?}, expected {want:?}"
        )));
    }
    Ok(())
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("HalffieldError", m.py().get_type::<HalffieldError>())?;
    m.add_function(wrap_pyfunction!(task_toml, m)?)?;
    m.add_function(wrap_pyfunction!(task_json, m)?)?;
    m.add_function(wrap_pyfunction!(presets, m)?)?;
    m.add_function(wrap_pyfunction!(child_seed, m)?)?;
    m.add_class::<NativeEnv>()?;
    m.add_class::<NativeVecEnv>()?;
    Ok(())
}
