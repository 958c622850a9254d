//! One-off corrections of committed runs' metadata. Each rewrites what a run *says* — one line
//! of its `config.toml` and the `config` inside each of its frames' provenance — and nothing it
//! *measured*: every frame is read back and compared with the original, row for row, before the
//! file is replaced.
//!
//! - [`restate_regularizer`]: runs of the quadratic methods (Ada-Pref-Quad, Ada-DPO-Quad) made
//!   before a config had to state its method's regulariser recorded `regularizer = "linear"`
//!   while training the quadratic form (the method overrode the field).
//!   `cargo run --release --example restate -- regularizer <data>`.
//! - [`restate_sim`]: Ant runs made before a config stated its simulator model (`sim`) were made
//!   on the first one, `motor-only-ankles`, while a config without the key now means the
//!   current model. `cargo run --release --example restate -- sim <data>`.

use std::path::{Path, PathBuf};

use crate::envs::Sim;
use crate::store::{StoreError, file, read_parquet, write_atomic, write_parquet};

/// The adaptive block of each config kind, and the methods that train the quadratic form.
const QUADRATIC: [(&str, &str); 2] = [("reward_model", "ada-pref-quad"), ("loss", "ada-dpo-quad")];

/// What one config must say and does not: `key = "value"` in the table at `table` (`[]` is
/// the top level).
#[derive(Clone, Debug, PartialEq)]
struct Edit {
    table: Vec<&'static str>,
    key: &'static str,
    value: &'static str,
    /// Where the writer puts the key when it is absent: after this key's line, or first in the
    /// table (`None`).
    after: Option<&'static str>,
    /// What changed and why, written into each frame's provenance as `restated`.
    note: String,
}

/// The table at `path` (`[]`: the config itself).
fn table_at<'a>(config: &'a toml::Table, path: &[&str]) -> Option<&'a toml::Table> {
    path.iter().try_fold(config, |t, k| t.get(*k)?.as_table())
}

/// The regulariser edit, when the method is quadratic and its adaptive block says otherwise.
fn misstated(config: &toml::Table) -> Option<Edit> {
    QUADRATIC.iter().find_map(|&(section, method)| {
        let s = config.get(section)?.as_table()?;
        let adaptive = s.get("adaptive").and_then(|a| a.as_table());
        let stated = adaptive.and_then(|a| a.get("regularizer")).and_then(|r| r.as_str()).unwrap_or("linear");
        (s.get("method")?.as_str()? == method && stated != "quadratic").then(|| Edit {
            table: vec![section, "adaptive"],
            key: "regularizer",
            value: "quadratic",
            after: None,
            note: format!(
                "config.{section}.adaptive.regularizer: linear → quadratic (the method trained the quadratic \
                 form and its config misstated it); no number changed"
            ),
        })
    })
}

/// The simulator-model edit, when an Ant run's PPO settings (the config itself, or its `[ppo]`)
/// do not state `sim`: such a run was made on [`Sim::MotorOnlyAnkles`].
fn sim_unstated(config: &toml::Table) -> Option<Edit> {
    let ppo_table: Vec<&'static str> = if config.contains_key("ppo") { vec!["ppo"] } else { vec![] };
    let ppo = table_at(config, &ppo_table)?;
    if ppo.get("env")?.as_str()? != "ant" || ppo.contains_key("sim") {
        return None;
    }
    let dotted: String = ppo_table.iter().map(|t| format!("{t}.")).collect();
    Some(Edit {
        table: ppo_table,
        key: "sim",
        value: Sim::MotorOnlyAnkles.as_str(),
        after: Some("env"),
        note: format!(
            "config.{dotted}sim: unstated → {} (the run was made on the first simulator model, before configs \
             stated it; an unstated sim now means the current one); no number changed",
            Sim::MotorOnlyAnkles.as_str()
        ),
    })
}

/// `text` (a config's TOML) with `edit` applied: the key's line replaced, or added where the
/// writer puts it. `None` when the table has no header in the text.
fn restated_text(text: &str, edit: &Edit) -> Option<String> {
    let lines: Vec<&str> = text.lines().collect();
    let start = if edit.table.is_empty() {
        0
    } else {
        let header = format!("[{}]", edit.table.join("."));
        lines.iter().position(|l| l.trim() == header)? + 1
    };
    let end =
        lines[start..].iter().position(|l| l.trim().starts_with('[')).map_or(lines.len(), |k| start + k);
    let is_key =
        |l: &str, key: &str| l.trim().strip_prefix(key).is_some_and(|r| r.trim_start().starts_with('='));
    let line = format!("{} = \"{}\"", edit.key, edit.value);
    let mut out: Vec<&str> = lines.clone();
    match (start..end).find(|&i| is_key(lines[i], edit.key)) {
        Some(i) => out[i] = &line,
        None => {
            let at =
                edit.after.and_then(|a| (start..end).find(|&i| is_key(lines[i], a))).map_or(start, |i| i + 1);
            out.insert(at, &line);
        }
    }
    let mut s = out.join("\n");
    if text.ends_with('\n') {
        s.push('\n');
    }
    Some(s)
}

