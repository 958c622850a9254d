//! Helpers shared by the integration tests: frames built by hand, and the walk over the
//! crate's sources that the architecture tests share. Each test binary uses some of them.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use polars::prelude::*;

/// Every `.rs` file under `dir`, sorted.
pub fn rust_files(dir: &Path) -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }
    let mut out = vec![];
    walk(dir, &mut out);
    out.sort();
    out
}

/// The frames one under another (all with the same columns); panics on none.
pub fn stack(frames: Vec<DataFrame>) -> DataFrame {
    let mut it = frames.into_iter();
    let mut all = it.next().expect("at least one frame");
    for f in it {
        all.vstack_mut_owned(f).expect("frames with the same columns");
    }
    all
}

/// A plot as drawn: the texts and the polylines (per stroke colour) of its SVG, and the pixels
/// of the same drawing as a bitmap, so that a test can check what a figure shows, not only that
/// a file was written.
pub struct Drawn {
    /// Every `<text>` of the SVG, in order (`&apos;` as `'`).
    pub texts: Vec<String>,
    /// The number of `<polyline>` per stroke colour (`#RRGGBB`).
    pub lines: std::collections::BTreeMap<String, usize>,
    /// The bitmap's pixels (RGB), row by row.
    pub pixels: Vec<[u8; 3]>,
}

/// Renders `plot` at `size` as the figures are written ([`adapref::figures::render_png_svg`]:
/// a PNG, checked by its signature, and an SVG), and once more into a bitmap in memory.
pub fn drawn(plot: &impl adapref::figures::Plot, size: (u32, u32)) -> Drawn {
    use plotters::prelude::{BitMapBackend, IntoDrawingArea, WHITE};
    let dir = tempfile::tempdir().unwrap();
    let files = adapref::figures::render_png_svg(&dir.path().join("fig"), size, plot).unwrap();
    let png = std::fs::read(&files[0]).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "a PNG");
    let svg = std::fs::read_to_string(&files[1]).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"), "an SVG");
    let mut texts = vec![];
    for part in svg.split("<text").skip(1) {
        let body = part.split_once('>').map_or("", |(_, b)| b);
        texts.push(body.split("</text>").next().unwrap_or("").trim().replace("&apos;", "'"));
    }
    let mut lines = std::collections::BTreeMap::new();
    for part in svg.split("<polyline").skip(1) {
        let tag = part.split('>').next().unwrap_or("");
        if let Some(c) = tag.split("stroke=\"").nth(1).and_then(|s| s.get(..7)) {
            *lines.entry(c.to_string()).or_insert(0) += 1;
        }
    }
    let mut buffer = vec![0u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, size).into_drawing_area();
        root.fill(&WHITE).unwrap();
        plot.draw(&root).unwrap();
        root.present().unwrap();
    }
    let pixels = buffer.chunks(3).map(|p| [p[0], p[1], p[2]]).collect();
    Drawn { texts, lines, pixels }
}

impl Drawn {
    /// Whether some text of the figure contains `s`.
    pub fn has_text(&self, s: &str) -> bool {
        self.texts.iter().any(|t| t.contains(s))
    }

    /// The polylines stroked in `c`.
    pub fn lines_in(&self, c: plotters::style::RGBColor) -> usize {
        self.lines.get(&format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)).copied().unwrap_or(0)
    }

    /// The pixels exactly of colour `c`.
    pub fn pixels_of(&self, c: plotters::style::RGBColor) -> usize {
        self.pixels.iter().filter(|p| **p == [c.0, c.1, c.2]).count()
    }

    /// The share of pixels that are not white.
    pub fn ink(&self) -> f64 {
        self.pixels.iter().filter(|p| **p != [255, 255, 255]).count() as f64 / self.pixels.len() as f64
    }
}

/// A converted run of the authors' code under `root/<folder>/<set>/<env>-<method>-s<seed>/`, as
/// `benches/authors/run_authors.py` writes it: evaluations `returns` at 10k, 20k, … and a
/// reward-model stage at each of those timesteps with `tau_at_min` pairs at τ0 (NaN for Pref)
/// and a mean τ of `tau_mean` (one per stage; `&[]` for 1 at every stage).
pub fn authors_run(
    root: &Path,
    folder: &str,
    set: &str,
    run: (&str, &str, u64),
    returns: &[f64],
    tau_at_min: f64,
    tau_mean: &[f64],
) {
    let tau_mean = if tau_mean.is_empty() { vec![1.0; returns.len()] } else { tau_mean.to_vec() };
    assert_eq!(tau_mean.len(), returns.len(), "one mean τ per stage");
    let (env, method, seed) = run;
    let dir = root.join(folder).join(set).join(format!("{env}-{method}-s{seed}"));
    std::fs::create_dir_all(&dir).unwrap();
    let t: Vec<u64> = (1..=returns.len() as u64).map(|k| 10_000 * k).collect();
    let n = returns.len();
    let prov = serde_json::json!({
        "task": env, "method": method, "seed": seed,
        "settings": {"rl_steps": 10_000 * n as u64},
    });
    let mut stages = df!(
        "timesteps" => t.clone(),
        "rm_accuracy" => vec![0.9; n],
        "rm_ece" => vec![0.01; n],
        "tau_mean" => tau_mean,
        "tau_at_min" => vec![tau_at_min; n],
        "tau_at_max" => vec![0.0; n],
    )
    .unwrap();
    adapref::store::write_parquet(&mut stages, &dir.join("stages.parquet"), &prov).unwrap();
    let mut evals = df!(
        "timesteps" => t,
        "eval/mean_return" => returns,
        "eval/std_return" => vec![1.0; n],
        "eval/mean_length" => vec![1000.0; n],
    )
    .unwrap();
    adapref::store::write_parquet(&mut evals, &dir.join("evals.parquet"), &prov).unwrap();
}

/// Our HalfCheetah curves for `method` in set `set`: seed `s` (0–4) at `base + 10 s` every
/// 10,240 steps up to 200k, and 1e4 past 102,400, which a comparison at the authors' 100k budget
/// must not count.
pub fn ours_curves(set: &str, method: &str, base: f64) -> DataFrame {
    let frames = (0..5u64)
        .map(|seed| {
            let t: Vec<f64> = (1..=20).map(|k| 10_240.0 * k as f64).collect();
            let r: Vec<f64> =
                t.iter().map(|&t| if t <= 102_400.0 { base + 10.0 * seed as f64 } else { 1e4 }).collect();
            let n = t.len();
            DataFrame::new_infer_height(vec![
                Column::new("set".into(), vec![set; n]),
                Column::new("env".into(), vec!["half-cheetah"; n]),
                Column::new("method".into(), vec![method; n]),
                Column::new("seed".into(), vec![seed; n]),
                Column::new("timesteps".into(), t),
                Column::new("mean_return".into(), r),
                Column::new("mean_length".into(), vec![1000.0; n]),
            ])
            .unwrap()
        })
        .collect();
    stack(frames)
}
