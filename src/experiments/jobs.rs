//! Jobs: one run directory with its `config.toml` and its typed spec (`job.toml`: which trainer
//! runs it) written, executed by the binary's one entry point for jobs (`adapref job
//! <dir>/job.toml`) in a child process, and a local pool that runs them a few at a time. Nothing
//! here spells a training command's flags: the executor reads the spec and the config. A finished job has its completion marker
//! ([`crate::store::is_done`]) and is never planned again; an interrupted RLHF job resumes
//! from its checkpoint, a language job from its checkpoint folder.
//!
//! The same jobs print as shell lines ([`Job::shell_line`]) for a cluster or GNU parallel.

use crate::ident::identity;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::Scale;
use crate::store::{StoreError, claimed_by, file, is_done, write_atomic};

identity! {
    /// Which trainer runs a job.
    pub enum JobKind: "job kind" {
        /// The online RLHF loop on `<dir>/config.toml` (an `RlhfConfig`), resuming from
        /// `<dir>/checkpoint.json` when it exists.
        Rlhf = "rlhf",
        /// The language study's trainer on `<dir>/config.toml` (a `LangConfig`), resuming from
        /// `<dir>/checkpoint/` by itself.
        Dpo = "dpo",
    }
}

/// One job: a run directory holding the config it runs; written to `<dir>/job.toml`, the value
/// the binary's `adapref job` executes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Job {
    /// A name for progress lines (`seg1/hopper-pref-s0`).
    pub id: String,
    /// The command that runs it.
    pub kind: JobKind,
    /// Its run directory.
    pub dir: PathBuf,
}

impl Job {
    /// Writes `config` to `<dir>/config.toml` (replacing one there) and the job's spec, and
    /// returns the job.
    ///
    /// # Errors
    /// A failed write.
    pub fn prepare(
        id: impl Into<String>,
        kind: JobKind,
        dir: &Path,
        config: &impl Serialize,
    ) -> Result<Self, StoreError> {
        let text = toml::to_string(config).expect("a run's config serialises to TOML");
        write_atomic(&dir.join(file::CONFIG), text.as_bytes())?;
        Job::of(id, kind, dir)
    }

    /// The job of a run directory whose `config.toml` is written: its spec written beside it.
    ///
    /// # Errors
    /// A failed write.
    pub fn of(id: impl Into<String>, kind: JobKind, dir: &Path) -> Result<Self, StoreError> {
        let job = Job { id: id.into(), kind, dir: dir.to_path_buf() };
        let text = toml::to_string(&job).expect("a job serialises to TOML");
        write_atomic(&job.spec(), text.as_bytes())?;
        Ok(job)
    }

    /// Reads a job's spec (`<dir>/job.toml`).
    ///
    /// # Errors
    /// A spec that cannot be read or parsed, named by its path.
    pub fn read(spec: &Path) -> Result<Self, StoreError> {
        let text = std::fs::read_to_string(spec)
            .map_err(|source| StoreError::Io { path: spec.to_path_buf(), source })?;
        toml::from_str(&text)
            .map_err(|e| StoreError::Invalid { path: spec.to_path_buf(), message: e.to_string() })
    }

    /// Where its spec is.
    pub fn spec(&self) -> PathBuf {
        self.dir.join(file::JOB)
    }

    /// Where the config it runs is.
    pub fn config(&self) -> PathBuf {
        self.dir.join(file::CONFIG)
    }

    /// Whether running it continues a checkpoint: an RLHF job whose `checkpoint.json` exists
    /// (a language job finds its checkpoint folder by itself).
    pub fn resumes(&self) -> bool {
        self.kind == JobKind::Rlhf && self.dir.join(file::CHECKPOINT).exists()
    }

    /// The arguments after the executable: the one entry point for jobs and the spec.
    pub fn args(&self) -> Vec<String> {
        vec!["job".into(), self.spec().display().to_string()]
    }

    /// The job as one shell line (for `--plan`, GNU parallel or a job array), its log appended
    /// to the run's `log.txt` as the local pool's is; every word shell-quoted.
    pub fn shell_line(&self, exe: &Path) -> String {
        let words: Vec<String> = std::iter::once(exe.display().to_string()).chain(self.args()).collect();
        let mut line = words.iter().map(|w| shell_quote(w)).collect::<Vec<_>>().join(" ");
        line.push_str(" 2>> ");
        line.push_str(&shell_quote(&self.dir.join(file::LOG).display().to_string()));
        line
    }

    fn spawn(&self, exe: &Path) -> Result<Child, JobsError> {
        let log_path = self.dir.join(file::LOG);
        // Appended, not truncated: a job refused for a live claim must not wipe the writer's log.
        let log = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&log_path)
            .map_err(|source| JobsError::Store(StoreError::Io { path: log_path, source }))?;
        Command::new(exe)
            .args(self.args())
            .stdout(Stdio::null())
            .stderr(log)
            .spawn()
            .map_err(|source| JobsError::Spawn { id: self.id.clone(), source })
    }
}

