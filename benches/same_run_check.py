"""Do two finished run directories with the same config hold the same numbers?

The paper-scale study plans `matched/half-cheetah-pref-sK` with exactly the config of
`seg1/half-cheetah-pref-sK` (K = 0..4), made in another session by another pool: the pair is a
determinism check at full scale (3M timesteps, 300 evaluations, 1,465 reward-model stages).

    python benches/same_run_check.py data/paper/rlhf/seg1 data/paper/rlhf/matched half-cheetah-pref-s0 …

For each run it compares `config.toml` byte for byte, then every frame (`evals`, `updates`,
`stages`, `pairs`) column by column for exact equality (NaN equals NaN), leaving out the wall-clock columns
(`eval/seconds`, `charts/SPS`), and prints one line per frame: identical, or the first row and
column that differ with both values and the largest difference. Exit status 1 when any differs.
Needs polars (`pip install polars`); the project's tests never call it.
"""

import sys
from pathlib import Path

import polars as pl

FRAMES = ["evals", "updates", "stages", "pairs"]
WALL_CLOCK = {"eval/seconds", "charts/SPS"}


def compare_frame(a: Path, b: Path) -> str | None:
    """None when the frames are exactly equal outside the wall-clock columns, else why not."""
    fa, fb = pl.read_parquet(a), pl.read_parquet(b)
    if fa.columns != fb.columns:
        return f"columns differ: {fa.columns} against {fb.columns}"
    if fa.height != fb.height:
        return f"{fa.height} rows against {fb.height}"
    for col in fa.columns:
        if col in WALL_CLOCK:
            continue
        sa, sb = fa[col], fb[col]
        if sa.dtype != sb.dtype:
            return f"{col}: dtype {sa.dtype} against {sb.dtype}"
        if sa.dtype.is_float():
            # Exact equality, with NaN equal to NaN.
            differ = sa.ne_missing(sb) & ~(sa.is_nan() & sb.is_nan()).fill_null(False)
        else:
            differ = sa.ne_missing(sb)
        if differ.any():
            row = int(differ.arg_max())
            gap = ""
            if sa.dtype.is_numeric():
                gap = f", largest |difference| {(sa - sb).abs().max():.3g}"
            return f"{col}: first differs at row {row} ({sa[row]!r} against {sb[row]!r}){gap}"
    return None


def main(argv: list[str]) -> int:
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    left, right, runs = Path(argv[0]), Path(argv[1]), argv[2:]
    differs = 0
    for run in runs:
        a, b = left / run, right / run
        for d in (a, b):
            if not (d / "done.json").exists():
                print(f"{d}: not finished (no done.json); expected a finished run directory")
                return 2
        if (a / "config.toml").read_bytes() != (b / "config.toml").read_bytes():
            print(f"{run}: config.toml differs, so the runs are not meant to be equal")
            differs += 1
            continue
        for frame in FRAMES:
            why = compare_frame(a / f"{frame}.parquet", b / f"{frame}.parquet")
            print(f"{run} {frame}: {'identical' if why is None else why}")
            differs += why is not None
    return 1 if differs else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