/// Every `config.toml` under `root` (any depth).
fn configs(root: &Path, out: &mut Vec<PathBuf>) -> Result<(), StoreError> {
    let io = |source| StoreError::Io { path: root.to_path_buf(), source };
    for entry in std::fs::read_dir(root).map_err(io)? {
        let path = entry.map_err(io)?.path();
        if path.is_dir() {
            configs(&path, out)?;
        } else if path.file_name().is_some_and(|n| n == file::CONFIG) {
            out.push(path);
        }
    }
    Ok(())
}

/// Restates the regulariser of every quadratic run under `root` (module doc); returns the files
/// rewritten. A run already correct is left alone, so a second call rewrites nothing.
///
/// # Errors
/// An unreadable config or frame, or a rewrite that would change anything but the regulariser
/// (then nothing of that file is replaced).
pub fn restate_regularizer(root: &Path) -> Result<Vec<PathBuf>, StoreError> {
    restate(root, misstated)
}

/// States `sim = "motor-only-ankles"` in every Ant run under `root` whose config does not state
/// its simulator model (module doc); returns the files rewritten. Idempotent.
///
/// # Errors
/// As [`restate_regularizer`].
pub fn restate_sim(root: &Path) -> Result<Vec<PathBuf>, StoreError> {
    restate(root, sim_unstated)
}

/// Applies the edit `find` asks of each config under `root`, and the same to its frames.
fn restate(root: &Path, find: fn(&toml::Table) -> Option<Edit>) -> Result<Vec<PathBuf>, StoreError> {
    let mut found = vec![];
    configs(root, &mut found)?;
    found.sort();
    let mut written = vec![];
    for path in found {
        let invalid = |message: String| StoreError::Invalid { path: path.clone(), message };
        let text =
            std::fs::read_to_string(&path).map_err(|source| StoreError::Io { path: path.clone(), source })?;
        let before: toml::Table = toml::from_str(&text).map_err(|e| invalid(e.to_string()))?;
        let Some(edit) = find(&before) else { continue };
        let new = restated_text(&text, &edit)
            .ok_or_else(|| invalid(format!("no [{}] block", edit.table.join("."))))?;
        let after: toml::Table = toml::from_str(&new).map_err(|e| invalid(e.to_string()))?;
        // Nothing but the one key may differ.
        let mut expected = before.clone();
        let mut t = &mut expected;
        for k in &edit.table {
            t = t
                .get_mut(*k)
                .and_then(|v| v.as_table_mut())
                .ok_or_else(|| invalid(format!("no table {k}")))?;
        }
        t.insert(edit.key.into(), toml::Value::String(edit.value.into()));
        if after != expected || find(&after).is_some() {
            return Err(invalid(format!("the restated config differs in more than its {}", edit.key)));
        }
        let dir = path.parent().expect("a config sits in a run directory");
        for frame in frames(dir)? {
            if restate_frame(&frame, &edit)? {
                written.push(frame);
            }
        }
        write_atomic(&path, new.as_bytes())?;
        written.push(path);
    }
    Ok(written)
}

/// The parquet frames of a run directory.
fn frames(dir: &Path) -> Result<Vec<PathBuf>, StoreError> {
    let io = |source| StoreError::Io { path: dir.to_path_buf(), source };
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(io)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "parquet"))
        .collect();
    out.sort();
    Ok(out)
}

