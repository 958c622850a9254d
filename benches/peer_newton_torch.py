"""Side-by-side peer for `cargo bench --bench tau_solver`: the authors' vectorised projected
Newton for τ, written in PyTorch as their reference code does it (log(2σ(x) + 1e-8), Hessian
floored at 1e-8), on CPU with one thread, over the same 1M pairs (d ~ N(0, 2²)).

Optional; never needed by the tests. Set up and run:
    python3 -m venv /tmp/peer && /tmp/peer/bin/pip install numpy torch
    /tmp/peer/bin/python benches/peer_newton_torch.py
"""

import math
import time

import torch

torch.set_num_threads(1)
N = 1 << 20
TAU0, TAU_MAX, RHO0 = 0.1, 5.0, 0.1


def newton(d, iters):
    tau = torch.ones_like(d)
    for _ in range(iters):
        x = d / tau
        s = torch.sigmoid(x)
        grad = -torch.log(2 * s + 1e-8) + (1 - s) * x + RHO0
        hess = torch.clamp(s * (1 - s) * d * d / tau**3, min=1e-8)
        tau = torch.clamp(tau - grad / hess, TAU0, TAU_MAX)
    return tau


def copy(d, out):
    out.copy_(d)
    return out


def rate(fn, repeats=20):
    fn()  # warm up
    best = math.inf
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return N / best / 1e6


for dtype in (torch.float64, torch.float32):
    g = torch.Generator().manual_seed(0)
    d = 2.0 * torch.randn(N, generator=g, dtype=dtype)
    out = torch.empty_like(d)
    name = str(dtype).replace("torch.", "")
    print(f"{name} copy      {rate(lambda: copy(d, out)):10.1f} Mpairs/s")
    for k in (3, 5):
        print(f"{name} newton{k}   {rate(lambda: newton(d, k)):10.1f} Mpairs/s")
    ref = newton(d.double(), 60)
    exact = torch.clamp(d.double().abs() / 0.9434431175778435, TAU0, TAU_MAX)
    print(f"{name} max |newton60 - exact| / exact = {((ref - exact).abs() / exact).max().item():.2e}")
