//! The crate's layers point down only (ARCHITECTURE.md, "Layers"): a module may use modules on
//! lower floors and never one on its own floor or above, so training never imports plotting,
//! the analysis never imports a figure, and no two top-level modules import each other. Inside
//! one module, no two of its files import each other, directly or around a circle.
//!
//! Reads every file under `src/`, strips comments, and resolves every `crate::` path (with
//! `crate::{…}` groups over several lines) and every `super::` path (with `super::super::…`
//! climbing out of nested modules) to the module it names.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

mod common;

/// Floors, lowest first. Shared plumbing (random streams, the on-disk format) is the ground.
const FLOORS: &[(&str, u32)] = &[
    ("rng", 0),
    ("store", 0),
    ("ident", 0),
    ("loss", 1),
    ("stats", 1),
    ("dpo", 2),
    ("envs", 2),
    ("nn", 2),
    ("ppo", 3),
    ("lang", 4),
    ("rlhf", 4),
    ("experiments", 5),
    ("analysis", 6),
    ("figures", 7),
    ("report", 8),
    ("cli", 9),
];

fn floor(module: &str) -> Option<u32> {
    FLOORS.iter().find(|(m, _)| *m == module).map(|(_, f)| *f)
}

/// `text` without `//` comments (line and doc) and string literals' contents, so that a path in
/// a comment or a message is not an import.
fn code_of(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for line in text.lines() {
        let mut in_str = false;
        let mut prev = ' ';
        let mut kept = String::new();
        let chars: Vec<char> = line.chars().collect();
        let mut i = 0;
        while i < chars.len() {
            let c = chars[i];
            if !in_str && c == '/' && chars.get(i + 1) == Some(&'/') {
                break;
            }
            if c == '"' && prev != '\\' {
                in_str = !in_str;
                kept.push(c);
            } else if !in_str {
                kept.push(c);
            }
            prev = if prev == '\\' && c == '\\' { ' ' } else { c };
            i += 1;
        }
        out.push_str(&kept);
        out.push('\n');
    }
    out
}

/// The paths a `prefix::` at byte `at` of `code` names: one, or each member of a `{…}` group
/// (nested groups give their first component), as strings of `::`-separated components.
fn paths_at(code: &str, at: usize) -> Vec<String> {
    let rest = &code[at..];
    let ident =
        |s: &str| s.chars().take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':').collect::<String>();
    let head = ident(rest);
    let after = &rest[head.len()..];
    if head.ends_with("::") && after.starts_with('{') {
        // A group: split its top level at commas.
        let (mut depth, mut cur, mut out) = (0, String::new(), vec![]);
        for c in after[1..].chars() {
            match c {
                '{' => {
                    depth += 1;
                    cur.push(c)
                }
                '}' if depth == 0 => break,
                '}' => {
                    depth -= 1;
                    cur.push(c)
                }
                ',' if depth == 0 => out.push(std::mem::take(&mut cur)),
                _ => cur.push(c),
            }
        }
        out.push(cur);
        return out
            .iter()
            .map(|m| format!("{head}{}", ident(m.trim()).trim_end_matches("::")))
            .filter(|p| !p.ends_with("::"))
            .collect();
    }
    vec![head.trim_end_matches("::").to_string()]
}

/// The inline modules of `code` (`mod tests { … }`): each one's name and the byte span of its body.
fn inline_modules(code: &str) -> Vec<(String, std::ops::Range<usize>)> {
    let mut out = vec![];
    let mut from = 0;
    while let Some(k) = code[from..].find("mod ") {
        let at = from + k;
        from = at + 4;
        if code[..at].chars().next_back().is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        let rest = &code[at + 4..];
        let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        let after = rest[name.len()..].trim_start();
        if name.is_empty() || !after.starts_with('{') {
            continue;
        }
        let open = code.len() - after.len();
        let mut depth = 0;
        for (i, c) in code[open..].char_indices() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        out.push((name.clone(), open..open + i));
                        break;
                    }
                }
                _ => {}
            }
        }
    }
    out
}

