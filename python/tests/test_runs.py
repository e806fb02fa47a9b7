"""Runs from Python: the command line's runs bit for bit, step by step, progress, Ctrl-C and
resume, the studies, and the errors."""
import csv
import os
import shutil
import signal
import subprocess
import tomllib

import h5py
import numpy as np
import pytest

import ripples

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
# 500 grains in a 40 d box blown at u_* = 6 for 20 sqrt(d/g), checkpoints every 10 (about 2 s). A run
# ends at the step nearest its duration: within dt / 2 = 4e-4 of it (dt = 7.5e-4 here).
TRANSPORT = os.path.join(REPO, "tests", "data", "cli", "small_transport.toml")


def _same(a, b):
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype.kind == "O" or b.dtype.kind == "O":
        return a.shape == b.shape and list(a.ravel()) == list(b.ravel())
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()  # bit for bit


def _config_text(value):
    text = value.decode() if isinstance(value, bytes) else str(value)
    return [line for line in text.splitlines() if not line.startswith("dir = ")]


def differences(path_a, path_b):
    """The datasets and attributes of two HDF5 files that differ bit for bit (the output folder's
    line of /config aside)."""
    out = []
    with h5py.File(path_a, "r") as fa, h5py.File(path_b, "r") as fb:
        names_a, names_b = [], []
        fa.visit(names_a.append)
        fb.visit(names_b.append)
        out += [f"{n}: only in one file" for n in sorted(set(names_a) ^ set(names_b))]
        for name in ["/"] + sorted(set(names_a) & set(names_b)):
            a, b = fa[name], fb[name]
            if set(a.attrs) != set(b.attrs):
                out.append(f"{name}: attributes differ")
            out += [f"{name}@{k}" for k in set(a.attrs) & set(b.attrs) if not _same(a.attrs[k], b.attrs[k])]
            if isinstance(a, h5py.Dataset):
                if name == "config":
                    if _config_text(a[()]) != _config_text(b[()]):
                        out.append("config")
                elif not _same(a[()], b[()]):
                    out.append(name)
    return out


def assert_same_run(dir_a, dir_b):
    for name in ("run.h5", "checkpoint.h5"):
        diffs = differences(os.path.join(dir_a, name), os.path.join(dir_b, name))
        assert not diffs, f"{name}: {diffs[:10]}"
    for name in ("summary.toml",):
        with open(os.path.join(dir_a, name)) as fa, open(os.path.join(dir_b, name)) as fb:
            assert fa.read() == fb.read(), name


@pytest.fixture(scope="module")
def cli_run(ripples_executable, tmp_path_factory):
    """`ripples run small_transport.toml`: the reference the Python runs must equal."""
    folder = str(tmp_path_factory.mktemp("cli") / "run")
    subprocess.run([ripples_executable, "run", TRANSPORT, "-o", folder], check=True, capture_output=True)
    return folder


def test_a_python_run_is_the_command_lines_bit_for_bit(cli_run, tmp_path):
    result = ripples.run(ripples.Case.from_file(TRANSPORT), tmp_path / "py", progress=False)
    assert isinstance(result, ripples.RunResult)
    assert result.dir == str(tmp_path / "py") and result.steps > 0 and result.time == pytest.approx(20, abs=4e-4)
    assert_same_run(cli_run, result.dir)


