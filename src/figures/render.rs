//! A side view of a rollout as an animated GIF (plotters, `bitmap_gif`): capsules drawn as
//! thick segments in the x–z plane, the camera following the torso.

use std::path::Path;

use plotters::prelude::*;

use crate::envs::{Env, Locomotion, Snapshot};
use crate::store::{StoreError, with_atomic_path};

/// Frame size, pixels.
const SIZE: (u32, u32) = (480, 320);
/// Metres shown across the frame.
const SPAN: f64 = 4.0;

/// Records a snapshot of `env` every `every` steps for `steps` steps of `policy` (stopping at
/// the end of the episode) and writes them to `path` as a GIF at the env's real-time speed.
pub fn render_gif(
    env: &mut Locomotion,
    seed: u64,
    steps: usize,
    every: usize,
    mut policy: impl FnMut(&[f64]) -> Vec<f64>,
    path: &Path,
) -> Result<usize, StoreError> {
    let every = every.max(1);
    let mut obs = env.reset(Some(seed));
    let mut frames = vec![env.snapshot()];
    for t in 1..=steps {
        let s = env
            .step(&policy(&obs))
            .map_err(|e| StoreError::Plot { path: path.into(), message: e.to_string() })?;
        obs = s.obs;
        if t % every == 0 {
            frames.push(env.snapshot());
        }
        if s.terminated || s.truncated {
            break;
        }
    }
    let delay = (1000.0 * crate::envs::DT * every as f64).round() as u32;
    super::register_fonts();
    let plot_err = |e: String| StoreError::Plot { path: path.into(), message: e };
    with_atomic_path(path, |tmp| {
        let root =
            BitMapBackend::gif(tmp, SIZE, delay).map_err(|e| plot_err(e.to_string()))?.into_drawing_area();
        for (i, f) in frames.iter().enumerate() {
            draw_frame(&root, f, i * every).map_err(plot_err)?;
            root.present().map_err(|e| plot_err(e.to_string()))?;
        }
        Ok(())
    })?;
    Ok(frames.len())
}

/// Draws the current state of `env` to a PNG (a still of [`render_gif`]'s view).
pub fn render_png(env: &Locomotion, step: usize, path: &Path) -> Result<(), StoreError> {
    super::register_fonts();
    let plot_err = |e: String| StoreError::Plot { path: path.into(), message: e };
    with_atomic_path(path, |tmp| {
        let root = BitMapBackend::new(tmp, SIZE).into_drawing_area();
        draw_frame(&root, &env.snapshot(), step).map_err(plot_err)?;
        root.present().map_err(|e| plot_err(e.to_string()))
    })
}

/// Draws the current state of `env` into an RGB image, `height × width × 3` bytes row by row
/// (the view of [`render_png`]; what the Python env's `render()` returns). Returns the bytes
/// with `(height, width)`.
pub fn render_rgb(env: &Locomotion, step: usize) -> Result<(Vec<u8>, (usize, usize)), String> {
    super::register_fonts();
    let mut buf = vec![0u8; SIZE.0 as usize * SIZE.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, SIZE).into_drawing_area();
        draw_frame(&root, &env.snapshot(), step)?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok((buf, (SIZE.1 as usize, SIZE.0 as usize)))
}

fn draw_frame<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    f: &Snapshot,
    step: usize,
) -> Result<(), String> {
    let e = |x: &dyn std::fmt::Display| x.to_string();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let cx = f.segments.first().map(|s| 0.5 * (s.0[0] + s.1[0])).unwrap_or(0.0);
    let scale = SIZE.0 as f64 / SPAN;
    let ground = SIZE.1 as f64 * 0.85;
    let px = |x: f64, z: f64| ((SIZE.0 as f64 / 2.0 + (x - cx) * scale) as i32, (ground - z * scale) as i32);
    root.draw(&PathElement::new([(0, ground as i32), (SIZE.0 as i32, ground as i32)], BLACK.stroke_width(2)))
        .map_err(|x| e(&x))?;
    // Tick marks every metre show the motion.
    let first = (cx - SPAN / 2.0).floor() as i64;
    for m in first..=first + SPAN as i64 + 1 {
        let (x, y) = px(m as f64, 0.0);
        root.draw(&PathElement::new([(x, y), (x, y + 8)], BLACK.stroke_width(1))).map_err(|x| e(&x))?;
    }
    let colour = RGBColor(0xd6, 0x27, 0x28);
    for &(a, b, r) in &f.segments {
        let w = ((2.0 * r * scale).round() as u32).max(2);
        let (pa, pb) = (px(a[0], a[2]), px(b[0], b[2]));
        root.draw(&PathElement::new([pa, pb], colour.mix(0.85).stroke_width(w))).map_err(|x| e(&x))?;
        for p in [pa, pb] {
            root.draw(&Circle::new(p, w / 2, colour.mix(0.85).filled())).map_err(|x| e(&x))?;
        }
    }
    root.draw(&Text::new(format!("step {step}   x = {cx:.2} m"), (10, 10), (super::FAMILY, 16)))
        .map_err(|x| e(&x))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::{EnvName, make};

    #[test]
    fn gif_of_a_short_rollout_is_written() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("hopper.gif");
        let mut env = make(EnvName::Hopper);
        let frames = render_gif(&mut env, 0, 20, 5, |_| vec![0.0; 3], &path).unwrap();
        assert_eq!(frames, 5);
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[..6], b"GIF89a");
    }

    #[test]
    fn rgb_frame_has_the_robot_in_its_colour_on_white() {
        let mut env = make(EnvName::Hopper);
        env.reset(Some(0));
        let (rgb, (h, w)) = render_rgb(&env, 0).unwrap();
        assert_eq!((h, w, rgb.len()), (320, 480, 320 * 480 * 3));
        let pixels: Vec<&[u8]> = rgb.chunks(3).collect();
        let white = pixels.iter().filter(|p| **p == [255u8, 255, 255]).count();
        let red = pixels.iter().filter(|p| p[0] > 200 && p[1] < 120 && p[2] < 120).count();
        assert!(white > pixels.len() / 2, "background is white: {white} of {}", pixels.len());
        assert!(red > 200, "the robot is drawn in its red: {red} pixels");
    }
}
