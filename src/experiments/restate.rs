//! A one-off correction of committed runs' metadata: runs of the quadratic methods
//! (Ada-Pref-Quad, Ada-DPO-Quad) made before a config had to state its method's regulariser
//! recorded `regularizer = "linear"` while training the quadratic form (the method overrode the
//! field). [`restate_regularizer`] rewrites what such a run *says* — the one line of its
//! `config.toml` and the `config` inside each of its frames' provenance — and nothing it
//! *measured*: every frame is read back and compared with the original, row for row, before the
//! file is replaced. Run it with `cargo run --release --example restate_regularizer -- <data>`.

use std::path::{Path, PathBuf};

use crate::store::{StoreError, file, read_parquet, write_atomic, write_parquet};

/// The adaptive block of each config kind, and the methods that train the quadratic form.
const QUADRATIC: [(&str, &str); 2] = [("reward_model", "ada-pref-quad"), ("loss", "ada-dpo-quad")];

/// Where a config keeps its method and its adaptive block, when the method is quadratic and the
/// block says otherwise: the section name (`reward_model`, `loss`).
fn misstated(config: &toml::Table) -> Option<&'static str> {
    QUADRATIC.iter().find_map(|&(section, method)| {
        let s = config.get(section)?.as_table()?;
        let adaptive = s.get("adaptive").and_then(|a| a.as_table());
        let stated = adaptive.and_then(|a| a.get("regularizer")).and_then(|r| r.as_str()).unwrap_or("linear");
        (s.get("method")?.as_str()? == method && stated != "quadratic").then_some(section)
    })
}

/// `text` (a config's TOML) with the regulariser of `[<section>.adaptive]` set to `quadratic`
/// (the line replaced, or added under the header when the default was implied). `None` when the
/// section has no adaptive header.
fn restated_text(text: &str, section: &str) -> Option<String> {
    let header = format!("[{section}.adaptive]");
    let lines: Vec<&str> = text.lines().collect();
    let start = lines.iter().position(|l| l.trim() == header)?;
    let end = lines[start + 1..]
        .iter()
        .position(|l| l.trim().starts_with('['))
        .map_or(lines.len(), |k| start + 1 + k);
    let is_key =
        |l: &str| l.trim().strip_prefix("regularizer").is_some_and(|r| r.trim_start().starts_with('='));
    let line = "regularizer = \"quadratic\"";
    let mut out: Vec<&str> = lines.clone();
    match (start + 1..end).find(|&i| is_key(lines[i])) {
        Some(i) => out[i] = line,
        // Keep the key where the writer puts it: first in the block.
        None => out.insert(start + 1, line),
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
    let mut found = vec![];
    configs(root, &mut found)?;
    found.sort();
    let mut written = vec![];
    for path in found {
        let invalid = |message: String| StoreError::Invalid { path: path.clone(), message };
        let text =
            std::fs::read_to_string(&path).map_err(|source| StoreError::Io { path: path.clone(), source })?;
        let before: toml::Table = toml::from_str(&text).map_err(|e| invalid(e.to_string()))?;
        let Some(section) = misstated(&before) else { continue };
        let new =
            restated_text(&text, section).ok_or_else(|| invalid(format!("no [{section}.adaptive] block")))?;
        let after: toml::Table = toml::from_str(&new).map_err(|e| invalid(e.to_string()))?;
        // Nothing but the one key may differ.
        let mut expected = before.clone();
        if let Some(a) = expected[section]
            .as_table_mut()
            .and_then(|s| s.get_mut("adaptive"))
            .and_then(|a| a.as_table_mut())
        {
            a.insert("regularizer".into(), toml::Value::String("quadratic".into()));
        }
        if after != expected || misstated(&after).is_some() {
            return Err(invalid("the restated config differs in more than its regulariser".into()));
        }
        let dir = path.parent().expect("a config sits in a run directory");
        for frame in frames(dir)? {
            if restate_frame(&frame, section)? {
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

/// Restates the regulariser in one frame's provenance, when it holds the misstated config:
/// the frame is rewritten with the corrected provenance (and a `restated` note saying what
/// changed) and read back; its rows must equal the original's. Returns whether it wrote.
fn restate_frame(path: &Path, section: &str) -> Result<bool, StoreError> {
    let (mut df, mut prov) = read_parquet(path)?;
    let Some(reg) = prov.pointer_mut(&format!("/config/{section}/adaptive/regularizer")) else {
        return Ok(false);
    };
    if reg.as_str() == Some("quadratic") {
        return Ok(false);
    }
    *reg = serde_json::Value::String("quadratic".into());
    prov["restated"] = serde_json::Value::String(format!(
        "config.{section}.adaptive.regularizer: linear → quadratic (the method trained the quadratic form and \
         its config misstated it); no number changed"
    ));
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
        assert_eq!(misstated(&config), Some("loss"));
        let new = restated_text(text, "loss").unwrap();
        assert_eq!(
            new,
            "[loss]\nmethod = \"ada-dpo-quad\"\n\n[loss.adaptive]\nregularizer = \"quadratic\"\ntau0 = 0.1\n"
        );
        assert_eq!(misstated(&toml::from_str(&new).unwrap()), None);
    }
}
