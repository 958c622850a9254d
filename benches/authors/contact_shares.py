"""Which body parts of the cheetah touch the floor in same-policy recordings (optional; never
needed by tests).

HalfCheetah's alive term is +1 only while |pitch| < 1 and none of the thighs and shins touches
the floor (SPEC §2; `AliveRule::PitchAndNoContact`). The observation carries each part's floor
contact (its last six entries, PyBullet's `foot_list` order: ffoot, fshin, fthigh, bfoot, bshin,
bthigh) and the pitch (entry 7), so a recording of `same_policy_rollouts.py` tells which part
sets the term. For each recording this prints the share of steps with each part on the floor, the
share with any thigh or shin down, with |pitch| >= 1, and with the alive term at +1; then the
posture: the median torso height (entry 0, z − z0) and the median angles (rad) of the front shin
and foot joints, decoded from entries 16 and 18 (PyBullet's `current_relative_position`,
2 (q − mid) / (hi − lo), over the MJCF ranges fshin [−1.2, 1.1], ffoot [−3.1, −0.3]).

    ~/.venvs/authors/bin/python benches/authors/contact_shares.py /scratch/*.on-*.parquet

The recordings are the ones `same_policy.sh` and `early_gaits.sh` leave in their WORK folder
(17 MB each, not committed).
"""
import argparse
import os
import sys

import numpy as np
import pyarrow.parquet as pq

PARTS = ["ffoot", "fshin", "fthigh", "bfoot", "bshin", "bthigh"]
BODY = [1, 2, 4, 5]  # the thighs and shins: a contact of any of them sets the alive term to -1
CONTACT0, PITCH, Z = 20, 7, 0  # observation indices (26 entries)
JOINTS = {"fshin angle": (16, -1.2, 1.1), "ffoot angle": (18, -3.1, -0.3)}  # entry, range


def levels(obs, alive):
    """The contact shares, posture and alive share of steps `obs` (n × 26 observations) with their
    alive terms `alive` (n); `hold_pose.py` reports the same levels."""
    obs, alive = np.asarray(obs, np.float64), np.asarray(alive, np.float64)
    contact = obs[:, CONTACT0:CONTACT0 + 6] > 0
    row = {p: float(contact[:, i].mean()) for i, p in enumerate(PARTS)}
    row["thigh or shin"] = float(contact[:, BODY].any(axis=1).mean())
    row["|pitch| >= 1"] = float((np.abs(obs[:, PITCH]) >= 1).mean())
    row["alive +1"] = float((alive > 0).mean())
    row["torso z"] = float(np.median(obs[:, Z]))
    for name, (k, lo, hi) in JOINTS.items():
        row[name] = float(np.median(lo + (obs[:, k] + 1) / 2 * (hi - lo)))
    return row


def shares(path):
    t = pq.read_table(path)
    obs_cols = [f"obs_{i}" for i in range(CONTACT0 + 6)]
    missing = [c for c in obs_cols + ["alive"] if c not in set(t.schema.names)]
    if missing:
        sys.exit(f"{path}: not a HalfCheetah recording (missing {missing[:3]}...)")
    d = t.select(obs_cols + ["alive"]).to_pydict()
    return levels(np.array([d[c] for c in obs_cols]).T, d["alive"])


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("recordings", nargs="+", help="recordings NAME.on-ROBOT.parquet of same_policy_rollouts.py")
    args = p.parse_args()
    missing = [r for r in args.recordings if not os.path.isfile(r)]
    if missing:
        sys.exit(f"no such recording: {missing[0]}")
    cols = PARTS + ["thigh or shin", "|pitch| >= 1", "alive +1", "torso z"] + list(JOINTS)
    print("| recording | " + " | ".join(cols) + " |")
    print("|---|" + "---:|" * len(cols))
    for r in sorted(args.recordings):
        row = shares(r)
        name = os.path.basename(r).removesuffix(".parquet")
        print(f"| {name} | " + " | ".join(f"{row[c]:+.3f}" if c in JOINTS or c == "torso z" else f"{row[c]:.2f}" for c in cols) + " |")


if __name__ == "__main__":
    main()
