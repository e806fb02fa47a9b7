"""What every figure function returns: a Figures, the figures by file name and what they show."""
import os
import sys

__all__ = ["Figures", "NoData"]


class NoData(ValueError):
    """The run or folder lacks what a figure draws (no snapshots, no split, no finished runs...)."""


class _Saved:
    """The place in the log where a figure is written, and the line then printed ({path}: its path)."""

    def __init__(self, name, note):
        self.name, self.note = name, note


class _Warning(str):
    """A line for stderr (a fit that failed)."""


class Figures(dict):
    """The figures of one call, {file name: matplotlib Figure}, in the order they were made.

    numbers: what the figures show, as numbers (fits, values), a dict.
    text: what the command line prints about them, one line each.
    save(folder): writes every figure into folder (made if missing) with its own resolution;
    returns {file name: path}."""

    def __init__(self):
        super().__init__()
        self.numbers = {}
        self.log = []
        self._options = {}

    def add(self, name, fig, note=None, **savefig):
        """Adds fig as name; note is printed when it is written ({path}: where); savefig: its dpi, ..."""
        self[name] = fig
        self._options[name] = savefig
        self.log.append(_Saved(name, note))
        return fig

    def say(self, line):
        self.log.append(str(line))

    def warn(self, line):
        self.log.append(_Warning(line))

    def update_from(self, other):
        """Takes in the figures, numbers and lines of another Figures."""
        for name, fig in other.items():
            self[name] = fig
        self._options.update(other._options)
        self.numbers.update(other.numbers)
        self.log.extend(other.log)
        return self

    @property
    def text(self):
        out = []
        for e in self.log:
            if isinstance(e, _Saved):
                if e.note is not None:
                    out.append(e.note.replace("{path}", e.name))
            else:
                out.append(str(e))
        return "\n".join(out)

    def save_one(self, name, path):
        self[name].savefig(path, **self._options[name])
        return path

    def save(self, folder):
        os.makedirs(folder, exist_ok=True)
        return {name: self.save_one(name, os.path.join(folder, name)) for name in self}

    def report(self, folder=None, paths=None, out=None, err=None):
        """Writes the figures (into folder, or to paths[name]) and prints the log as it goes: each
        figure's note once it is written, the warnings to err (default sys.stderr)."""
        out, err = out or sys.stdout, err or sys.stderr
        if folder is not None:
            os.makedirs(folder, exist_ok=True)
        written = {}
        for e in self.log:
            if isinstance(e, _Saved):
                path = (paths or {}).get(e.name) or os.path.join(folder, e.name)
                written[e.name] = self.save_one(e.name, path)
                if e.note is not None:
                    print(e.note.replace("{path}", path), file=out)
            elif isinstance(e, _Warning):
                print(e, file=err)
            else:
                print(e, file=out)
        return written


def as_results(run):
    """run as a ripples Results: a Results, or the path of a run folder (or of its run.h5)."""
    from ..results import Results
    return run if isinstance(run, Results) else Results(run)


def as_folder(folder):
    """The path of a folder given as a path or as an object with .path (a Study, a Results)."""
    return folder.path if hasattr(folder, "path") else os.fspath(folder)
