"""PyBullet's side of `cargo run --example parity_trace -- <env> <steps> long`: the committed
action file from seed 0's reset, torso z (minus its initial value), pitch and joint angles every
10 steps of the first episode. Optional, for debugging parity.

    /tmp/pyb/bin/python trace.py ant 300
"""

import os
import sys

import numpy as np

import pyb

name, steps = sys.argv[1], int(sys.argv[2])
acts = np.loadtxt(os.path.join(os.path.dirname(__file__), "..", "..", "tests", "fixtures", f"actions_{name}.csv"),
                  delimiter=",", ndmin=2)
env = pyb.make(name, 0)
env.reset()
for t, a in enumerate(acts[:steps]):
    o, r, d, _ = env.step(a)
    if t % 10 == 0 or d:
        q = " ".join("%6.3f" % j.get_position() for j in env.robot.ordered_joints)
        print("%4d z %6.3f pitch %6.3f q %s %s" % (t, o[0], o[7], q, "END" if d else ""))
    if d:
        break
