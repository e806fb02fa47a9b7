"""ripples: discrete-element simulation of wind-blown sand (Duran, Claudin & Andreotti 2014), from Python.

    import ripples
    case = ripples.Case({"wind.u_star": 4, "time.duration": 100})
    result = ripples.run(case, "out", progress="bar")
    res = ripples.open("out")            # the run's results as numpy arrays

docs/python.md is the manual."""
from ._ripples import ConfigError, IoError, NumericalFault, git_hash, version
from .case import Case
from .runs import Run, RunError, RunResult, RunStopped, SweepResult, dispersion, resume, run, sweep, threshold
from .results import NotARun, Results, Snapshot, Snapshots, Study, Table, open, open_study
from . import analysis, plots

__version__ = version
__all__ = ["Case", "ConfigError", "IoError", "NotARun", "NumericalFault", "Results", "Run", "RunError", "RunResult",
           "RunStopped", "Snapshot", "Snapshots", "Study", "SweepResult", "Table", "analysis", "dispersion", "git_hash",
           "open", "open_study", "plots", "resume", "run", "sweep", "threshold", "version"]
