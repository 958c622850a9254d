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