/// What a file imports, each as the full module path it points into (`["figures", "style"]`),
/// from `crate::` and `super::` paths. `own` is the file's module path (`["figures", "tables",
/// "paper"]`; a `mod.rs` is its folder's path); a path inside an inline module (`mod tests`)
/// starts from that module.
fn imports(own: &[String], text: &str) -> Vec<(Vec<String>, String)> {
    let code = code_of(text);
    let inline = inline_modules(&code);
    let mut out = vec![];
    let mut i = 0;
    while let Some(k) = code[i..].find(|c: char| c == 'c' || c == 's') {
        let at = i + k;
        i = at + 1;
        let before = code[..at].chars().next_back();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
            continue;
        }
        let rest = &code[at..];
        if !(rest.starts_with("crate::") || rest.starts_with("super::")) {
            continue;
        }
        for path in paths_at(&code, at) {
            let mut parts: Vec<&str> = path.split("::").filter(|p| !p.is_empty()).collect();
            let mut base: Vec<String> = vec![];
            if parts.first() == Some(&"crate") {
                parts.remove(0);
            } else {
                base = own.to_vec();
                base.extend(inline.iter().filter(|(_, span)| span.contains(&at)).map(|(n, _)| n.clone()));
                while parts.first() == Some(&"super") {
                    parts.remove(0);
                    base.pop();
                }
            }
            let mut full = base;
            full.extend(parts.iter().map(|p| p.to_string()));
            let line = code[..at].matches('\n').count() + 1;
            out.push((full, format!("line {line}: {path}")));
        }
    }
    out
}

/// The imports of `text` (a file of module path `own`) that break the floor rule.
fn violations(own: &[String], text: &str) -> Vec<String> {
    let top = own[0].as_str();
    let Some(own_floor) = floor(top) else { return vec![format!("{top}: a module without a floor")] };
    let mut out = vec![];
    for (target, at) in imports(own, text) {
        let Some(t) = target.first().map(String::as_str) else { continue };
        if t == top {
            continue;
        }
        match floor(t) {
            Some(f) if f < own_floor => {}
            Some(f) => out.push(format!("{top} (floor {own_floor}) → {t} (floor {f}), {at}")),
            // `crate::polars`, `crate::burn` re-exports and the like are not modules of ours.
            None if ["polars", "burn"].contains(&t) => {}
            None => out.push(format!("{top} → {t}: a module without a floor, {at}")),
        }
    }
    out
}

/// The module path of a source file relative to `src/`.
fn module_path(rel: &Path) -> Vec<String> {
    let mut parts: Vec<String> =
        rel.iter().map(|c| c.to_string_lossy().trim_end_matches(".rs").to_string()).collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    parts
}

/// The sources: each file's module path and text.
fn sources() -> Vec<(Vec<String>, String, String)> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let files = common::rust_files(&src);
    assert!(files.len() > 40, "the scan found the sources ({} files)", files.len());
    files
        .iter()
        .map(|p| {
            let rel = p.strip_prefix(&src).unwrap();
            (module_path(rel), rel.display().to_string(), std::fs::read_to_string(p).unwrap())
        })
        .filter(|(m, _, _)| !(m.len() == 1 && (m[0] == "lib" || m[0] == "main")))
        .collect()
}

#[test]
fn every_crate_import_points_down() {
    let mut bad = vec![];
    for (own, rel, text) in sources() {
        bad.extend(violations(&own, &text).into_iter().map(|v| format!("{rel}: {v}")));
    }
    assert!(bad.is_empty(), "imports against the layer rule:\n{}", bad.join("\n"));
}

