//! The synthetic preference teacher of the robotic-control study (Section 5.1, App. C.1):
//! segments of a rollout, a shuffled 50/50 train/test split, and every pair of a minibatch
//! labelled by the true reward (the larger sum wins; a tie goes to the first index).
//!
//! Beyond the paper, [`TeacherConfig`] makes the teacher noisy as in B-Pref (Lee et al., 2021):
//! Bradley–Terry sampling with rationality β, mistakes, skipped and "equal" queries, and a
//! myopic discount. The default is the paper's perfect teacher, which draws no random numbers.

use super::config::{SegmentCut, TeacherConfig};
use crate::loss::math::sigmoid;
use crate::rng::Rng;

/// One training label: `winner` preferred to `loser` with `weight` (1, or ½ for each
/// direction of an "equal" query).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Label {
    /// Index of the preferred item.
    pub winner: usize,
    /// Index of the other.
    pub loser: usize,
    /// Weight of this direction.
    pub weight: f64,
}

impl TeacherConfig {
    /// The teacher's return of a segment with per-step rewards `r`: `Σ_t γ^(H−1−t) r_t`.
    pub fn segment_return(&self, r: &[f64]) -> f64 {
        if self.gamma == 1.0 {
            return r.iter().sum();
        }
        r.iter().rev().fold((0.0, 1.0), |(acc, w), &x| (acc + w * x, w * self.gamma)).0
    }

    /// Labels every pair `(i, j)`, `i < j`, of a minibatch with teacher returns `returns`.
    /// Returns the labels and the number of queries kept (the loss's normaliser). The perfect
    /// teacher gives [`label_pairs`] with weight 1 and draws nothing from `rng`.
    pub fn label(&self, returns: &[f64], rng: &mut Rng) -> (Vec<Label>, usize) {
        let mut out = Vec::with_capacity(returns.len() * returns.len().saturating_sub(1) / 2);
        let mut queries = 0;
        for i in 0..returns.len() {
            for j in i + 1..returns.len() {
                let (ri, rj) = (returns[i], returns[j]);
                if self.skip_threshold.is_some_and(|t| ri.max(rj) < t) {
                    continue;
                }
                queries += 1;
                if (ri - rj).abs() < self.equal_threshold {
                    out.push(Label { winner: i, loser: j, weight: 0.5 });
                    out.push(Label { winner: j, loser: i, weight: 0.5 });
                    continue;
                }
                let mut i_wins = match self.beta {
                    None => ri >= rj,
                    Some(b) => rng.uniform() < sigmoid(b * (ri - rj)),
                };
                if self.mistake > 0.0 && rng.uniform() < self.mistake {
                    i_wins = !i_wins;
                }
                let (winner, loser) = if i_wins { (i, j) } else { (j, i) };
                out.push(Label { winner, loser, weight: 1.0 });
            }
        }
        (out, queries)
    }
}

/// A segment: `len` consecutive steps of one episode, starting at `start`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Segment {
    /// First step index in the rollout.
    pub start: usize,
    /// Steps.
    pub len: usize,
}

/// Cuts a rollout into segments of `len` steps as `cut` says (`dones[t]`: the episode ended
/// after step t). [`SegmentCut::Episode`]: segments never cross an episode boundary, and a
/// shorter tail of an episode is dropped; [`SegmentCut::Rollout`]: consecutive blocks of the
/// whole rollout.
pub fn segments(dones: &[bool], len: usize, cut: SegmentCut) -> Vec<Segment> {
    assert!(len > 0, "segment length must be positive");
    if cut == SegmentCut::Rollout {
        return (0..dones.len() / len).map(|k| Segment { start: k * len, len }).collect();
    }
    let mut out = vec![];
    let mut start = 0;
    for (t, &done) in dones.iter().enumerate() {
        if t + 1 - start == len {
            out.push(Segment { start, len });
            start = t + 1;
        }
        if done {
            start = t + 1;
        }
    }
    out
}

/// Shuffles `items` and splits them into a train and a test half (train gets the extra one).
pub fn split_half<T: Copy>(items: &[T], rng: &mut Rng) -> (Vec<T>, Vec<T>) {
    let mut v = items.to_vec();
    for i in (1..v.len()).rev() {
        v.swap(i, rng.below(i + 1));
    }
    let test = v.split_off(v.len().div_ceil(2));
    (v, test)
}

