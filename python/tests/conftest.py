"""Where the command line is: the tests check the package against `adapref env` and
`adapref tau`. ADAPREF_BIN names the binary; otherwise the release build under
CARGO_TARGET_DIR (or ../target). Without one those tests are skipped, unless
ADAPREF_REQUIRE_CLI=1 (as `.ci/run` sets), which makes a missing binary a failure."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _binary():
    if os.environ.get("ADAPREF_BIN"):
        return pathlib.Path(os.environ["ADAPREF_BIN"])
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    return target / "release" / "adapref"


@pytest.fixture(scope="session")
def cli():
    exe = _binary()
    if not exe.is_file():
        message = f"the adapref binary is not at {exe} (build it with `cargo build --release` or set ADAPREF_BIN)"
        if os.environ.get("ADAPREF_REQUIRE_CLI") == "1":
            pytest.fail(message)
        pytest.skip(message)

    def run(*args, stdin=None):
        done = subprocess.run([str(exe), *args], input=stdin, capture_output=True, text=True)
        assert done.returncode == 0, f"adapref {' '.join(args)} failed: {done.stderr}"
        return done.stdout

    run.exe = exe
    return run
