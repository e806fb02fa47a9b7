"""Kills driven by step counts: a run killed at chosen steps (SIGKILL, then SIGTERM, then SIGINT),
each time in a process of its own, and resumed, ends bit for bit the uninterrupted run. The kill
comes from the run's own progress callback (called every 64 steps with interval=0), so it lands at
the same step on every machine; tests/cli/restart_kill.sh kills at random moments of the wall clock
instead, which also hits the middle of a checkpoint's or run.h5's writing."""
import os
import signal
import subprocess
import sys
import textwrap

import h5py
import pytest

from test_runs import TRANSPORT, assert_same_run

CHILD = textwrap.dedent("""
    import os, signal, sys
    import ripples
    mode, folder, step, sig = sys.argv[1], sys.argv[2], int(sys.argv[3]), getattr(signal, sys.argv[4])
    sent = []
    def kill(info):  # once: SIGINT and SIGTERM stop the run at the end of the step, the callback is called again
        if info["step"] >= step and not sent:
            sent.append(info["step"])
            os.kill(os.getpid(), sig)
    try:
        if mode == "run":
            ripples.run(sys.argv[5], folder, progress=kill, interval=0)
        else:
            ripples.resume(folder, progress=kill, interval=0)
    except ripples.RunStopped as e:
        sys.exit(128 + e.result.stopped_by_signal)
    sys.exit(0)
""")


def child(*args):
    env = dict(os.environ, OMP_NUM_THREADS="1")
    return subprocess.run([sys.executable, "-c", CHILD, *map(str, args)], env=env, capture_output=True, text=True,
                          timeout=300)


def checkpoint_step(folder):
    with h5py.File(os.path.join(folder, "checkpoint.h5"), "r") as f:
        return int(f.attrs["step"])


def test_a_run_killed_at_given_steps_and_resumed_is_the_uninterrupted_run(ripples_executable, tmp_path):
    env = dict(os.environ, OMP_NUM_THREADS="1")
    ref = tmp_path / "ref"
    subprocess.run([ripples_executable, "run", TRANSPORT, "-o", ref], check=True, capture_output=True, env=env)
    k = tmp_path / "k"
    # SIGKILL at step 17,000 (t = 12.8; checkpoints every 10 sqrt(d/g)): the run dies at once, its
    # last checkpoint is the one at t = 10.
    first = child("run", k, 17000, "SIGKILL", TRANSPORT)
    assert first.returncode == -signal.SIGKILL, first.stderr[-2000:]
    at = checkpoint_step(k)
    assert 13000 < at < 17000  # the checkpoint of t = 10 (step 13,280)
    # Resumed, SIGTERM at step 20,000: a final checkpoint of the step it stopped at, exit 143.
    second = child("resume", k, 20000, "SIGTERM")
    assert second.returncode == 143, second.stderr[-2000:]
    assert 20000 <= checkpoint_step(k) < 20000 + 64
    # Resumed, SIGINT at step 23,000: the same, exit 130.
    third = child("resume", k, 23000, "SIGINT")
    assert third.returncode == 130, third.stderr[-2000:]
    assert 23000 <= checkpoint_step(k) < 23000 + 64
    # The rest by the command line, to the end.
    subprocess.run([ripples_executable, "resume", k], check=True, capture_output=True, env=env)
    assert_same_run(str(ref), str(k))
