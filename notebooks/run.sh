#!/usr/bin/env bash
# Executes every notebook headless with the evcxr Rust kernel, renders each to HTML under
# reports/, then writes reports/index.html with every figure and table (`adapref report`).
# A failing cell fails the script. Tools are installed once under ~/.cache/adapref/ and reused:
#   evcxr_jupyter 0.22.0 (cargo install, ~7 min cold), a Python venv with nbconvert + ipykernel,
#   and EVCXR_TMPDIR, where evcxr builds adapref's dependencies (~6 min cold, then cached).
set -euo pipefail
cd "$(dirname "$0")/.."
CACHE="${ADAPREF_CACHE:-$HOME/.cache/adapref}"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$CACHE/target}"
export EVCXR_TMPDIR="${EVCXR_TMPDIR:-$CACHE/evcxr-tmp}"
mkdir -p "$EVCXR_TMPDIR"
if [ ! -x "$CACHE/evcxr/bin/evcxr_jupyter" ]; then
  echo "installing evcxr_jupyter 0.22.0 into $CACHE/evcxr"
  CARGO_TARGET_DIR="$CACHE/evcxr-build" cargo install --locked evcxr_jupyter@0.22.0 --root "$CACHE/evcxr"
fi
if [ ! -x "$CACHE/nbvenv/bin/jupyter-nbconvert" ]; then
  echo "creating the notebook venv in $CACHE/nbvenv"
  python3 -m venv "$CACHE/nbvenv"
  "$CACHE/nbvenv/bin/pip" install --quiet nbconvert nbclient ipykernel
fi
export PATH="$CACHE/evcxr/bin:$CACHE/nbvenv/bin:$PATH"
evcxr_jupyter --install > /dev/null
# evcxr's compiled cells link libstd dynamically through a relative rpath that misses the
# toolchain when EVCXR_TMPDIR is under $HOME; point the loader at the toolchain directly.
export LD_LIBRARY_PATH="$(rustc --print sysroot)/lib/rustlib/$(rustc -vV | sed -n 's/^host: //p')/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
mkdir -p reports/executed
# The main job first: it stacks the paper study's run frames (data/paper/rlhf_*.parquet, not
# committed) that the notebooks' sessions read; on a clean checkout it changes no committed file.
cargo run --release --locked --quiet > /dev/null 2> reports/main-job.log
for nb in notebooks/*.ipynb; do
  name=$(basename "$nb" .ipynb)
  echo "executing $nb"
  start=$(date +%s)
  jupyter nbconvert --to notebook --execute --ExecutePreprocessor.timeout=3000 \
    --ExecutePreprocessor.kernel_name=rust --output-dir reports/executed "$nb"
  # evcxr reports a panic inside a cell as printed text, not as a cell error: fail on it too.
  python3 - "reports/executed/$name.ipynb" <<'PY'
import json, sys
bad = []
for i, cell in enumerate(json.load(open(sys.argv[1]))["cells"]):
    for out in cell.get("outputs", []):
        text = "".join(out.get("text", [])) if isinstance(out.get("text"), list) else str(out.get("text", ""))
        if out.get("output_type") == "error" or "panicked at" in text:
            bad.append(f"cell {i}: {out.get('evalue') or text.strip().splitlines()[0]}")
if bad:
    sys.exit(f"{sys.argv[1]}: " + "; ".join(bad))
PY
  jupyter nbconvert --to html --output-dir reports "reports/executed/$name.ipynb" 2> /dev/null
  echo "  $(( $(date +%s) - start )) s"
done
cargo run --release --locked --quiet -- report --out reports
# The report opens with the answer: render it in a real headless browser, keep a screenshot of its
# first screen (reports/report-first-screen.png), and fail if the rendered page lacks the summary
# table. Chromium comes from Debian's packages (.ci/run installs it).
if command -v chromium > /dev/null; then
  page="file://$(pwd)/reports/index.html"
  chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --window-size=1280,1000 \
    --screenshot="$(pwd)/reports/report-first-screen.png" "$page" 2> /dev/null
  chromium --headless --no-sandbox --disable-gpu --dump-dom "$page" 2> /dev/null > reports/index.dom.html
  python3 - reports/index.dom.html reports/report-first-screen.png <<'PY'
import re, sys
dom = open(sys.argv[1], encoding="utf-8").read()
section = re.search(r'<section id="report">(.*?)</section>', dom, re.S)
if not section:
    sys.exit("reports/index.html: the rendered page has no report section")
summary = section.group(1).split("<h2>What the instrument", 1)[0]
if "<h2>Summary</h2>" not in summary or summary.count("<table>") < 2 or "verdict" not in summary:
    sys.exit("reports/index.html: the rendered report does not show its summary tables first")
png = open(sys.argv[2], "rb").read(24)
if png[:8] != b"\x89PNG\r\n\x1a\n":
    sys.exit("reports/report-first-screen.png: no screenshot")
width, height = int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")
print(f"report rendered in headless Chromium: summary tables present; screenshot {width}x{height}")
PY
elif [ -n "${ADAPREF_REQUIRE_BROWSER:-}" ]; then
  echo "chromium not found, and ADAPREF_REQUIRE_BROWSER is set: the rendered report cannot be checked" >&2
  exit 1
else
  echo "chromium not found: the rendered-report check was skipped (.ci/run installs it and requires it)" >&2
fi