/// A job pool's failure.
#[derive(Debug, thiserror::Error)]
pub enum JobsError {
    /// A job's directory could not be written.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// A child process could not be started.
    #[error("{id}: cannot start the job: {source}")]
    Spawn {
        /// The job.
        id: String,
        /// Why.
        source: std::io::Error,
    },
    /// Jobs that exited with an error (each one's `log.txt` says why).
    #[error("{} jobs failed: {}", .0.len(), .0.join(", "))]
    Failed(Vec<String>),
}

/// One finished job, for a progress display.
#[derive(Clone, Debug)]
pub struct Finished<'a> {
    /// The job.
    pub job: &'a Job,
    /// Whether it exited successfully.
    pub ok: bool,
    /// Jobs finished so far, this one included.
    pub finished: usize,
    /// Jobs in the pool.
    pub total: usize,
    /// Seconds since the pool started.
    pub seconds: f64,
}

/// Runs `jobs` with `exe` (the `adapref` binary), `parallel` at a time, each logging to its
/// `log.txt`; `on_finished` sees every job as it ends.
///
/// # Errors
/// A job that cannot start; after all have run, the ids of those that failed.
pub fn run_pool(
    exe: &Path,
    jobs: &[Job],
    parallel: usize,
    mut on_finished: impl FnMut(Finished<'_>),
) -> Result<(), JobsError> {
    let started = Instant::now();
    let mut queue = jobs.iter();
    let mut running: Vec<(Child, &Job)> = vec![];
    let (mut finished, mut failed) = (0usize, vec![]);
    loop {
        while running.len() < parallel.max(1) {
            let Some(job) = queue.next() else { break };
            running.push((job.spawn(exe)?, job));
        }
        if running.is_empty() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(200));
        let mut i = 0;
        while i < running.len() {
            let status = running[i]
                .0
                .try_wait()
                .map_err(|source| JobsError::Spawn { id: running[i].1.id.clone(), source })?;
            let Some(status) = status else {
                i += 1;
                continue;
            };
            let (_, job) = running.remove(i);
            finished += 1;
            if !status.success() {
                failed.push(job.id.clone());
            }
            let seconds = started.elapsed().as_secs_f64();
            on_finished(Finished { job, ok: status.success(), finished, total: jobs.len(), seconds });
        }
    }
    if failed.is_empty() { Ok(()) } else { Err(JobsError::Failed(failed)) }
}

