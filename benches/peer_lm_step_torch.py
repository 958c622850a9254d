"""PyTorch peer of `cargo bench --bench lm_step`: the same model (byte vocabulary 259, d 64,
4 heads, 2 pre-LN blocks, d_ff 256, GELU, learned positions, untied head) and the same work per
step: a preference step on 32 pairs ([64, LEN] forward, masked response log-probabilities, the
DPO loss, backward, Adam) and a frozen forward. Optional; never needed by tests.

    python benches/peer_lm_step_torch.py --len 94 --threads 1
"""
import argparse
import time

import torch
import torch.nn as nn
import torch.nn.functional as F


class Lm(nn.Module):
    def __init__(self, vocab=259, d=64, heads=4, layers=2, ff=256, max_len=128):
        super().__init__()
        self.tok = nn.Embedding(vocab, d)
        self.pos = nn.Embedding(max_len, d)
        layer = nn.TransformerEncoderLayer(d, heads, ff, dropout=0.0, activation="gelu", batch_first=True, norm_first=True)
        self.blocks = nn.TransformerEncoder(layer, layers, enable_nested_tensor=False)
        self.norm = nn.LayerNorm(d)
        self.head = nn.Linear(d, vocab)

    def forward(self, x):
        t = x.shape[1]
        h = self.tok(x) + self.pos(torch.arange(t)).unsqueeze(0)
        mask = nn.Transformer.generate_square_subsequent_mask(t)
        return self.head(self.norm(self.blocks(h, mask=mask, is_causal=True)))


def seq_logprob(model, inputs, targets, mask):
    lp = F.log_softmax(model(inputs), -1).gather(2, targets.unsqueeze(2)).squeeze(2)
    return (lp * mask).sum(1)


def best_of(f, n):
    f()
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--len", type=int, default=94)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--runs", type=int, default=20)
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    torch.manual_seed(0)
    model = Lm()
    opt = torch.optim.Adam(model.parameters(), lr=1e-4)
    rows, t = 64, a.len
    inputs = torch.randint(0, 256, (rows, t))
    targets = torch.randint(0, 256, (rows, t))
    mask = (torch.rand(rows, t) < 0.5).float()
    with torch.no_grad():
        ref = seq_logprob(model, inputs, targets, mask)

    def step():
        lp = seq_logprob(model, inputs, targets, mask)
        h = (lp[:32] - ref[:32]) - (lp[32:] - ref[32:])
        loss = -F.logsigmoid(0.1 * h).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()

    def frozen():
        with torch.no_grad():
            seq_logprob(model, inputs, targets, mask)

    tokens = rows * t
    for name, f in [("preference_step/Dpo", step), ("frozen_forward_logprobs", frozen)]:
        s = best_of(f, a.runs)
        print(f"torch {torch.__version__} threads={a.threads} {name}: {s * 1e3:.2f} ms  {tokens / s:,.0f} tokens/s")


if __name__ == "__main__":
    main()
