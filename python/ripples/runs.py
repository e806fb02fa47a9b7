"""Runs from Python: run, resume, a Run stepped by the caller, and the studies (sweep, threshold,
dispersion). The runs are the command line's, in this process: the same files, bit for bit.

Progress (the `progress` argument of every run):
  None      the command line's progress lines on stderr (the default);
  False     nothing;
  "bar"     a tqdm bar (python3-tqdm), or one printed line per update without it;
  callable  progress(info) about every `interval` seconds of wall time, info a dict with time,
            duration, step, last_step, wall (seconds since the start) and, with the wind, q_s
            and u_star.
Ctrl-C (SIGINT) or SIGTERM stop a run at the end of a step, after a final checkpoint, and raise
ripples.RunStopped (a KeyboardInterrupt): ripples.resume(dir) continues it."""
import dataclasses
import math
import os
import sys

import numpy as np

from . import _ripples
from .case import Case, as_case, toml_value

_SIGNAL_NAMES = {2: "SIGINT", 15: "SIGTERM"}


class RunStopped(KeyboardInterrupt):
    """A run stopped by Ctrl-C or SIGTERM after writing its final checkpoint; `result` says where."""

    def __init__(self, result):
        self.result = result
        name = _SIGNAL_NAMES.get(result.stopped_by_signal, f"signal {result.stopped_by_signal}")
        super().__init__(f"stopped by {name} at t = {result.time:.3f} sqrt(d/g) (step {result.steps}); checkpoint in "
                         f"{result.dir}/checkpoint.h5: ripples.resume({result.dir!r}) continues it")


class RunError(RuntimeError):
    """A study in which runs failed (their logs are named); the finished runs are kept."""


@dataclasses.dataclass(frozen=True)
class RunResult:
    """What a run did: its folder and files, steps, simulated time [sqrt(d/g)], wall time [s]."""
    dir: str
    run_file: str
    bed_file: str
    steps: int
    time: float
    wall_seconds: float
    checkpoints: int
    max_overlap: float
    stopped_by_signal: int = 0

    def open(self):
        """The run's results (ripples.open(dir))."""
        from .results import open as open_results
        return open_results(self.dir)


def _result(d):
    r = RunResult(**d)
    if r.stopped_by_signal:
        raise RunStopped(r)
    return r


class _Bar:
    """A tqdm bar over simulated time, or plain lines without tqdm."""

    def __init__(self, total):
        try:
            from tqdm import tqdm
        except ImportError:
            tqdm = None
        self._bar = tqdm(total=total, unit="t", bar_format="{l_bar}{bar}| t = {n:.1f}/{total:.0f} [{elapsed}<{remaining}]{postfix}") if tqdm else None

    def __call__(self, info):
        extra = f"q_s {info['q_s']:.3g}" if "q_s" in info else ""
        if self._bar is not None:
            self._bar.n = min(info["time"], self._bar.total)
            if extra:
                self._bar.set_postfix_str(extra, refresh=False)
            self._bar.refresh()
        else:
            print(f"[run] t = {info['time']:.2f} / {info['duration']:.2f} sqrt(d/g) | wall {info['wall']:.1f} s"
                  + (f" | {extra}" if extra else ""), file=sys.stderr, flush=True)

    def close(self):
        if self._bar is not None:
            self._bar.close()


def _progress(progress, duration):
    """(callback, progress_lines, close) for a run's `progress` argument."""
    if progress is None:
        return None, True, lambda: None
    if progress is False:
        return None, False, lambda: None
    if progress == "bar" or progress is True:
        bar = _Bar(duration)
        return bar, False, bar.close
    if callable(progress):
        return progress, False, lambda: None
    raise TypeError(f"progress: None, False, 'bar' or a callable, not {progress!r}")


def _config(case, output, duration):
    config = as_case(case)._config
    if output is not None:
        config = config.with_output(os.fspath(output))
    if duration is not None:
        config = config.with_duration(float(duration))
    return config


def run(case=None, output=None, *, duration=None, progress=None, interval=1.0):
    """Runs a case (a ripples.Case, a dict, a case file's path; None: the built-in case) as
    `ripples run` does, its files in `output` (default: the case's output.dir). duration:
    time.duration [sqrt(d/g)]. Returns a RunResult; raises ConfigError, IoError, NumericalFault,
    or RunStopped after Ctrl-C."""
    config = _config(case, output, duration)
    callback, lines, close = _progress(progress, config.duration)
    try:
        d = _ripples.run(config, callback, interval, lines)
    finally:
        close()
    return _result(d)


