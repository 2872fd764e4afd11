"""Fixtures of the Python tests: small scenes made here, the bundled objects
and model of the source tree, and the C++ tools of the same build.

CTest (tests/CMakeLists.txt) runs these tests with PYTHONPATH at the build's
package and the tools' paths in SPATIALREL_SCENE_APP / SPATIALREL_IMITATE_APP.
A missing module is an error of the run, never a skip.
"""

import os
import shutil
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest

try:
    import spatialrel
except ImportError as error:  # fail the whole run, loudly
    raise RuntimeError(
        "the module spatialrel cannot be imported "
        f"({error}); PYTHONPATH={os.environ.get('PYTHONPATH', '')!r}. Build it with "
        "-DSPATIALREL_BUILD_PYTHON=ON and put <build>/python on PYTHONPATH, or pip install ."
    ) from error


def source_dir() -> Path:
    """The checkout whose data/ the tests read (SPATIALREL_TEST_SOURCE_DIR
    points them at another one, as for the C++ fixture tests)."""
    other = os.environ.get("SPATIALREL_TEST_SOURCE_DIR")
    return Path(other) if other else Path(__file__).resolve().parents[2]


def box_surface(lo, hi, step):
    """Points on the surface of the axis-aligned box [lo, hi] on a grid of
    about `step` (as tests/projection/projection_test_util.hpp makes them)."""
    lo = np.asarray(lo, dtype=np.float32)
    hi = np.asarray(hi, dtype=np.float32)
    n = np.maximum(np.round((hi - lo) / np.float32(step)).astype(int) + 1, 2)
    grids = np.meshgrid(*(np.arange(k) for k in n), indexing="ij")
    index = np.stack([g.ravel() for g in grids], axis=1)
    on_surface = np.any((index == 0) | (index == n - 1), axis=1)
    fraction = index[on_surface].astype(np.float32) / (n - 1).astype(np.float32)
    return (lo + (hi - lo) * fraction).astype(np.float32)


@pytest.fixture(scope="session")
def data_dir() -> Path:
    path = source_dir() / "data"
    assert (path / "objects" / "can.obj").is_file(), f"{path}: not a spatialrel checkout's data folder"
    return path


@pytest.fixture(scope="session")
def model():
    return spatialrel.Model.load()


@pytest.fixture(scope="session")
def on_top():
    """A 6 cm box on a 20 cm box (object 1 on object 0)."""
    return spatialrel.Scene(
        box_surface([0, 0, 0], [0.2, 0.2, 0.1], 0.004),
        box_surface([0.07, 0.07, 0.1], [0.13, 0.13, 0.16], 0.004),
        names=["base", "top"],
    )


@pytest.fixture(scope="session")
def apart():
    """Two other boxes side by side on the table, 6 cm apart."""
    return spatialrel.Scene(
        box_surface([0, 0, 0], [0.16, 0.12, 0.08], 0.004),
        box_surface([0.22, 0.03, 0.0], [0.27, 0.08, 0.07], 0.004),
        names=["wide", "small"],
    )


def tool(name: str) -> str:
    """A C++ tool of the same build, from the variable CTest sets."""
    variable = f"SPATIALREL_{name.upper()}_APP"
    path = os.environ.get(variable)
    if not path:
        pytest.skip(f"{variable} is not set (CTest sets it when the tools are built)")
    assert Path(path).is_file(), f"{variable}={path}: no such program"
    return path


def run_tool(name: str, *args, cwd=None) -> subprocess.CompletedProcess:
    result = subprocess.run([tool(name), *map(str, args)], capture_output=True, text=True, cwd=cwd)
    assert result.returncode == 0, f"{name} {args} failed ({result.returncode}): {result.stderr}"
    return result


def calls_while_ticking(*calls):
    """Runs each call in a thread of its own while this thread ticks: it
    raises a count once per turn and sleeps 1 ms between turns, so each tick
    needs the GIL anew. Returns, per call, its result and the ticks this
    thread made while the call ran. A call that holds the GIL from start to
    end leaves this thread only the switches into and out of it (a tick or
    two each); one that releases it leaves a tick per turn throughout."""
    ticks = [0]
    out = [None] * len(calls)
    errors = []

    def work(k):
        try:
            before = ticks[0]
            result = calls[k]()
            out[k] = (result, ticks[0] - before)
        except BaseException as error:  # raised again in the calling thread
            errors.append(error)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(len(calls))]
    for t in threads:
        t.start()
    while any(t.is_alive() for t in threads):
        ticks[0] += 1
        time.sleep(0.001)
    for t in threads:
        t.join()
    if errors:
        raise errors[0]
    return out
