"""Shared by the Python tests: where focustool and the samples are (ctest sets FOCUSTOOL and FOCUS_SOURCE_DIR, and
PYTHONPATH to the build's package folder), and a runner of focustool command lines."""
import os
import pathlib
import subprocess

import pytest

# Outputs dated by the epoch rather than the clock, so two writes of one image are the same bytes; the variable
# is read by focustool and by the module in this process alike.
os.environ["SOURCE_DATE_EPOCH"] = "0"

SOURCE_DIR = pathlib.Path(os.environ.get("FOCUS_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
SAMPLES = SOURCE_DIR / "samples"


@pytest.fixture(scope="session")
def focustool():
    path = os.environ.get("FOCUSTOOL")
    if not path:
        pytest.skip("FOCUSTOOL (the focustool binary) is not set: run these tests from ctest")
    return path


@pytest.fixture(scope="session")
def run_focustool(focustool):
    """Runs focustool with `args`; the completed process (stdout, stderr as text), checked unless check=False."""

    def run(*args, check=True):
        done = subprocess.run([focustool, *map(str, args)], capture_output=True, text=True, timeout=120)
        if check and done.returncode != 0:
            raise AssertionError(f"focustool {' '.join(map(str, args))}: exit {done.returncode}: {done.stderr}")
        return done

    return run


@pytest.fixture(scope="session")
def deep_exr(tmp_path_factory, run_focustool):
    """samples/edges.json rendered as a 48×32 deep EXR with every surface, float."""
    path = tmp_path_factory.mktemp("deep") / "edges_deep.exr"
    run_focustool("--scene", SAMPLES / "edges.json", "--render:mode=deep:width=48:height=32:hits=all",
                  "-o:type=float", path)
    return path
