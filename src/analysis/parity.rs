//! The parity study's frames: our robots against PyBullet's recorded runs
//! ([`crate::envs::parity`]), and PPO's learning on both stacks (SB3 on PyBullet, SB3 on our
//! envs, adapref) from the runs under one folder.

use std::collections::BTreeMap;

use polars::prelude::*;

use crate::envs::parity::Parity;
use crate::store::StoreError;

/// The long frame `env, quantity, pybullet, adapref, ratio` of every [`Parity::rows`].
pub fn parity_frame(parity: &[Parity]) -> DataFrame {
    let rows: Vec<_> = parity.iter().flat_map(|p| p.rows()).collect();
    let env: Vec<&str> = rows.iter().map(|r| r.env.as_str()).collect();
    let q: Vec<&str> = rows.iter().map(|r| r.quantity.as_str()).collect();
    let p: Vec<f64> = rows.iter().map(|r| r.pybullet).collect();
    let a: Vec<f64> = rows.iter().map(|r| r.adapref).collect();
    let ratio: Vec<f64> = rows.iter().map(|r| r.adapref / r.pybullet).collect();
    df!("env" => env, "quantity" => q, "pybullet" => p, "adapref" => a, "ratio" => ratio)
        .expect("equal lengths")
}

/// Learning on the true reward side by side (issue 12): the finished `<dir>/adapref-<env>-s<seed>/`
/// runs (`adapref ppo`), `<dir>/sb3-pybullet-<env>-s<seed>.json` (`benches/pybullet/sb3_pybullet.py`) and
/// `<dir>/sb3-adapref-<env>-s<seed>.json` (the same script with `ENGINE=adapref`: SB3 on our env)
/// as one long frame `stack, env, seed, timesteps, mean_return`.
///
/// # Errors
/// [`StoreError`] when a file cannot be read or parsed.
pub fn learning_frame(dir: &std::path::Path) -> Result<DataFrame, StoreError> {
    let (mut stack, mut env, mut seed, mut t, mut r) = (vec![], vec![], vec![], vec![], vec![]);
    let mut push = |s: &str, e: &str, k: u64, ts: f64, ret: f64| {
        stack.push(s.to_string());
        env.push(e.to_string());
        seed.push(k);
        t.push(ts);
        r.push(ret);
    };
    let name_of = |p: &std::path::Path, prefix: &str, suffix: &str| -> Option<(String, u64)> {
        let n = p.file_name()?.to_str()?.strip_prefix(prefix)?.strip_suffix(suffix)?.to_string();
        let (e, s) = n.rsplit_once("-s")?;
        Some((e.to_string(), s.parse().ok()?))
    };
    let ours = super::ppo_curves_frame(dir)?;
    let pol = |source| StoreError::Polars { path: dir.to_path_buf(), source };
    let envs = crate::store::str_column(&ours, "env").map_err(pol)?;
    let seeds: Vec<u64> =
        ours.column("seed").and_then(|c| Ok(c.u64()?.into_no_null_iter().collect())).map_err(pol)?;
    let ts = crate::store::f64_column(&ours, "timesteps").map_err(pol)?;
    let rs = crate::store::f64_column(&ours, "mean_return").map_err(pol)?;
    for i in 0..ts.len() {
        if let Some(e) = envs[i].strip_prefix("adapref-") {
            push("adapref", e, seeds[i], ts[i], rs[i]);
        }
    }
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .map_err(|source| StoreError::Io { path: dir.to_path_buf(), source })?
        .filter_map(|x| x.ok().map(|x| x.path()))
        .collect();
    files.sort();
    for f in files {
        let (label, (e, k)) =
            match (name_of(&f, "sb3-pybullet-", ".json"), name_of(&f, "sb3-adapref-", ".json")) {
                (Some(x), _) => ("SB3 on PyBullet", x),
                (None, Some(x)) => ("SB3 on adapref", x),
                (None, None) => continue,
            };
        let text =
            std::fs::read_to_string(&f).map_err(|source| StoreError::Io { path: f.clone(), source })?;
        let v: serde_json::Value = serde_json::from_str(&text)
            .map_err(|err| StoreError::Io { path: f.clone(), source: std::io::Error::other(err) })?;
        for row in v["evaluations"].as_array().into_iter().flatten() {
            if let (Some(a), Some(b)) = (row["timesteps"].as_f64(), row["mean_return"].as_f64()) {
                push(label, &e, k, a, b);
            }
        }
    }
    Ok(df!("stack" => stack, "env" => env, "seed" => seed, "timesteps" => t, "mean_return" => r)
        .expect("equal lengths"))
}

/// The runs of a [`learning_frame`]: (env, stack) → seed → [(timesteps, mean return)].
pub type Runs = BTreeMap<(String, String), BTreeMap<u64, Vec<(f64, f64)>>>;

pub fn learning_runs(df: &DataFrame) -> PolarsResult<Runs> {
    let (stack, env) = (crate::store::str_column(df, "stack")?, crate::store::str_column(df, "env")?);
    let seed: Vec<u64> = df.column("seed")?.u64()?.into_no_null_iter().collect();
    let t = crate::store::f64_column(df, "timesteps")?;
    let r = crate::store::f64_column(df, "mean_return")?;
    let mut runs = Runs::new();
    for i in 0..t.len() {
        runs.entry((env[i].clone(), stack[i].clone()))
            .or_default()
            .entry(seed[i])
            .or_default()
            .push((t[i], r[i]));
    }
    Ok(runs)
}

/// The seed-mean curve: at each evaluation time, the mean over the seeds evaluated then and
/// how many they were.
pub fn seed_mean(seeds: &BTreeMap<u64, Vec<(f64, f64)>>) -> Vec<(f64, f64, usize)> {
    let mut by_t: BTreeMap<u64, Vec<f64>> = BTreeMap::new();
    for &(t, r) in seeds.values().flatten() {
        by_t.entry(t as u64).or_default().push(r);
    }
    by_t.into_iter().map(|(t, v)| (t as f64, v.iter().sum::<f64>() / v.len() as f64, v.len())).collect()
}
