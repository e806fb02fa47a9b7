"""Every command the README and docs/*.md show, accounted for: each command (its program and
first word: `ripples resume`, `scripts/plot_emergence.py`, `make figures`, ...) found in an
indented code line of the docs is either run below, on the small run and the small dispersion
folder of conftest.py (with the options the docs show), or named in ELSEWHERE with the test or
campaign that runs it. A command added to the docs without either fails this test; so does an
entry here that the docs no longer show."""
import os
import re
import subprocess
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PROGRAMS = ("ripples", "/usr/bin/python3", "python3", "make", "bash", "mpirun")

# Commands run by other tests or only by the long campaigns, with where.
ELSEWHERE = {
    "ripples run": "tests/cli (every script starts runs), python/tests/test_runs.py",
    "ripples resume": "tests/cli/signals.sh, restart_kill.sh (`--duration`: tests/cli/quiescent_resume.sh)",
    "ripples sweep": "tests/cli/transport_sweep.sh, tests/cli/slurm.sh (--slurm), tests/cli/study_resume.sh",
    "ripples threshold": "tests/cli/slurm.sh (threshold with --spin-up, locally and as Slurm jobs)",
    "ripples dispersion": "tests/cli/dispersion.sh, tests/cli/slurm.sh, conftest.py's small_dispersion",
    "bash DIR/slurm/submit.sh": "tests/cli/slurm.sh (with a stand-in sbatch)",
    "make build": "every make target (the first step of make test)",
    "make run": "CI (.ci/run) and the README's first command",
    "make test": "CI (.ci/run calls it)",
    "make test-fuzz": "make test (its last part)",
    "make fuzz": "make test-fuzz runs the same targets for 30 s each",
    "bash fuzz/run.sh": "make test-fuzz",
    "bash bench/ab.sh": "a benchmark (make bench runs it): timings, not checks",
    "bash bench/paper_case.sh": "a benchmark (make bench-paper)",
    "bash bench/run_bed45k.sh": "a benchmark (make bench)",
    "bash bench/run_mpi.sh": "a benchmark: timings, not checks (its programs are tests/mpi's engine)",
    "mpirun -np": "ctest mpi.run_commands (tests/mpi/run_commands.sh: ripples run and resume on 2-4 ranks) and tests/mpi",
    "scripts/bed_pairs.py": "make validate (needs runs on several beds: validation/)",
    "scripts/coupling_scan_table.py": "make validate (needs the coupling scans of validation/)",
}


def doc_commands():
    """{command key: a line of the docs that shows it}"""
    found = {}
    files = [os.path.join(REPO, "README.md")] + [
        os.path.join(REPO, "docs", f) for f in sorted(os.listdir(os.path.join(REPO, "docs"))) if f.endswith(".md")]
    for path in files:
        for line in open(path, encoding="utf-8"):
            m = re.match(r"^ {4,}(?:\$ )?(\S+)\s+(\S+)", line)
            if not m or m.group(1) not in PROGRAMS:
                continue
            program, word = m.group(1), m.group(2)
            if program in ("/usr/bin/python3", "python3"):
                key = "python3 -m ripples.plots" if word == "-m" else ("python3 -c" if word == "-c" else word)
            else:
                key = f"{program} {word}"
            found.setdefault(key, f"{os.path.relpath(path, REPO)}: {line.strip()}")
    return found


def run(args, cwd=None):
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, cwd=cwd or REPO,
                          env=dict(os.environ, MPLBACKEND="Agg"))


def script(name):
    return os.path.join(REPO, "scripts", name)


def first_run(dispersion):
    return os.path.join(dispersion, sorted(d for d in os.listdir(dispersion) if d[:3].isdigit())[0])


# The commands run here: key -> a function of (small_run, small_dispersion, tmp_path) returning the
# completed processes, each checked for exit 0 and the files it says it wrote.
RUN_HERE = {
    "python3 -c": lambda r, d, t: [run(["-c", "import ripples; print(ripples.version, ripples.git_hash)"])],
    "python3 -m ripples.plots": lambda r, d, t: [
        run(["-m", "ripples.plots", "transport", r, "-o", str(t / "transport")]),
        run(["-m", "ripples.plots", "figS1", r, "--change", "-o", str(t / "s1")]),
        run(["-m", "ripples.plots", "fig3", d, d, d, "-o", str(t / "figs")]),
    ],
    "scripts/plot_emergence.py": lambda r, d, t: [
        run([script("plot_emergence.py"), r, "-o", str(t / "e")]),
        run([script("plot_emergence.py"), r, "-o", str(t / "e2"), "--snapshot", "0", "--window", "0", "40", "--zmax",
             "20", "--change", "--lowpass", "10"]),
    ],
    "scripts/plot_dispersion.py": lambda r, d, t: [run([script("plot_dispersion.py"), d, "-o", str(t / "disp")])],
    "scripts/plot_ripple.py": lambda r, d, t: [
        run([script("plot_ripple.py"), first_run(d), "-o", str(t / "rip"), "--rebin", "2"])],
    "scripts/plot_transport.py": lambda r, d, t: [
        run([script("plot_transport.py"), "run", r, "-o", str(t / "tr")]),
        run([script("plot_transport.py"), "run", first_run(d), "-o", str(t / "tr2")]),
    ],
    "scripts/plot_wind_scaling.py": lambda r, d, t: [
        run([script("plot_wind_scaling.py"), d, d, d, "-o", str(t / "ws")])],
    "scripts/run_summary.py": lambda r, d, t: [run([script("run_summary.py"), r, str(t / "summary")])],
    "make figures": lambda r, d, t: [run([script("plot_transport.py"), "run", r, "-o", str(t / "mf")])],
}


def test_every_documented_command_is_accounted_for():
    found = doc_commands()
    missing = {k: v for k, v in found.items() if k not in RUN_HERE and k not in ELSEWHERE}
    assert not missing, "documented commands that no test runs (add them to RUN_HERE or ELSEWHERE):\n" + "\n".join(
        missing.values())
    stale = sorted(k for k in list(RUN_HERE) + list(ELSEWHERE) if k not in found)
    assert not stale, f"commands accounted for here that the docs no longer show: {stale}"


@pytest.mark.parametrize("key", sorted(RUN_HERE))
def test_documented_command_runs(key, small_run, small_dispersion, tmp_path):
    for p in RUN_HERE[key](small_run, small_dispersion, tmp_path):
        assert p.returncode == 0, f"{key}: {' '.join(p.args)}\n{p.stderr[-2000:]}"
        assert "Traceback" not in p.stderr, p.stderr
    written = [f for _, _, fs in os.walk(tmp_path) for f in fs]
    if key != "python3 -c":
        assert written, f"{key} wrote nothing under {tmp_path}"
