"""The readers of ripples output, now ripples.results (python/ripples/results.py): kept under this
name for the scripts that import them from here."""
import ripples_figures  # noqa: F401 (makes ripples importable)
from ripples.results import (dispersion, dispersion_folders, finished_runs, growth_and_split,  # noqa: F401
                             read_group, read_toml, ripple_split, run_config, sine_bed_runs, summary,
                             transport_summary, wind_label, wind_ratio)