def test_a_run_stepped_from_python_is_the_same_run(cli_run, tmp_path):
    case = ripples.Case.from_file(TRANSPORT)
    with ripples.Run(case, tmp_path / "steps", progress=False) as r:
        assert r.time == 0 and r.step == 0 and r.duration == 20
        n = case["bed.count"]
        r.advance(3.3)
        assert abs(r.time - 3.3) <= r.dt / 2
        g = r.grains()
        free = ~g["fixed"]
        assert free.sum() == n
        assert sorted(g["id"]) == list(range(len(g["id"])))  # every grain once
        assert r.positions.shape == (len(g["id"]), 2) and r.velocities.shape == (len(g["id"]), 2)
        assert r.spins.shape == (len(g["id"]),)
        assert np.all((r.positions[:, 0] >= 0) & (r.positions[:, 0] < case["domain.lx"]))
        assert not r.positions.flags.writeable  # a copy: writing to it could not move a grain
        step = r.step
        r.advance(steps=1000)
        assert r.step == step + 1000
        w = r.wind()
        assert np.all(np.diff(w["z"]) > 0) and w["u"].shape == w["z"].shape
        assert w["u"][-1] > w["u"][len(w["u"]) // 2] > 0  # the wind grows with height above the bed
        assert w["u_star"] == pytest.approx(case["wind.u_star"])
        assert r.q_s is not None and r.q_s >= 0
        with pytest.raises(ValueError, match="past time.duration"):
            r.advance(21)
        r.advance(20)
    assert r.finished
    assert_same_run(cli_run, str(tmp_path / "steps"))


def test_the_progress_callback_sees_the_run_advance(tmp_path):
    calls = []
    ripples.run(TRANSPORT, tmp_path / "p", progress=calls.append, interval=0)
    times = [c["time"] for c in calls]
    assert len(calls) > 10 and np.all(np.diff(times) > 0)
    assert times[-1] == pytest.approx(20, abs=4e-4)  # the last call at the end
    assert all(set(c) >= {"time", "duration", "step", "last_step", "wall", "q_s", "u_star"} for c in calls)
    assert calls[-1]["step"] == calls[-1]["last_step"]


def test_an_exception_in_the_callback_stops_the_run_and_is_raised(tmp_path):
    def boom(info):
        if info["time"] > 2:
            raise ZeroDivisionError("boom at t = 2")

    with pytest.raises(ZeroDivisionError, match="boom"):
        ripples.run(TRANSPORT, tmp_path / "b", progress=boom, interval=0)


def test_ctrl_c_stops_the_run_with_a_checkpoint_and_resume_finishes_it(cli_run, tmp_path):
    folder = tmp_path / "int"

    sent = []

    def interrupt(info):  # Ctrl-C once, at t = 12
        if info["time"] > 12 and not sent:
            sent.append(info["time"])
            os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(ripples.RunStopped) as e:
        ripples.run(TRANSPORT, folder, progress=interrupt, interval=0)
    stopped = e.value.result
    assert isinstance(e.value, KeyboardInterrupt)
    assert stopped.stopped_by_signal == signal.SIGINT and 12 < stopped.time < 20
    assert "ripples.resume" in str(e.value)
    assert (folder / "checkpoint.h5").exists() and not (folder / "summary.toml").exists()
    # Python's own Ctrl-C handling is back once the run has let go.
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    result = ripples.resume(folder, progress=False)
    assert result.time == pytest.approx(20, abs=4e-4)
    assert_same_run(cli_run, str(folder))  # restart is bit for bit at the same thread count


def test_run_resume_extends_a_finished_run(tmp_path):
    first = ripples.run(TRANSPORT, tmp_path / "x", duration=4, progress=False)
    assert first.time == pytest.approx(4, abs=4e-4)
    with ripples.Run.resume(tmp_path / "x", duration=6, progress=False) as r:
        assert r.time == pytest.approx(4, abs=4e-4)
        r.advance(6)
    with h5py.File(tmp_path / "x" / "run.h5", "r") as f:
        t = f["timeseries"]["time"][()]
    assert np.all(np.diff(t) > 0) and t[-1] == pytest.approx(6, abs=0.1)  # appended, once each


def test_bad_runs_raise_the_command_lines_errors(tmp_path):
    not_a_folder = tmp_path / "file"
    not_a_folder.write_text("x")
    with pytest.raises(ripples.IoError, match="cannot create it"):
        ripples.run(TRANSPORT, not_a_folder, progress=False)
    with pytest.raises(ripples.IoError, match="no checkpoint"):
        ripples.resume(tmp_path / "nothing_here")
    with pytest.raises(TypeError, match="a case is"):
        ripples.run(42, tmp_path / "n")
    with pytest.raises(TypeError, match="progress"):
        ripples.run(TRANSPORT, tmp_path / "n", progress="loud")
    r = ripples.Run(TRANSPORT, tmp_path / "r", duration=1, progress=False)
    r.advance(1)
    r.finish()
    with pytest.raises(RuntimeError, match="finished"):
        r.advance(steps=1)
    with pytest.raises(TypeError, match="advance"):
        ripples.Run(TRANSPORT, tmp_path / "r2", duration=1, progress=False).advance()


def _rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def test_a_sweep_from_python_runs_each_case_and_resumes(tmp_path):
    out = tmp_path / "sweep"
    case = ripples.Case.from_file(TRANSPORT)
    r = ripples.sweep(case=case, grid={"bed.seed": [3, 4]}, set={"time.duration": 4}, output=out, jobs=2)
    assert (r.ran, r.skipped, r.failed) == (2, 0, 0)
    rows = _rows(out / "summary.csv")
    assert [row["bed.seed"] for row in rows] == ["3", "4"]
    for name in sorted(os.listdir(out)):
        if (out / name).is_dir():
            with open(out / name / "config.toml", "rb") as f:
                assert tomllib.load(f)["time"]["duration"] == 4
    again = ripples.sweep(case=case, grid={"bed.seed": [3, 4]}, set={"time.duration": 4}, output=out, jobs=2)
    assert (again.ran, again.skipped) == (0, 2)  # finished runs are kept
    # The same sweep from a sweep file.
    sweep_file = tmp_path / "sweep.toml"
    sweep_file.write_text(f'case = "{TRANSPORT}"\n[set]\n"time.duration" = 4\n[grid]\n"bed.seed" = [3, 4]\n')
    from_file = ripples.sweep(sweep_file, tmp_path / "sweep2", jobs=2)
    assert from_file.ran == 2
    assert _rows(tmp_path / "sweep2" / "summary.csv") == rows


def test_a_failing_sweep_and_a_bad_sweep_raise(tmp_path):
    with pytest.raises(ripples.ConfigError, match="wind.u_star"):
        ripples.sweep(case=TRANSPORT, grid={"wind.u_star": [4, -1]}, output=tmp_path / "s")
    with pytest.raises(TypeError, match="grid"):
        ripples.sweep(case=TRANSPORT, output=tmp_path / "s")


def test_threshold_from_python_runs_the_winds_and_reports_the_fit(tmp_path):
    # Two short runs too weak or too short for the fit: the runs are made and summarised, and the
    # fit's refusal comes as the command line's message.
    out = tmp_path / "th"
    with pytest.raises(ValueError, match="threshold fit: 0 usable point"):
        ripples.threshold(ripples.Case.from_file(TRANSPORT), out, u_star=[5, 6], jobs=2)
    assert [row["wind.u_star"] for row in _rows(out / "summary.csv")] == ["5", "6"]
    assert (out / "case.toml").exists()
    with pytest.raises(ripples.ConfigError, match="u-star"):
        ripples.threshold(TRANSPORT, tmp_path / "th1", u_star=[4])


def test_dispersion_from_python_is_the_command_lines(small_case, small_dispersion, tmp_path):
    d = ripples.dispersion(small_case, tmp_path / "d", modes=[1, 2, 3], jobs=2)
    with open(os.path.join(small_dispersion, "dispersion.toml"), "rb") as f:
        cli = tomllib.load(f)
    assert d == cli
    assert [p["k"] for p in d["point"]] == pytest.approx([2 * np.pi * m / 60 for m in (1, 2, 3)], rel=1e-9)


def test_the_progress_bar_draws_with_tqdm_and_without_it(tmp_path, capsys, monkeypatch):
    ripples.run(TRANSPORT, tmp_path / "bar", duration=3, progress="bar", interval=0)
    err = capsys.readouterr().err
    assert "t = 3.0/3" in err and "q_s" in err  # tqdm's bar over simulated time, at its end
    monkeypatch.setitem(__import__("sys").modules, "tqdm", None)  # as if python3-tqdm were missing
    ripples.run(TRANSPORT, tmp_path / "lines", duration=3, progress="bar", interval=0)
    lines = [l for l in capsys.readouterr().err.splitlines() if l.startswith("[run] t = ")]
    assert lines and lines[-1].startswith("[run] t = 3.00 / 3.00 sqrt(d/g)")


def test_ctrl_c_while_the_bed_settles_stops_the_run(tmp_path):
    # Python's Ctrl-C (here _thread.interrupt_main, which sets the same flag as SIGINT) once the run
    # has written config.toml, that is while its bed is poured and settles (about 50,000 steps):
    # a KeyboardInterrupt from inside the settling, before any bed or run file is written.
    import _thread
    import threading
    import time
    folder = tmp_path / "settling"

    def interrupt_when_settling():
        while not (folder / "config.toml").exists():
            time.sleep(0.002)
        _thread.interrupt_main()

    threading.Thread(target=interrupt_when_settling, daemon=True).start()
    with pytest.raises(KeyboardInterrupt) as e:
        ripples.run(TRANSPORT, folder, progress=False)
    assert not isinstance(e.value, ripples.RunStopped)  # no run to resume: it stopped before its start
    assert (folder / "config.toml").exists() and not (folder / "bed.h5").exists()