def resume(dir, *, duration=None, progress=None, interval=1.0):
    """Continues the run in dir from its checkpoint (`ripples resume dir [--duration T]`)."""
    callback, lines, close = _progress(progress, duration or 0)
    try:
        d = _ripples.resume(os.fspath(dir), duration, callback, interval, lines)
    finally:
        close()
    return _result(d)


def _read_only(a):
    a.flags.writeable = False
    return a


class Run:
    """A run stepped by its caller:

        with ripples.Run(case, "out") as r:     # the bed is built and settled
            r.advance(50)                        # to t = 50 sqrt(d/g)
            x, z = r.positions.T
            r.advance(100)
        # leaving the block finishes it: at time.duration, the end-of-run output (summary.toml...)

    The arrays are copies of the state at the time they are asked for, marked read-only (writing
    to them could not change the run). Run.resume(dir) continues a run from its checkpoint.
    Advancing to time.duration and finish() give the files `ripples run` writes, bit for bit;
    finish() earlier leaves a checkpoint that ripples.resume continues."""

    def __init__(self, case=None, output=None, *, duration=None, progress=None, interval=1.0, _session=None):
        if _session is None:
            config = _config(case, output, duration)
            self._callback, lines, self._close = _progress(progress, config.duration)
            _session = _ripples.Session.start(config, self._callback, interval, lines)
        self._s = _session

    @classmethod
    def resume(cls, dir, *, duration=None, progress=None, interval=1.0):
        callback, lines, close = _progress(progress, duration or 0)
        r = cls(_session=_ripples.Session.resume(os.fspath(dir), duration, callback, interval, lines))
        r._callback, r._close = callback, close
        return r

    # -- stepping
    def advance(self, time=None, *, steps=None):
        """Steps to simulated time `time` [sqrt(d/g)] (or by `steps` steps), at most time.duration.
        Raises RunStopped after Ctrl-C (with a checkpoint), ValueError past time.duration."""
        if (time is None) == (steps is None):
            raise TypeError("advance: give the time to step to, or steps=")
        if self._s.finished:
            raise RuntimeError(f"advance: the run in {self.dir} is finished; Run.resume(dir, duration=...) extends it")
        if steps is not None:
            if steps < 0:
                raise ValueError(f"advance: steps = {steps} is negative")
            target = self._s.step + int(steps)
        else:
            if time > self.duration + 0.5 * self.dt:
                raise ValueError(f"advance: t = {time} is past time.duration = {self.duration}; give the case a "
                                 "longer time.duration")
            target = math.floor(time / self.dt + 0.5)
        if target > self._s.last_step:
            raise ValueError(f"advance: step {target} is past the run's last step {self._s.last_step} "
                             f"(time.duration = {self.duration})")
        signal = self._s.advance(target)
        if signal:
            result = self.finish()
            raise RunStopped(dataclasses.replace(result, stopped_by_signal=signal))
        return self

    def finish(self):
        """The final checkpoint and, at time.duration, the end-of-run output; returns a RunResult."""
        try:
            return RunResult(**self._s.finish())
        finally:
            self._close()

    @property
    def finished(self):
        return self._s.finished

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if not self._s.finished:
            self.finish()
        return False

    # -- state
    time = property(lambda self: self._s.time, doc="simulated time [sqrt(d/g)]")
    step = property(lambda self: self._s.step, doc="steps taken since the start of the run")
    dt = property(lambda self: self._s.dt, doc="time step [sqrt(d/g)]")
    duration = property(lambda self: self._s.duration, doc="time.duration [sqrt(d/g)]")
    dir = property(lambda self: self._s.dir, doc="the run's output folder")

    @property
    def case(self):
        return Case.from_toml(self._s.config.to_toml(), origin=f"the run in {self.dir}")

    def grains(self):
        """The grains now: a dict of read-only copies: id, x, z [d], vx, vz [sqrt(g d)], omega
        [sqrt(g/d)], diameter [d], fixed, held (held by the quiescent bed)."""
        return {k: _read_only(v) for k, v in self._s.grains().items()}

    @property
    def positions(self):
        """(N, 2) array of x, z [d] (a read-only copy)."""
        g = self._s.grains()
        return _read_only(np.column_stack([g["x"], g["z"]]))

    @property
    def velocities(self):
        """(N, 2) array of vx, vz [sqrt(g d)] (a read-only copy)."""
        g = self._s.grains()
        return _read_only(np.column_stack([g["vx"], g["vz"]]))

    @property
    def spins(self):
        """(N,) array of the spin omega about y [sqrt(g/d)] (a read-only copy)."""
        return _read_only(self._s.grains()["omega"])

    def wind(self):
        """The wind now (None without it): z [d above the bed], u [sqrt(g d)], mixing_length [d],
        tau_p and tau_f [m g/d^2], bed_x and bed_elevation [d], u_star, phi_b; read-only copies."""
        w = self._s.wind()
        if w is None:
            return None
        return {k: _read_only(v) if isinstance(v, np.ndarray) else v for k, v in w.items()}

    @property
    def q_s(self):
        """The sediment flux now [d sqrt(g d)] (None without the wind)."""
        return self._s.q_s()

    def energy(self):
        """Kinetic, potential and elastic energy [m g d]."""
        return self._s.energy()

    def open(self):
        """The run's results so far (ripples.open(dir))."""
        from .results import open as open_results
        return open_results(self.dir)

    def __repr__(self):
        return f"<ripples.Run in {self.dir}: t = {self.time:.3f} / {self.duration} sqrt(d/g), step {self.step}>"


