//! The study runs unchanged on engines other than the local pool: `adapref sweep --plan` prints
//! one command per pending job, GNU parallel runs them two at a time (`parallel -j2`), and a
//! rerun of the planner then finds nothing to do; `--plan slurm` writes a job-array script whose
//! task k runs job k (run here as Slurm would, with `SLURM_ARRAY_TASK_ID` set). `adapref table`
//! gathers both. The GNU parallel test is ignored unless asked for (a fresh machine may lack
//! the tool); CI installs it and runs it (`.ci/run`, `--include-ignored`).

use std::path::Path;
use std::process::{Command, Stdio};

const EXE: &str = env!("CARGO_BIN_EXE_adapref");

/// A tiny sweep: Pref on Hopper, 4096 steps, one setting, `seeds` seeds.
fn sweep(out: &Path, seeds: &str, plan: Option<&str>) -> std::process::Output {
    let mut cmd = Command::new(EXE);
    cmd.args(["sweep", "--env", "hopper", "--steps", "4096", "--methods", "pref", "--rm-epochs", "1"])
        .args(["--rm-lrs", "1e-3", "--tau-max", "1", "--rho0", "0.1", "--seeds", seeds, "--out"])
        .arg(out);
    if let Some(p) = plan {
        cmd.args(["--plan", p]);
    }
    cmd.output().unwrap()
}

fn lines(o: &std::process::Output) -> Vec<String> {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).lines().map(str::to_string).collect()
}

#[test]
#[ignore = "needs GNU parallel (Debian package `parallel`): `.ci/run` installs it and runs the suite with --include-ignored"]
fn a_plan_runs_through_gnu_parallel_and_a_rerun_finds_it_done() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep one");
    let plan = lines(&sweep(&out, "0,1,2", Some("lines")));
    assert_eq!(plan.len(), 3, "{plan:?}");
    assert!(
        plan.iter().all(|l| l.contains(" job '") && l.contains("job.toml' 2>> '") && l.ends_with("log.txt'")),
        "quoted: {plan:?}"
    );
    let mut parallel = Command::new("parallel")
        .args(["-j2", "--halt", "now,fail=1"])
        .stdin(Stdio::piped())
        .spawn()
        .expect("GNU parallel (Debian package `parallel`; .ci/run installs it)");
    use std::io::Write;
    parallel.stdin.take().unwrap().write_all((plan.join("\n") + "\n").as_bytes()).unwrap();
    assert!(parallel.wait().unwrap().success());
    assert!(lines(&sweep(&out, "0,1,2", Some("lines"))).is_empty(), "every job is done");
    let table = Command::new(EXE).arg("table").arg(&out).output().unwrap();
    assert!(table.status.success(), "{}", String::from_utf8_lossy(&table.stderr));
    assert!(String::from_utf8_lossy(&table.stdout).contains("| 3 |"), "3 seeds gathered");
}

#[test]
fn a_slurm_array_script_runs_task_k_as_job_k() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let script = lines(&sweep(&out, "0,1", Some("slurm"))).join("\n") + "\n";
    assert!(
        script.contains("#SBATCH --array=0-1") && script.contains("#SBATCH --cpus-per-task=1"),
        "{script}"
    );
    let path = dir.path().join("plan.sh");
    std::fs::write(&path, &script).unwrap();
    // Without an array id the script refuses.
    assert!(!Command::new("bash").arg(&path).env_remove("SLURM_ARRAY_TASK_ID").status().unwrap().success());
    for k in ["1", "0"] {
        let s = Command::new("bash").arg(&path).env("SLURM_ARRAY_TASK_ID", k).status().unwrap();
        assert!(s.success(), "task {k}");
        // After task 1 only job 0 is pending, after task 0 none.
        let pending = lines(&sweep(&out, "0,1", Some("lines")));
        assert_eq!(pending.len(), if k == "1" { 1 } else { 0 }, "{pending:?}");
    }
    assert!(!Command::new("bash").arg(&path).env("SLURM_ARRAY_TASK_ID", "2").status().unwrap().success());
}

/// Several planned jobs given to `adapref job` run on the local pool (what
/// `benches/sim_rerun.sh run` does with a staged set), each logging to its run's `log.txt`, and a
/// second call skips the finished ones instead of training them again.
#[test]
fn several_job_specs_run_on_the_local_pool_and_a_second_call_skips_them() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    assert_eq!(lines(&sweep(&out, "0,1", Some("lines"))).len(), 2);
    let mut specs: Vec<_> = std::fs::read_dir(out.join("jobs"))
        .unwrap()
        .map(|e| e.unwrap().path().join("job.toml"))
        .filter(|p| p.exists())
        .collect();
    specs.sort();
    assert_eq!(specs.len(), 2, "{specs:?}");
    let run = || Command::new(EXE).args(["job", "--parallel", "2"]).args(&specs).output().unwrap();
    let first = run();
    assert!(first.status.success(), "{}", String::from_utf8_lossy(&first.stderr));
    assert!(String::from_utf8_lossy(&first.stderr).contains("2 of 2 jobs to run"));
    for spec in &specs {
        let run_dir = spec.parent().unwrap();
        assert!(run_dir.join("done.json").is_file() && run_dir.join("log.txt").is_file(), "{run_dir:?}");
    }
    let second = run();
    assert!(second.status.success(), "{}", String::from_utf8_lossy(&second.stderr));
    assert!(String::from_utf8_lossy(&second.stderr).contains("0 of 2 jobs to run"));
    assert!(lines(&sweep(&out, "0,1", Some("lines"))).is_empty(), "every job is done");
}