/// Inside each folder, the graph "file a imports sibling file b" (through the folder's facade:
/// a name the `mod.rs` re-exports counts as the file it comes from), and its circles.
fn room_circles(files: &[(Vec<String>, String, String)]) -> Vec<String> {
    // Where each name a facade re-exports comes from: `pub use x::{a, b}` in `m/mod.rs`.
    let mut origin: BTreeMap<(Vec<String>, String), String> = BTreeMap::new();
    let mut folders: BTreeSet<Vec<String>> = BTreeSet::new();
    for (own, rel, text) in files {
        if !rel.ends_with("mod.rs") {
            continue;
        }
        folders.insert(own.clone());
        let code = code_of(text);
        for stmt in code.split(';') {
            let s = stmt.trim();
            let Some(body) = s.strip_prefix("pub use ").or_else(|| s.strip_prefix("use ")) else { continue };
            let body = body.trim();
            let (sub, names) = match body.split_once("::") {
                Some((sub, names)) if !matches!(sub, "crate" | "super" | "std" | "self") => (sub, names),
                _ => continue,
            };
            let names = names.trim().trim_start_matches('{').trim_end_matches('}');
            for n in names.split(',') {
                let n = n.trim();
                let name = n.rsplit(" as ").next().unwrap_or(n).rsplit("::").next().unwrap_or(n).trim();
                if !name.is_empty() {
                    origin.insert((own.clone(), name.to_string()), sub.to_string());
                }
            }
        }
    }
    let mut circles = vec![];
    for folder in &folders {
        let depth = folder.len();
        // Sibling files of the folder (and what they import among each other).
        let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        let siblings: BTreeSet<String> = files
            .iter()
            .filter(|(m, _, _)| m.len() == depth + 1 && m[..depth] == folder[..])
            .map(|(m, _, _)| m[depth].clone())
            .collect();
        for (own, _, text) in files.iter().filter(|(m, _, _)| m.len() > depth && m[..depth] == folder[..]) {
            let from = own[depth].clone();
            for (target, _) in imports(own, text) {
                if target.len() <= depth || target[..depth] != folder[..] {
                    continue;
                }
                let name = &target[depth];
                let to = if siblings.contains(name) {
                    name.clone()
                } else if let Some(sub) = origin.get(&(folder.clone(), name.clone())) {
                    sub.clone()
                } else {
                    continue; // defined in the facade itself
                };
                if to != from && siblings.contains(&to) {
                    edges.entry(from.clone()).or_default().insert(to);
                }
            }
        }
        // A circle: a file that reaches itself.
        for start in &siblings {
            let mut seen = BTreeSet::new();
            let mut stack: Vec<(String, Vec<String>)> = vec![(start.clone(), vec![start.clone()])];
            while let Some((node, path)) = stack.pop() {
                for next in edges.get(&node).into_iter().flatten() {
                    if next == start {
                        let mut ring = path.clone();
                        ring.push(start.clone());
                        // Report each circle once, from its smallest member.
                        if path.iter().all(|p| p >= start) {
                            circles.push(format!("{}: {}", folder.join("/"), ring.join(" → ")));
                        }
                    } else if seen.insert(next.clone()) {
                        let mut p = path.clone();
                        p.push(next.clone());
                        stack.push((next.clone(), p));
                    }
                }
            }
        }
    }
    circles
}

#[test]
fn no_two_files_of_one_module_import_each_other() {
    let circles = room_circles(&sources());
    assert!(circles.is_empty(), "import circles inside a module:\n{}", circles.join("\n"));
}

fn path(p: &str) -> Vec<String> {
    p.split('/').map(str::to_string).collect()
}

#[test]
fn the_checker_catches_an_upward_a_sideways_and_an_unplaced_import() {
    let ppo = path("ppo/train");
    assert!(violations(&ppo, "use crate::nn::Adam;\nuse crate::store::file; // crate::figures").is_empty());
    assert!(violations(&ppo, "let s = \"crate::figures::style\";").is_empty(), "a string is not an import");
    assert_eq!(violations(&ppo, "use crate::figures::style;").len(), 1, "up");
    assert_eq!(violations(&path("rlhf"), "let s = crate::lang::plan::Scale::Quick;").len(), 1, "sideways");
    assert_eq!(violations(&path("envs"), "crate::newthing::f()").len(), 1, "no floor");
    assert_eq!(violations(&path("newthing"), "").len(), 1, "a file of a module without a floor");
    assert_eq!(violations(&ppo, "use crate::{nn::Adam, figures::style};").len(), 1, "inside a group");
    let multi = "use crate::{\n    nn::Adam,\n    analysis::{select, stack},\n};";
    assert_eq!(violations(&ppo, multi).len(), 1, "a group over several lines");
    assert_eq!(
        violations(&path("analysis/curves"), "use super::super::figures::style;").len(),
        1,
        "super::super"
    );
    assert!(violations(&path("figures/tables/paper"), "use super::super::style::method_label;").is_empty());
    let test_module = "mod tests {\n    use super::super::welch;\n}";
    assert!(violations(&path("stats/permutation"), test_module).is_empty(), "inside an inline module");
    assert_eq!(
        violations(&path("analysis/frames"), "use crate::figures::Outputs;").len(),
        1,
        "analysis → figures"
    );
}

#[test]
fn the_circle_finder_sees_two_files_importing_each_other_through_the_facade() {
    let file = |m: &str, rel: &str, text: &str| (path(m), rel.to_string(), text.to_string());
    let room = vec![
        file("room", "room/mod.rs", "mod a;\nmod b;\nmod c;\npub use b::{Thing, other as renamed};"),
        file("room/a", "room/a.rs", "use super::Thing;"),
        file("room/b", "room/b.rs", "use super::c::f;"),
        file("room/c", "room/c.rs", "use crate::room::{\n    a::g,\n};"),
    ];
    let circles = room_circles(&room);
    assert_eq!(circles, ["room: a → b → c → a"], "{circles:?}");
    let open = vec![room[0].clone(), room[1].clone(), room[2].clone(), file("room/c", "room/c.rs", "")];
    assert!(room_circles(&open).is_empty());
}