@dataclasses.dataclass(frozen=True)
class SweepResult:
    dir: str
    ran: int
    skipped: int
    failed: int
    failures: list


def _study_outcome(outcome, dir):
    r = SweepResult(os.fspath(dir), outcome.ran, outcome.skipped, outcome.failed, list(outcome.failures))
    if r.failed:
        raise RunError(f"{r.failed} of the runs in {r.dir} failed: " + "; ".join(r.failures))
    return r


def sweep(file=None, output=None, *, case=None, grid=None, set=None, jobs=None):
    """A sweep (`ripples sweep`): from a sweep file, or from a case with `grid` (key -> list of
    values; every combination) and `set` (key -> value, in every run). Runs the runs not finished
    yet, `jobs` at once, each as its own `ripples run` process; writes output/summary.csv and
    summary.h5. Returns a SweepResult; raises RunError naming the runs that failed."""
    if output is None:
        raise TypeError("sweep: the output folder is needed")
    if file is not None:
        if case is not None or grid is not None or set is not None:
            raise TypeError("sweep: a sweep file, or case/grid/set, not both")
        return _study_outcome(_ripples.sweep_file(os.fspath(file), os.fspath(output), jobs or 0), output)
    base = as_case(case)
    fixed = [(k, toml_value(v)) for k, v in (set or {}).items()]
    grid_text = [(k, [toml_value(v) for v in values]) for k, values in (grid or {}).items()]
    if not grid_text and not fixed:
        raise TypeError("sweep: give grid= (key -> list of values) or set=, or a sweep file")
    return _study_outcome(_ripples.sweep_grid(base.to_toml(), ".", fixed, grid_text, os.fspath(output), jobs or 0),
                          output)


def _case_file(case, output):
    """The case of a study as a file in its output folder ("" for the built-in case)."""
    if case is None:
        return ""
    if isinstance(case, (str, os.PathLike)):
        return os.fspath(case)
    os.makedirs(output, exist_ok=True)
    path = os.path.join(output, "case.toml")
    with open(path, "w") as f:
        f.write(as_case(case).to_toml())
    return path


def _read_toml(path):
    import tomllib
    with open(path, "rb") as f:
        return tomllib.load(f)


def threshold(case=None, output=None, *, u_star, duration=None, jobs=None, spin_up=None, spin_up_duration=40.0):
    """`ripples threshold`: runs at the shear velocities u_star, the fit of q_s = A (u_* - u_th)^2.
    Returns output/threshold.toml as a dict; raises RunError if a run failed."""
    if output is None:
        raise TypeError("threshold: the output folder is needed")
    output = os.fspath(output)
    code = _ripples.threshold(_case_file(case, output), output, [float(u) for u in u_star], duration, jobs or 0,
                              spin_up, spin_up_duration)
    if code != 0:
        raise RunError(f"ripples threshold in {output} failed (exit code {code}): see the runs' log.txt")
    return _read_toml(os.path.join(output, "threshold.toml"))


def dispersion(case=None, output=None, *, modes, amplitude=2.0, duration=None, jobs=None, seeds=(), flat_bed=None,
               with_=(), fit_only=False):
    """`ripples dispersion`: sine beds of the given modes, their growth rates and the fits of
    sigma(k). Returns output/dispersion.toml as a dict; raises RunError if a run failed."""
    if output is None:
        raise TypeError("dispersion: the output folder is needed")
    output = os.fspath(output)
    code = _ripples.dispersion(_case_file(case, output), output, [int(m) for m in modes], float(amplitude), duration,
                               jobs or 0, os.fspath(flat_bed) if flat_bed else "", [int(s) for s in seeds],
                               [os.fspath(w) for w in with_], fit_only)
    if code != 0:
        raise RunError(f"ripples dispersion in {output} failed (exit code {code}): see the runs' log.txt")
    return _read_toml(os.path.join(output, "dispersion.toml"))
