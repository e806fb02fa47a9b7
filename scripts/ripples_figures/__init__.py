"""Makes the package ripples (python/ripples/ of this repository) importable from the scripts.

The figure scripts (scripts/plot_*.py) are thin wrappers of ripples.plots, and the other scripts
read ripples output through ripples.results (re-exported here as ripples_figures.readers, with
ripples_figures.fits). Python puts a script's own folder first on sys.path, so `import
ripples_figures` works wherever the script is called from, and then `import ripples` does:
  - the ripples already importable (PYTHONPATH=build/python, or an installed one), if it is;
  - else this repository's build/python (the compiled module beside the Python ones), if built;
  - else the Python modules of python/ripples/ alone, without the compiled module (the figures
    and readers need numpy, matplotlib, h5py and scipy only, none of the compiled part).
"""
import glob
import importlib
import os
import sys
import types

_REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _forget():
    for name in [m for m in sys.modules if m == "ripples" or m.startswith("ripples.")]:
        del sys.modules[name]


def _import_ripples():
    try:
        return importlib.import_module("ripples.results")
    except ImportError:
        _forget()
    build = os.path.join(_REPO, "build", "python")
    if glob.glob(os.path.join(build, "ripples", "_ripples*.so")):
        sys.path.insert(0, build)
        try:
            return importlib.import_module("ripples.results")
        except ImportError:
            sys.path.remove(build)
            _forget()
    package = types.ModuleType("ripples", "ripples: the Python modules alone, without the compiled part")
    package.__path__ = [os.path.join(_REPO, "python", "ripples")]
    sys.modules["ripples"] = package
    return importlib.import_module("ripples.results")


_import_ripples()
