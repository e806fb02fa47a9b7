"""The example of examples/ runs as a user runs it, and makes what it says it makes."""
import os
import re
import subprocess
import sys

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_the_quickstart_example_runs_and_writes_its_figures(tmp_path):
    out = tmp_path / "qs"
    done = subprocess.run([sys.executable, os.path.join(REPO, "examples", "quickstart.py"), str(out)],
                          capture_output=True, text=True, env=dict(os.environ), timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    lines = done.stdout.splitlines()
    watched = [float(m.group(1)) for m in (re.match(r"t = +([0-9.]+) sqrt", l) for l in lines) if m]
    assert len(watched) >= 2 and watched[-1] == 120.0  # q_s watched while it ran, to the end
    steady = next(l for l in lines if l.startswith("steady q_s"))
    q, err = map(float, re.match(r"steady q_s = ([0-9.]+) \+- ([0-9.]+)", steady).groups())
    assert q > 0 and 0 < err < q  # transport at u_* = 6, measured to better than 100 %
    for name in ("fig_s3a_profiles.png", "fig_s4_hop_lengths.png", "fig_s5a_flux_share.png"):
        path = out / "figures" / name
        assert path.stat().st_size > 10_000, name  # a drawn figure, not an empty canvas
        assert f"wrote {path}" in done.stdout
