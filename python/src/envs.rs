//! The robots (HalfCheetah, Ant, Hopper as PyBullet 3.2.7 defines them, on rapier3d) for the
//! Python package: one env ([`Env`]) and N envs stepped inside Rust with the GIL released
//! ([`VecEnv`]). `adapref.envs` wraps them as `gymnasium.Env` and `gymnasium.vector.VectorEnv`.

use adapref::envs::{Env as _, EnvError, EnvName, Locomotion, RewardTerms, Sim, make_on};
use numpy::{
    PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use rayon::prelude::*;

fn task(name: &str) -> PyResult<EnvName> {
    adapref::ident::parse::<EnvName>(name).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// The simulator model by name (`None`: the current one, [`Sim::default`]).
fn sim(name: Option<&str>) -> PyResult<Sim> {
    name.map_or(Ok(Sim::default()), |n| {
        adapref::ident::parse::<Sim>(n).map_err(|e| PyValueError::new_err(e.to_string()))
    })
}

/// A wrong or non-finite action is a `ValueError`; a step after the episode ended a `RuntimeError`
/// (`adapref.envs` raises it as gymnasium's `ResetNeeded`).
fn env_error(e: EnvError) -> PyErr {
    match e {
        EnvError::EpisodeOver => PyRuntimeError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

fn terms_tuple(t: &RewardTerms) -> (f64, f64, f64, f64) {
    (t.alive, t.progress, t.electricity, t.joints_at_limit)
}

fn f32s(v: &[f64]) -> Vec<f32> {
    v.iter().map(|&x| x as f32).collect()
}

/// One robot.
#[pyclass(module = "adapref._native")]
pub struct Env {
    env: Locomotion,
    name: EnvName,
    sim: Sim,
    /// Steps since the last reset (the render's label).
    t: usize,
}

#[pymethods]
impl Env {
    /// `sim` names the simulator model (a run's `ppo.sim`; default the current one).
    #[new]
    #[pyo3(signature = (task_name, sim=None))]
    fn new(task_name: &str, sim: Option<&str>) -> PyResult<Self> {
        let name = task(task_name)?;
        let sim = self::sim(sim)?;
        Ok(Env { env: make_on(name, sim), name, sim, t: 0 })
    }

    #[getter]
    fn task(&self) -> &'static str {
        self.name.as_str()
    }
    /// The simulator model's name.
    #[getter]
    fn sim(&self) -> &'static str {
        self.sim.as_str()
    }
    #[getter]
    fn obs_dim(&self) -> usize {
        self.env.spec().obs_dim
    }
    #[getter]
    fn act_dim(&self) -> usize {
        self.env.spec().act_dim
    }

    /// Starts an episode: `seed` reseeds the reset noise, `None` continues its stream (a new env
    /// starts from seed 0). Returns the observation (float32).
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> Bound<'py, PyArray1<f32>> {
        self.t = 0;
        PyArray1::from_vec(py, f32s(&self.env.reset(seed)))
    }

    /// One step under `action` (float64, length act_dim; entries beyond ±1 are clipped to the
    /// torque limit, as PyBullet does, but count in the electricity cost). Returns
    /// `(obs, reward, terminated, truncated, (alive, progress, electricity, joints_at_limit), diverged)`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, f64, bool, bool, (f64, f64, f64, f64), bool)> {
        let a = action.as_array().to_vec();
        let s = py.detach(|| self.env.step(&a)).map_err(env_error)?;
        self.t += 1;
        Ok((
            PyArray1::from_vec(py, f32s(&s.obs)),
            s.reward,
            s.terminated,
            s.truncated,
            terms_tuple(&s.terms),
            s.diverged,
        ))
    }

    /// The side view as an RGB image, `(320, 480, 3)` uint8.
    fn render<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let (rgb, (h, w)) =
            adapref::figures::render_rgb(&self.env, self.t).map_err(PyRuntimeError::new_err)?;
        Ok(PyArray1::from_vec(py, rgb).reshape([h, w, 3])?)
    }
}

/// N robots of one task, stepped together on a pool of threads with the GIL released.
///
/// Auto-reset is gymnasium's "next step": the step after a sub-env's episode ends resets it
/// (continuing its seed stream) and ignores its action, returning the first observation with
/// reward 0, `terminated` and `truncated` false and zero reward terms.
#[pyclass(module = "adapref._native")]
pub struct VecEnv {
    envs: Vec<Locomotion>,
    /// The sub-env's episode ended at the last step: the next step resets it.
    ended: Vec<bool>,
    pool: rayon::ThreadPool,
    name: EnvName,
}

/// What one sub-env's step produced.
struct Out {
    obs: Vec<f64>,
    reward: f64,
    terminated: bool,
    truncated: bool,
    terms: RewardTerms,
}

