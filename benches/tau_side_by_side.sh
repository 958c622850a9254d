#!/usr/bin/env bash
# τ solving, adapref (criterion) then the PyTorch peer, back to back on the same machine.
# Usage: PEER_PYTHON=/path/to/venv/bin/python bash benches/tau_side_by_side.sh
# (the peer needs `pip install numpy torch`; without PEER_PYTHON only adapref runs).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo bench --bench tau_solver 2>&1 | grep -E "^tau|thrpt:" | grep -v "%"
if [ -n "${PEER_PYTHON:-}" ]; then
  "$PEER_PYTHON" benches/peer_newton_torch.py
fi