/// Applies `edit` to one frame's provenance, when its `config` holds the edit's table and says
/// otherwise: the frame is rewritten with the corrected provenance (and `edit.note` as
/// `restated`) and read back; its rows must equal the original's. Returns whether it wrote.
fn restate_frame(path: &Path, edit: &Edit) -> Result<bool, StoreError> {
    let (mut df, mut prov) = read_parquet(path)?;
    let pointer: String = edit.table.iter().map(|t| format!("/{t}")).collect();
    let Some(table) = prov.pointer_mut(&format!("/config{pointer}")).and_then(|t| t.as_object_mut()) else {
        return Ok(false);
    };
    if table.get(edit.key).and_then(|v| v.as_str()) == Some(edit.value) {
        return Ok(false);
    }
    table.insert(edit.key.into(), serde_json::Value::String(edit.value.into()));
    let note = match prov.get("restated").and_then(|n| n.as_str()) {
        Some(earlier) => format!("{earlier}; {}", edit.note),
        None => edit.note.clone(),
    };
    prov["restated"] = serde_json::Value::String(note);
    let original = df.clone();
    write_parquet(&mut df, path, &prov)?;
    let (back, _) = read_parquet(path)?;
    if !back.equals_missing(&original) {
        return Err(StoreError::Invalid {
            path: path.to_path_buf(),
            message: "rows changed on rewrite".into(),
        });
    }
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    const QUAD_RUN: &str = "seed = 1\n\n[reward_model]\nmethod = \"ada-pref-quad\"\nepochs = 5\n\n\
        [reward_model.adaptive]\nregularizer = \"linear\"\ntau0 = 0.1\ntau_max = 1.0\nrho0 = 0.1\n\n\
        [reward_model.adaptive.solver]\nkind = \"newton\"\niters = 3\ntau_init = 1.0\n";

    #[test]
    fn restating_changes_the_one_line_and_the_provenance_but_no_number() {
        let dir = tempfile::tempdir().unwrap();
        let run = dir.path().join("seg1").join("ant-ada-pref-quad-s0");
        std::fs::create_dir_all(&run).unwrap();
        std::fs::write(run.join(file::CONFIG), QUAD_RUN).unwrap();
        let config: toml::Table = toml::from_str(QUAD_RUN).unwrap();
        let prov = serde_json::json!({"result": "rlhf", "config": config, "commit": "abc"});
        let mut df = polars::df!("timesteps" => [1u64, 2], "eval/mean_return" => [1.5, f64::NAN]).unwrap();
        write_parquet(&mut df, &run.join(file::EVALS), &prov).unwrap();
        // A linear run beside it is not touched.
        let lin = dir.path().join("seg1").join("ant-ada-pref-s0");
        std::fs::create_dir_all(&lin).unwrap();
        let lin_text = QUAD_RUN.replace("ada-pref-quad", "ada-pref");
        std::fs::write(lin.join(file::CONFIG), &lin_text).unwrap();

        let written = restate_regularizer(dir.path()).unwrap();
        assert_eq!(written, vec![run.join(file::EVALS), run.join(file::CONFIG)]);
        let new = std::fs::read_to_string(run.join(file::CONFIG)).unwrap();
        let changed: Vec<(&str, &str)> = QUAD_RUN.lines().zip(new.lines()).filter(|(a, b)| a != b).collect();
        assert_eq!(changed, vec![("regularizer = \"linear\"", "regularizer = \"quadratic\"")]);
        assert_eq!(QUAD_RUN.lines().count(), new.lines().count());
        let (back, p) = read_parquet(&run.join(file::EVALS)).unwrap();
        assert!(back.equals_missing(&df));
        assert_eq!(p["config"]["reward_model"]["adaptive"]["regularizer"], "quadratic");
        assert!(p["restated"].as_str().unwrap().contains("no number changed"));
        assert_eq!(p["commit"], "abc", "the commit that made the numbers stays");
        assert_eq!(std::fs::read_to_string(lin.join(file::CONFIG)).unwrap(), lin_text);
        // Idempotent, and the restated config parses as the run's config type.
        assert!(restate_regularizer(dir.path()).unwrap().is_empty());
        let rm: toml::Table = toml::from_str(&new).unwrap();
        let rm: crate::rlhf::RewardModelConfig = rm["reward_model"].clone().try_into().unwrap();
        assert!(rm.validate().is_ok());
    }

    #[test]
    fn an_implied_default_regulariser_is_written_under_the_header() {
        let text = "[loss]\nmethod = \"ada-dpo-quad\"\n\n[loss.adaptive]\ntau0 = 0.1\n";
        let config: toml::Table = toml::from_str(text).unwrap();
        let edit = misstated(&config).unwrap();
        assert_eq!(edit.table, ["loss", "adaptive"]);
        let new = restated_text(text, &edit).unwrap();
        assert_eq!(
            new,
            "[loss]\nmethod = \"ada-dpo-quad\"\n\n[loss.adaptive]\nregularizer = \"quadratic\"\ntau0 = 0.1\n"
        );
        assert_eq!(misstated(&toml::from_str(&new).unwrap()), None);
    }

    #[test]
    fn an_ant_run_without_a_stated_sim_is_restated_to_the_first_model_and_nothing_else() {
        let dir = tempfile::tempdir().unwrap();
        let rlhf = "record_pairs_every = 0\n\n[ppo]\nenv = \"ant\"\ntotal_timesteps = 3000000\nseed = 0\n\n\
            [reward_model]\nmethod = \"ada-pref-quad\"\n\n[reward_model.adaptive]\nregularizer = \"quadratic\"\n";
        let ppo = "env = \"ant\"\ntotal_timesteps = 1000000\nseed = 2\n";
        let hopper = "env = \"hopper\"\ntotal_timesteps = 1000000\n";
        let stated = "env = \"ant\"\nsim = \"bullet-ankles\"\nseed = 3\n";
        let mut runs = vec![];
        for (name, text) in [("rlhf", rlhf), ("ppo", ppo), ("hopper", hopper), ("stated", stated)] {
            let run = dir.path().join(name);
            std::fs::create_dir_all(&run).unwrap();
            std::fs::write(run.join(file::CONFIG), text).unwrap();
            runs.push(run);
        }
        // A frame of the RLHF run, restated once before (its note must survive).
        let config: toml::Table = toml::from_str(rlhf).unwrap();
        let prov = serde_json::json!({"result": "rlhf", "config": config, "restated": "earlier note"});
        let mut df = polars::df!("timesteps" => [1u64, 2], "eval/mean_return" => [1.5, f64::NAN]).unwrap();
        write_parquet(&mut df, &runs[0].join(file::EVALS), &prov).unwrap();

        let written = restate_sim(dir.path()).unwrap();
        let mut expect =
            vec![runs[0].join(file::EVALS), runs[0].join(file::CONFIG), runs[1].join(file::CONFIG)];
        expect.sort();
        let mut got = written.clone();
        got.sort();
        assert_eq!(got, expect);
        let read = |r: &std::path::PathBuf| std::fs::read_to_string(r.join(file::CONFIG)).unwrap();
        assert_eq!(
            read(&runs[0]),
            rlhf.replace("env = \"ant\"\n", "env = \"ant\"\nsim = \"motor-only-ankles\"\n")
        );
        assert_eq!(
            read(&runs[1]),
            ppo.replace("env = \"ant\"\n", "env = \"ant\"\nsim = \"motor-only-ankles\"\n")
        );
        assert_eq!(read(&runs[2]), hopper, "a task the model change left alone is not touched");
        assert_eq!(read(&runs[3]), stated, "a stated model is never rewritten");
        let (back, p) = read_parquet(&runs[0].join(file::EVALS)).unwrap();
        assert!(back.equals_missing(&df));
        assert_eq!(p["config"]["ppo"]["sim"], "motor-only-ankles");
        let note = p["restated"].as_str().unwrap();
        assert!(note.starts_with("earlier note; ") && note.contains("no number changed"), "{note}");
        // The restated configs parse as their types on the first model; a second call is a no-op.
        let c: crate::ppo::PpoConfig = toml::from_str(&read(&runs[1])).unwrap();
        assert_eq!((c.sim, c.seed), (Sim::MotorOnlyAnkles, 2));
        let t: toml::Table = toml::from_str(&read(&runs[0])).unwrap();
        let c: crate::ppo::PpoConfig = t["ppo"].clone().try_into().unwrap();
        assert_eq!(c.sim, Sim::MotorOnlyAnkles);
        assert!(restate_sim(dir.path()).unwrap().is_empty());
    }

    #[test]
    fn a_key_goes_first_in_its_table_when_the_key_it_follows_is_absent() {
        let text = "seed = 1\n\n[ppo]\ntotal_timesteps = 5\n";
        let edit = Edit {
            table: vec!["ppo"],
            key: "sim",
            value: "motor-only-ankles",
            after: Some("env"),
            note: String::new(),
        };
        assert_eq!(
            restated_text(text, &edit).unwrap(),
            "seed = 1\n\n[ppo]\nsim = \"motor-only-ankles\"\ntotal_timesteps = 5\n"
        );
        let top = Edit { table: vec![], ..edit };
        assert_eq!(
            restated_text(text, &top).unwrap(),
            "sim = \"motor-only-ankles\"\nseed = 1\n\n[ppo]\ntotal_timesteps = 5\n"
        );
    }

    #[test]
    fn a_top_level_ppo_config_is_restated_in_its_frames_too() {
        let dir = tempfile::tempdir().unwrap();
        let text = "env = \"ant\"\nseed = 2\n";
        std::fs::write(dir.path().join(file::CONFIG), text).unwrap();
        let config: toml::Table = toml::from_str(text).unwrap();
        let mut df = polars::df!("timesteps" => [1u64]).unwrap();
        write_parquet(&mut df, &dir.path().join(file::EVALS), &serde_json::json!({"config": config}))
            .unwrap();
        assert_eq!(restate_sim(dir.path()).unwrap().len(), 2);
        let (_, p) = read_parquet(&dir.path().join(file::EVALS)).unwrap();
        assert_eq!(p["config"]["sim"], "motor-only-ankles");
        assert_eq!(p["config"]["env"], "ant");
    }
}