#[pymethods]
impl VecEnv {
    /// `threads` defaults to the smaller of `num_envs` and the machine's cores; `sim` names the
    /// simulator model (default the current one).
    #[new]
    #[pyo3(signature = (task_name, num_envs, threads=None, sim=None))]
    fn new(task_name: &str, num_envs: usize, threads: Option<usize>, sim: Option<&str>) -> PyResult<Self> {
        let name = task(task_name)?;
        let model = self::sim(sim)?;
        if num_envs == 0 {
            return Err(PyValueError::new_err("num_envs = 0; expected at least 1"));
        }
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let threads = threads.unwrap_or_else(|| num_envs.min(cores));
        if threads == 0 {
            return Err(PyValueError::new_err("threads = 0; expected at least 1"));
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| PyRuntimeError::new_err(format!("starting {threads} threads: {e}")))?;
        Ok(VecEnv {
            envs: (0..num_envs).map(|_| make_on(name, model)).collect(),
            ended: vec![false; num_envs],
            pool,
            name,
        })
    }

    #[getter]
    fn task(&self) -> &'static str {
        self.name.as_str()
    }
    #[getter]
    fn num_envs(&self) -> usize {
        self.envs.len()
    }
    #[getter]
    fn obs_dim(&self) -> usize {
        self.envs[0].spec().obs_dim
    }
    #[getter]
    fn act_dim(&self) -> usize {
        self.envs[0].spec().act_dim
    }
    #[getter]
    fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// Resets every sub-env, sub-env i with `seeds[i]` (None continues its stream). Returns the
    /// observations, `(num_envs, obs_dim)` float32.
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seeds: Vec<Option<u64>>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        if seeds.len() != self.envs.len() {
            return Err(PyValueError::new_err(format!(
                "{} seeds for {} sub-envs; expected one per sub-env",
                seeds.len(),
                self.envs.len()
            )));
        }
        let obs: Vec<Vec<f64>> = self.envs.iter_mut().zip(&seeds).map(|(e, &s)| e.reset(s)).collect();
        self.ended.iter_mut().for_each(|e| *e = false);
        let dim = obs[0].len();
        Ok(PyArray1::from_vec(py, obs.iter().flat_map(|o| f32s(o)).collect())
            .reshape([self.envs.len(), dim])?)
    }

    /// Steps every sub-env under its row of `actions` (`(num_envs, act_dim)` float64). Returns
    /// `(obs, rewards, terminated, truncated, terms)`: `(N, obs_dim)` float32, `(N,)` float64,
    /// `(N,)` bool twice, `(N, 4)` float64 (alive, progress, electricity, joints_at_limit).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray2<f64>>,
    )> {
        let n = self.envs.len();
        let act_dim = self.envs[0].spec().act_dim;
        let shape = actions.shape();
        if shape != [n, act_dim] {
            return Err(PyValueError::new_err(format!(
                "actions have shape {shape:?}; {} with {n} sub-envs expects ({n}, {act_dim})",
                self.name.as_str()
            )));
        }
        let a: Vec<f64> = actions.as_array().iter().copied().collect();
        if let Some(i) = a.iter().position(|x| !x.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "actions[{}, {}] = {} is not finite",
                i / act_dim,
                i % act_dim,
                a[i]
            )));
        }
        let (envs, ended, pool) = (&mut self.envs, &mut self.ended, &self.pool);
        let outs: Vec<Result<Out, EnvError>> = py.detach(|| {
            pool.install(|| {
                envs.par_iter_mut()
                    .zip(ended.par_iter_mut())
                    .zip(a.par_chunks(act_dim))
                    .map(|((env, ended), action)| {
                        if *ended {
                            *ended = false;
                            let obs = env.reset(None);
                            return Ok(Out {
                                obs,
                                reward: 0.0,
                                terminated: false,
                                truncated: false,
                                terms: RewardTerms::default(),
                            });
                        }
                        let s = env.step(action)?;
                        *ended = s.terminated || s.truncated;
                        Ok(Out {
                            obs: s.obs,
                            reward: s.reward,
                            terminated: s.terminated,
                            truncated: s.truncated,
                            terms: s.terms,
                        })
                    })
                    .collect()
            })
        });
        let outs = outs.into_iter().collect::<Result<Vec<Out>, _>>().map_err(env_error)?;
        let dim = outs[0].obs.len();
        let obs =
            PyArray1::from_vec(py, outs.iter().flat_map(|o| f32s(&o.obs)).collect()).reshape([n, dim])?;
        let terms: Vec<f64> = outs
            .iter()
            .flat_map(|o| {
                let (a, p, e, j) = terms_tuple(&o.terms);
                [a, p, e, j]
            })
            .collect();
        Ok((
            obs,
            PyArray1::from_vec(py, outs.iter().map(|o| o.reward).collect()),
            PyArray1::from_vec(py, outs.iter().map(|o| o.terminated).collect()),
            PyArray1::from_vec(py, outs.iter().map(|o| o.truncated).collect()),
            PyArray1::from_vec(py, terms).reshape([n, 4])?,
        ))
    }
}