/// `word` as one shell word: unchanged when it holds only safe characters, else single-quoted.
pub fn shell_quote(word: &str) -> String {
    let safe = |c: char| c.is_ascii_alphanumeric() || "_-./=:,+@%".contains(c);
    if !word.is_empty() && word.chars().all(safe) {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

identity! {
    /// How `--plan` prints the pending jobs.
    pub enum PlanFormat: "plan format" {
        /// One shell line per job: for `sh`, GNU parallel (`parallel -j N < plan.txt`) or any
        /// scheduler that takes command lines.
        Lines = "lines",
        /// A Slurm job-array script: `sbatch plan.sh` runs job k as array task k.
        Slurm = "slurm",
    }
}

/// A Slurm job-array script running `jobs` with `exe`, one array task per job, one CPU each:
/// task k runs the k-th line of the plan. Results land in the run directories, where `adapref
/// table` and `adapref figures` gather them; a rerun of the planner skips what is done or
/// claimed.
pub fn slurm_script(exe: &Path, jobs: &[Job], name: &str) -> String {
    if jobs.is_empty() {
        return "#!/usr/bin/env bash\n# adapref: nothing to run (every planned job is finished or claimed).\n".into();
    }
    let mut s = format!(
        "#!/usr/bin/env bash\n#SBATCH --job-name={}\n#SBATCH --array=0-{}\n#SBATCH --cpus-per-task=1\n\
         #SBATCH --output=slurm-%A_%a.out\n# {} jobs planned by adapref; submit with `sbatch <this file>`.\n\
         set -euo pipefail\ncase \"${{SLURM_ARRAY_TASK_ID:?run this under sbatch --array}}\" in\n",
        shell_quote(name),
        jobs.len().saturating_sub(1),
        jobs.len()
    );
    for (k, job) in jobs.iter().enumerate() {
        s.push_str(&format!("  {k}) {} ;;\n", job.shell_line(exe)));
    }
    s.push_str("  *) echo \"no job $SLURM_ARRAY_TASK_ID\" >&2; exit 2 ;;\nesac\n");
    s
}

/// Prints `jobs` in `format` to stdout.
pub fn print_plan(exe: &Path, jobs: &[Job], format: PlanFormat, name: &str) {
    match format {
        PlanFormat::Lines => jobs.iter().for_each(|j| println!("{}", j.shell_line(exe))),
        PlanFormat::Slurm => print!("{}", slurm_script(exe, jobs, name)),
    }
}

/// The unfinished runs of the robotic-control figures at `scale` under `<data>/rlhf/<set>/`,
/// their configs written (a run another live process has claimed is left to it); and how many
/// runs the plan holds.
///
/// # Errors
/// A failed write.
pub fn figure_jobs(scale: Scale, data: &Path) -> Result<(Vec<Job>, usize), StoreError> {
    let planned = super::figure_runs(scale);
    let mut jobs = vec![];
    for r in &planned {
        let dir = data.join("rlhf").join(r.set.as_str()).join(&r.name);
        if !finished_as_planned(&dir, &r.config)? && claimed_by(&dir).is_none() {
            jobs.push(Job::prepare(format!("{}/{}", r.set, r.name), JobKind::Rlhf, &dir, &r.config)?);
        }
    }
    Ok((jobs, planned.len()))
}

/// Whether the run planned with `config` in `dir` is finished. A finished run whose
/// `config.toml` holds another config (a run of another scale in the same folder) is an error,
/// never counted as this one.
///
/// # Errors
/// An unreadable config, or a finished run of another config, named.
pub fn finished_as_planned<C>(dir: &Path, config: &C) -> Result<bool, StoreError>
where
    C: Serialize + serde::de::DeserializeOwned + PartialEq,
{
    if !is_done(dir) {
        return Ok(false);
    }
    let path = dir.join(file::CONFIG);
    let text =
        std::fs::read_to_string(&path).map_err(|source| StoreError::Io { path: path.clone(), source })?;
    let held: C = toml::from_str(&text)
        .map_err(|e| StoreError::Invalid { path: path.clone(), message: e.to_string() })?;
    if held != *config {
        return Err(StoreError::Invalid {
            path,
            message:
                "this folder holds a finished run of another config (another scale, or an earlier `ppo.sim`?): \
                 plan it into another data folder (`--data-dir`), or remove the run"
                    .into(),
        });
    }
    Ok(true)
}

/// The unfinished runs of the language study at `scale` under `out`, their configs written,
/// in two waves: the first run of every seed and data condition (it trains their SFT reference), then the
/// rest (which load it); and how many runs the plan holds.
///
/// # Errors
/// A failed write.
pub fn lang_study_jobs(scale: Scale, out: &Path) -> Result<([Vec<Job>; 2], usize), StoreError> {
    let runs = super::study_runs(scale);
    let mut seeds = std::collections::HashSet::new();
    let (mut first, mut rest) = (vec![], vec![]);
    for r in &runs {
        let dir = out.join(&r.name);
        if finished_as_planned(&dir, &r.config)? || claimed_by(&dir).is_some() {
            continue;
        }
        let job = Job::prepare(r.name.clone(), JobKind::Dpo, &dir, &r.config)?;
        if seeds.insert(r.config.sft_key()) { first.push(job) } else { rest.push(job) }
    }
    Ok(([first, rest], runs.len()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_job_is_a_spec_the_binary_executes_and_an_rlhf_job_resumes_only_from_its_checkpoint() {
        let dir = tempfile::tempdir().unwrap();
        let rlhf =
            Job::prepare("a", JobKind::Rlhf, &dir.path().join("a"), &crate::rlhf::RlhfConfig::default())
                .unwrap();
        assert!(rlhf.config().exists());
        assert_eq!(Job::read(&rlhf.spec()).unwrap(), rlhf, "the spec round-trips");
        assert_eq!(rlhf.args(), ["job".to_string(), rlhf.spec().display().to_string()]);
        assert!(!rlhf.resumes());
        write_atomic(&rlhf.dir.join(file::CHECKPOINT), b"{}").unwrap();
        assert!(rlhf.resumes());
        let dpo = Job::of("b", JobKind::Dpo, &dir.path().join("b")).unwrap();
        assert!(!dpo.resumes(), "a language run resumes from its checkpoint folder by itself");
        let line = dpo.shell_line(Path::new("/bin/adapref"));
        assert!(line.starts_with("/bin/adapref job "), "{line}");
        assert!(line.ends_with("/log.txt"), "the log goes to the run's log.txt: {line}");
        assert_eq!(shell_quote("a b'c"), "'a b'\\''c'");
        assert_eq!(shell_quote("/x/y-1.toml"), "/x/y-1.toml");
    }

    /// A finished run of another scale under the same name is refused, never counted as done.
    #[test]
    fn a_finished_run_of_another_config_is_refused_not_counted() {
        let dir = tempfile::tempdir().unwrap();
        let (jobs, _) = figure_jobs(Scale::Quick, dir.path()).unwrap();
        let first = &jobs[0].dir;
        crate::store::mark_done(first, &[]).unwrap();
        assert_eq!(figure_jobs(Scale::Quick, dir.path()).unwrap().0.len(), jobs.len() - 1);
        let e = figure_jobs(Scale::Paper, dir.path()).unwrap_err().to_string();
        assert!(e.contains("another config") && e.contains(&first.display().to_string()), "{e}");
    }

    #[test]
    fn finished_runs_are_not_planned_again() {
        let dir = tempfile::tempdir().unwrap();
        let (jobs, total) = figure_jobs(Scale::Quick, dir.path()).unwrap();
        assert_eq!(jobs.len(), total);
        crate::store::mark_done(&jobs[0].dir, &[]).unwrap();
        let (again, _) = figure_jobs(Scale::Quick, dir.path()).unwrap();
        assert_eq!(again.len(), total - 1);
        assert!(!again.contains(&jobs[0]));
    }
}
