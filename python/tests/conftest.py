"""Shared fixtures of the Python tests: small real runs of the ripples executable, made once a
session (a few seconds each on one core) and only when a test asks for them.

The executable: $RIPPLES_EXECUTABLE, else build/src/ripples of this repository. The package: run
the tests with PYTHONPATH=build/python (the package beside its compiled module).
"""
import os
import subprocess

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# A sine bed of 800 grains in a 60 d box at s = 500, R = 22 (the defaults), u_* = 3 u_th with
# u_th = 4 (u_* = 12), for 20 sqrt(d/g): transport, the bed recorder's growth rate of mode 1, the
# diagnostics with 10 blocks of 2 (so the growth-rate split), snapshots every 5, profiles every 1
# from which the means start at 5, and two tracked grains.
SMALL_CASE = """\
[domain]
lx = 60
height = 200
[bed]
count = 800
shape = "sine"
amplitude = 2
wavenumber_mode = 1
seed = 2
[time]
duration = 20
[wind]
u_star = 0
u_star_over_threshold = 3
u_threshold = 4
[output]
timeseries_interval = 0.1
snapshot_interval = 5
progress_interval = 0
profile_interval = 1
average_start = 5
checkpoint_interval = 0
track = [100, 500]
track_interval = 0.5
[diagnostics]
block_time = 2
"""


@pytest.fixture(scope="session")
def ripples_executable():
    """The path of the ripples executable ($RIPPLES_EXECUTABLE, else build/src/ripples)."""
    path = os.environ.get("RIPPLES_EXECUTABLE") or os.path.join(REPO, "build", "src", "ripples")
    if not os.access(path, os.X_OK):
        pytest.fail(f"no ripples executable at {path}: build it (make build) or set RIPPLES_EXECUTABLE")
    return path


@pytest.fixture(scope="session")
def small_case(tmp_path_factory):
    """The path of SMALL_CASE as a TOML file."""
    path = tmp_path_factory.mktemp("case") / "small.toml"
    path.write_text(SMALL_CASE)
    return str(path)


def _ripples(executable, args, folder):
    log = os.path.join(os.path.dirname(folder), os.path.basename(folder) + ".log")
    with open(log, "w") as fh:
        done = subprocess.run([executable, *args], stdout=fh, stderr=subprocess.STDOUT)
    if done.returncode != 0:
        with open(log) as fh:
            pytest.fail(f"ripples {' '.join(args)} failed ({done.returncode}):\n{fh.read()[-3000:]}")
    return folder


@pytest.fixture(scope="session")
def small_run(ripples_executable, small_case, tmp_path_factory):
    """The folder of `ripples run SMALL_CASE` (run.h5, config.toml, summary.toml, bed.h5,
    final_bed.h5, ...), made once a session."""
    folder = str(tmp_path_factory.mktemp("run") / "out")
    return _ripples(ripples_executable, ["run", small_case, "-o", folder], folder)


@pytest.fixture(scope="session")
def small_dispersion(ripples_executable, small_case, tmp_path_factory):
    """The folder of `ripples dispersion SMALL_CASE --modes 1 2 3 -j 2` (three sine-bed runs and
    dispersion.toml), made once a session."""
    folder = str(tmp_path_factory.mktemp("dispersion") / "d")
    return _ripples(ripples_executable, ["dispersion", small_case, "-o", folder, "--modes", "1", "2", "3", "-j", "2"],
                    folder)