/// Every pair `(i, j)`, `i < j`, of a minibatch of `n` items with true returns `returns`,
/// ordered `(winner, loser)`: the larger return wins, a tie goes to `i`.
pub fn label_pairs(returns: &[f64]) -> Vec<(usize, usize)> {
    let n = returns.len();
    let mut out = Vec::with_capacity(n * n.saturating_sub(1) / 2);
    for i in 0..n {
        for j in i + 1..n {
            out.push(if returns[j] > returns[i] { (j, i) } else { (i, j) });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_pairs_are_labelled_by_the_true_reward_with_ties_to_the_first() {
        let pairs = label_pairs(&[1.0, 3.0, 3.0, -2.0]);
        assert_eq!(pairs.len(), 6);
        assert_eq!(pairs, vec![(1, 0), (2, 0), (0, 3), (1, 2), (1, 3), (2, 3)]);
        assert_eq!(label_pairs(&[0.5; 64]).len(), 2016);
    }

    #[test]
    fn the_default_teacher_is_the_papers_and_draws_nothing() {
        let returns = [1.0, 3.0, 3.0, -2.0];
        let mut rng = Rng::new(9);
        let before = rng.clone();
        let (labels, queries) = TeacherConfig::default().label(&returns, &mut rng);
        assert_eq!(rng, before);
        assert_eq!(queries, 6);
        let pairs: Vec<(usize, usize)> = labels.iter().map(|l| (l.winner, l.loser)).collect();
        assert_eq!(pairs, label_pairs(&returns));
        assert!(labels.iter().all(|l| l.weight == 1.0));
    }

    #[test]
    fn noisy_teacher_skips_equalises_and_flips_as_configured() {
        let t = TeacherConfig { skip_threshold: Some(0.0), equal_threshold: 0.5, ..TeacherConfig::default() };
        // Pairs of [-1, -2, 1, 1.2]: (0,1) skipped (both < 0); (2,3) equal; the rest strict.
        let (labels, queries) = t.label(&[-1.0, -2.0, 1.0, 1.2], &mut Rng::new(0));
        assert_eq!(queries, 5);
        assert_eq!(labels.len(), 6);
        assert!(labels.contains(&Label { winner: 2, loser: 3, weight: 0.5 }));
        assert!(labels.contains(&Label { winner: 3, loser: 2, weight: 0.5 }));
        // Mistake 1 flips every label.
        let flip = TeacherConfig { mistake: 1.0, ..TeacherConfig::default() };
        let (labels, _) = flip.label(&[0.0, 1.0], &mut Rng::new(0));
        assert_eq!((labels[0].winner, labels[0].loser), (0, 1));
        // β sampling: the empirical rate of i ≻ j matches σ(β Δ).
        let bt = TeacherConfig { beta: Some(2.0), ..TeacherConfig::default() };
        let mut rng = Rng::new(1);
        let n = 20_000;
        let wins = (0..n).filter(|_| bt.label(&[0.5, 0.0], &mut rng).0[0].winner == 0).count();
        let p = wins as f64 / n as f64;
        assert!((p - sigmoid(1.0)).abs() < 0.015, "{p} vs {}", sigmoid(1.0));
    }

    #[test]
    fn myopic_returns_weight_the_last_step_most() {
        let t = TeacherConfig { gamma: 0.5, ..TeacherConfig::default() };
        assert_eq!(t.segment_return(&[1.0, 1.0, 1.0]), 0.25 + 0.5 + 1.0);
        assert_eq!(TeacherConfig::default().segment_return(&[1.0, 2.0]), 3.0);
    }

    #[test]
    fn bad_teacher_settings_name_the_key() {
        for (t, key) in [
            (TeacherConfig { beta: Some(0.0), ..TeacherConfig::default() }, "teacher.beta"),
            (TeacherConfig { mistake: 1.5, ..TeacherConfig::default() }, "teacher.mistake"),
            (TeacherConfig { equal_threshold: -1.0, ..TeacherConfig::default() }, "teacher.equal_threshold"),
            (TeacherConfig { gamma: 0.0, ..TeacherConfig::default() }, "teacher.gamma"),
        ] {
            let e = t.validate().unwrap_err().to_string();
            assert!(e.contains(key), "{e}");
        }
        assert!(TeacherConfig::default().validate().is_ok());
    }

    #[test]
    fn segments_cut_by_episode_never_cross_an_episode_boundary() {
        // Episodes end after steps 4 and 6.
        let dones = [false, false, false, false, true, false, true, false, false, false];
        let s = segments(&dones, 2, SegmentCut::Episode);
        assert_eq!(
            s,
            vec![
                Segment { start: 0, len: 2 },
                Segment { start: 2, len: 2 },
                Segment { start: 5, len: 2 },
                Segment { start: 7, len: 2 }
            ]
        );
        assert_eq!(segments(&dones, 1, SegmentCut::Episode).len(), 10);
        for seg in segments(&dones, 3, SegmentCut::Episode) {
            assert!(!dones[seg.start..seg.start + seg.len - 1].iter().any(|&d| d), "{seg:?}");
        }
    }

    #[test]
    fn segments_cut_by_rollout_tile_it_across_episode_boundaries() {
        let dones = [false, false, false, false, true, false, true, false, false, false];
        let starts =
            |len| segments(&dones, len, SegmentCut::Rollout).iter().map(|s| s.start).collect::<Vec<_>>();
        // Blocks of 3 from step 0; the block 3..6 holds the end of the first episode (step 4).
        assert_eq!(starts(3), vec![0, 3, 6]);
        assert_eq!(starts(2), vec![0, 2, 4, 6, 8]);
        // Episodes of 5 steps and segments of 25: inside episodes nothing fits, a rollout cut
        // still gives ⌊2048 / 25⌋ segments, and for one-step segments the cuts agree.
        let short: Vec<bool> = (0..2048).map(|t| t % 5 == 4).collect();
        assert!(segments(&short, 25, SegmentCut::Episode).is_empty());
        assert_eq!(segments(&short, 25, SegmentCut::Rollout).len(), 81);
        assert_eq!(segments(&short, 1, SegmentCut::Rollout), segments(&short, 1, SegmentCut::Episode));
    }

    #[test]
    fn train_and_test_halves_are_disjoint_and_cover_everything() {
        let items: Vec<usize> = (0..101).collect();
        let (train, test) = split_half(&items, &mut Rng::new(3));
        assert_eq!((train.len(), test.len()), (51, 50));
        let mut all: Vec<usize> = train.iter().chain(&test).copied().collect();
        all.sort();
        assert_eq!(all, items);
    }
}
