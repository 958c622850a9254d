//! The `adapref tau` command: its csv format, stdin input, and its errors.

use std::io::Write;
use std::process::{Command, Output, Stdio};

fn run(args: &[&str], stdin: Option<&str>) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_adapref"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the adapref binary runs");
    let mut input = child.stdin.take().unwrap();
    input.write_all(stdin.unwrap_or("").as_bytes()).unwrap();
    drop(input);
    child.wait_with_output().unwrap()
}

fn stdout(o: &Output) -> String {
    assert!(o.status.success(), "stderr: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout.clone()).unwrap()
}

#[test]
fn csv_is_header_then_one_full_precision_row_per_input_in_order() {
    let out = stdout(&run(&["tau", "--format", "csv", "--", "2", "-2", "0"], None));
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines[0], "reward_diff,tau,loss,grad");
    assert_eq!(lines.len(), 4);
    let row: Vec<f64> = lines[1].split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!(row[0], 2.0);
    assert!((row[1] - 2.119894631416377).abs() < 1e-13, "exact τ at full precision: {}", lines[1]);
    assert!(lines[2].starts_with("-2,"));
    assert_eq!(lines[3].split(',').nth(1).unwrap(), "0.1");
}

#[test]
fn newton_solver_flags_reach_the_solver() {
    let out =
        stdout(&run(&["tau", "--format", "csv", "--solver", "newton", "--newton-iters", "1", "2"], None));
    let tau: f64 = out.lines().nth(1).unwrap().split(',').nth(1).unwrap().parse().unwrap();
    assert!((tau - 1.542445818468852).abs() < 1e-14);
}

#[test]
fn reward_differences_are_read_from_stdin_when_none_are_given() {
    let out = stdout(&run(&["tau", "--format", "csv"], Some("2\n\n# comment\n-0.5\n")));
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 3);
    assert!(lines[1].starts_with("2,") && lines[2].starts_with("-0.5,"));
}

#[test]
fn malformed_number_is_named_in_the_error() {
    let o = run(&["tau", "--", "1", "2x"], None);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("'2x'") && err.contains("argument 2"), "{err}");
    let o = run(&["tau"], Some("1\nabc\n"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("'abc'") && err.contains("stdin line 2"), "{err}");
}

#[test]
fn invalid_configuration_is_named_in_the_error() {
    let o = run(&["tau", "--rho0", "0.9", "1"], None);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("rho0 = 0.9") && err.contains("(0, ln 2)"), "{err}");
}

#[test]
fn table_format_prints_the_config_and_a_row_per_input() {
    let out = stdout(&run(&["tau", "--regularizer", "quadratic", "1", "3"], None));
    assert!(out.starts_with("# {\"regularizer\":\"quadratic\""), "{out}");
    assert_eq!(out.lines().count(), 4);
}
