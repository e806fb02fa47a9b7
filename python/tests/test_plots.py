"""ripples.plots on the small run and the small dispersion folder (conftest.py): every figure
builds with data in it, without pyplot, and the command line and the scripts write their PNGs."""
import os
import subprocess
import sys

import pytest
from matplotlib.figure import Figure

from ripples import plots, results

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def drawn(ax):
    return bool(ax.lines or ax.collections or ax.images or ax.patches or ax.containers)


def check(figs, names):
    """figs holds exactly names, each a Figure whose axes have data in them."""
    assert isinstance(figs, plots.Figures) and list(figs) == names
    for name, fig in figs.items():
        assert isinstance(fig, Figure) and fig.axes, name
        assert any(drawn(ax) for ax in fig.axes), name
        assert fig.canvas.manager is None, f"{name}: a pyplot figure"  # made without pyplot
    return figs


@pytest.fixture(scope="module")
def res(small_run):
    return results.open(small_run)


@pytest.fixture(scope="module")
def threshold_toml(tmp_path_factory):
    """A threshold.toml as `ripples threshold` writes it (u_th = 4 of the small case)."""
    path = tmp_path_factory.mktemp("threshold") / "threshold.toml"
    path.write_text("density_ratio = 500\nreynolds = 22\nu_threshold = [4.0, 0.1]\nprefactor = [0.24, 0.01]\n")
    return str(path)


def test_transport(res):
    figs = check(plots.transport(res), ["fig_s3a_profiles.png", "fig_s4_hop_lengths.png", "fig_s5a_flux_share.png"])
    assert "psi_s" in figs.numbers["fits"]
    assert figs.numbers["summary"]["q_s"][0] == res.summary["q_s"][0]


def test_transport_of_a_run_that_moved_no_sand_says_so(ripples_executable, tmp_path):
    # u_* = 2 on a bed at rest, below the static threshold: no hop is ever recorded.
    case = tmp_path / "calm.toml"
    case.write_text(open(os.path.join(REPO, "tests", "data", "cli", "small_transport.toml")).read()
                    .replace("u_star = 6", "u_star = 2").replace("duration = 20", "duration = 4")
                    .replace("block_time = 2", "block_time = 1").replace("average_start = 10", "average_start = 1"))
    subprocess.run([ripples_executable, "run", str(case), "-o", str(tmp_path / "calm")], check=True,
                   capture_output=True)
    with pytest.raises(plots.NoData, match="no hops were recorded.*moved no sand"):
        plots.transport(tmp_path / "calm")


def test_transport_sweep(small_dispersion, threshold_toml):
    figs = check(plots.transport_sweep(small_dispersion, threshold_toml),
                 ["fig_s2_flux.png", "fig_2b_erosion_rate.png", "fig_s3bc_rescaled_flux.png"])
    assert len(figs.numbers["runs"]) == 3 and figs.numbers["fits"]["u_threshold"] == [4.0, 0.1]
    with pytest.raises(plots.NoData, match="need u_th"):
        plots.transport_sweep(small_dispersion)


def test_wind_profiles(res, small_run):
    figs = check(plots.wind_profiles(small_run), ["wind_profiles.png"])
    ax = figs["wind_profiles.png"].axes[1]
    assert ax.get_ylabel() == "(z - Z(x)) / d"
    # the mean wind drawn against the column's heights
    line = ax.lines[0]
    assert list(line.get_ydata()) == list(res.profiles["z"]) and list(line.get_xdata()) == list(res.profiles_mean["u"])


def test_emergence(res):
    figs = check(plots.emergence(res, snapshot=2, window=(10, 50), zmax=40),
                 ["fig1_grains_wind.png", "figS1_spacetime.png"])
    assert figs.numbers["snapshot"] == 2 and figs.numbers["window"] == (10, 50)
    assert figs.numbers["emerged_mode"] >= 1
    assert "snapshot 000002 at t = 10.00" in figs.text
    check(plots.spacetime(res, change=True, lowpass=5), ["figS1_spacetime.png"])
    with pytest.raises(plots.NoData, match="no snapshot 9"):
        plots.grains_wind(res, snapshot=9)


def test_ripple(res, small_dispersion):
    figs = check(plots.ripple(res, rebin=3), ["fig4_flux_modulation.png", "fig3b_growth_split.png"])
    assert "sigma_reptation" in figs.text and figs.numbers["split"]["split"]["mode"][0] == 1
    runs = results.open_study(small_dispersion).finished
    check(plots.ripple_winds(runs), ["fig4_winds.png"])
    with pytest.raises(ValueError, match="at least 1"):
        plots.ripple(res, rebin=0)


def test_dispersion_and_wind_scaling(small_dispersion):
    study = results.open_study(small_dispersion)
    figs = check(plots.dispersion(study), ["fig3a_dispersion.png", "fig3b_contributions.png"])
    assert len(figs.numbers["dispersion"][0]["runs"]) == 3
    assert "u*/u_th = 3" in figs.text
    figs = check(plots.wind_scaling(small_dispersion), ["fig2_wind_scaling.png", "figS7_c_lambda.png"])
    assert figs.numbers["winds"][0]["ratio"] == 3


def test_save(res, tmp_path):
    paths = plots.transport(res).save(tmp_path / "f")
    assert sorted(os.listdir(tmp_path / "f")) == sorted(paths)
    assert all(open(p, "rb").read(8) == b"\x89PNG\r\n\x1a\n" for p in paths.values())


def run(args, **kw):
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, **kw)


def test_command_line(small_run, tmp_path):
    out = tmp_path / "t"
    p = run(["-m", "ripples.plots", "transport", small_run, "-o", str(out)])
    assert p.returncode == 0, p.stderr
    assert sorted(os.listdir(out)) == ["fig_s3a_profiles.png", "fig_s4_hop_lengths.png", "fig_s5a_flux_share.png",
                                       "fits.toml"]
    assert p.stdout.startswith("psi_s: {'l_s': [") and p.stdout.endswith(f"figures in {out}/\n")
    p = run(["-m", "ripples.plots", "FIG1", small_run, "-o", str(tmp_path / "f1")])  # the paper's name, any case
    assert p.returncode == 0, p.stderr
    assert os.listdir(tmp_path / "f1") == ["fig1_grains_wind.png"] and "fig1_grains_wind.png: snapshot" in p.stdout
    p = run(["-m", "ripples.plots", "emergence", str(tmp_path)])  # not a run folder
    assert p.returncode == 1 and "has no run.h5" in p.stderr and "Traceback" not in p.stderr


def test_scripts(small_run, tmp_path):
    """The wrappers scripts/plot_*.py (make figures: plot_transport.py run out) write what they did."""
    p = run([os.path.join(REPO, "scripts", "plot_transport.py"), "run", small_run, "-o", str(tmp_path / "t")],
            cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert {"fig_s3a_profiles.png", "fits.toml"} <= set(os.listdir(tmp_path / "t"))
    png = tmp_path / "w.png"
    p = run([os.path.join(REPO, "scripts", "plot_wind_profiles.py"), os.path.join(small_run, "run.h5"), str(png)])
    assert p.returncode == 0 and p.stdout == f"wrote {png}\n", p.stderr
