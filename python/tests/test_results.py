"""ripples.results on a small real run (conftest.small_run) and a small dispersion folder: shapes,
units, and values against facts that do not come from the reader (the configuration, the other
files of the folder, the model's own identities)."""
import os
import shutil
import subprocess
import sys
import textwrap
import tomllib

import h5py
import numpy as np
import pytest

from ripples import results


@pytest.fixture(scope="module")
def res(small_run):
    return results.open(small_run)


def test_timeseries_columns_shapes_units_and_spacing(res):
    ts = res.timeseries
    columns = {"time", "step", "kinetic_energy", "potential_energy", "elastic_energy", "contacts", "max_overlap",
               "q_s", "u_star"}
    assert columns <= set(ts)
    cfg = res.config
    n = round(cfg["time"]["duration"] / cfg["output"]["timeseries_interval"]) + 1
    assert all(ts[k].shape == (n,) for k in ts), {k: ts[k].shape for k in ts}
    assert set(ts.units) == set(ts)
    assert ts.units["time"] == "sqrt(d/g)" and ts.units["q_s"] == "d sqrt(g d)" and ts.units["u_star"] == "sqrt(g d)"
    assert res.units["timeseries/kinetic_energy"] == "m g d"
    t, step = ts["time"], ts["step"]
    dt = t[-1] / step[-1]  # the time step
    assert np.all(np.diff(t) > 0)
    # a sample every timeseries_interval, at the first step past it
    assert np.allclose(np.diff(t), cfg["output"]["timeseries_interval"], atol=1.01 * dt)
    assert np.all(step == np.round(step)) and np.all(np.diff(step) > 0)
    assert np.allclose(ts["u_star"], 3 * 4)  # u_* = 3 u_th, u_th = 4
    assert np.all(ts["max_overlap"] >= 0) and np.all(ts["max_overlap"] < cfg["checks"]["max_overlap"])


def test_snapshots_by_index_and_time(res, small_run):
    cfg = res.config
    snaps = res.snapshots
    assert len(snaps) == round(cfg["time"]["duration"] / cfg["output"]["snapshot_interval"]) + 1
    dt = res.timeseries["time"][-1] / res.timeseries["step"][-1]
    assert np.allclose(snaps.times, np.arange(len(snaps)) * cfg["output"]["snapshot_interval"], atol=1.01 * dt)
    assert res.snapshot(time=7.0).index == 1 and res.snapshot(time=1e9).index == len(snaps) - 1
    assert res.snapshot().index == len(snaps) - 1 and res.snapshot(-len(snaps)).index == 0
    with pytest.raises(IndexError):
        snaps[len(snaps)]
    # the grains of the settled bed the run started from (bed.h5), floor included
    with h5py.File(os.path.join(small_run, "bed.h5"), "r") as f:
        bed_id, bed_d, bed_fixed = f["grains/id"][()], f["grains/diameter"][()], f["grains/fixed"][()]
    n = len(bed_id)
    assert n > cfg["bed"]["count"]  # the poured grains and the floor's glued ones
    for s in snaps:
        assert s.position.shape == (n, 3) and s.velocity.shape == (n, 3)
        assert s.spin.shape == s.diameter.shape == s.id.shape == s.fixed.shape == (n,)
        assert np.array_equal(np.sort(s.id), np.arange(n))
        assert s.fixed.dtype == bool and s.fixed.sum() == bed_fixed.sum()
        assert np.all(s.position[:, 1] == 0) and np.all(s.position[:, 0] >= 0)
        assert np.all(s.position[:, 0] < cfg["domain"]["lx"])
    first = snaps[0].by_id()
    assert np.array_equal(first.diameter, bed_d[np.argsort(bed_id)])
    assert np.array_equal(first.id, np.arange(n))
    assert snaps[0].units["position"] == "d" and snaps[0].units["spin"] == "sqrt(g/d)"


def test_profiles_and_their_means(res):
    p, pm, cfg = res.profiles, res.profiles_mean, res.config
    nt = round(cfg["time"]["duration"] / cfg["output"]["profile_interval"]) + 1
    assert p["time"].shape == (nt,)
    for k in ("u", "l", "tau_p", "tau_f"):
        assert p[k].shape == (nt, len(p["z"])) and pm[k].shape == p["z"].shape
    assert p["phi"].shape == (nt, len(p["phi_z"])) and pm["phi"].shape == p["phi_z"].shape
    assert p.units["u"] == "sqrt(g d)" and p.units["z"] == "d" and p.units["tau_p"] == "m g/d^2"
    assert np.all(np.diff(p["z"]) > 0)
    # the means are those of the samples from output.average_start on
    late = p["time"] >= cfg["output"]["average_start"] - 1e-9
    assert pm.samples == late.sum()
    assert np.allclose(pm["u"], p["u"][late].mean(axis=0), rtol=1e-12, atol=1e-12)
    # the column's momentum balance, tau_f = rho_f u_*^2 - tau_p (docs/model.md "Fluid")
    tau = res.attrs["rho_f"] * res.attrs["u_star"] ** 2
    assert np.allclose(p["tau_p"] + p["tau_f"], tau, rtol=1e-9)
    assert np.allclose(pm["tau_p"] + pm["tau_f"], tau, rtol=1e-9)


def test_bed_elevation_and_analysis(res):
    b, a, cfg = res.bed, res.bed_analysis, res.config
    lx = cfg["domain"]["lx"]
    nx = round(lx / cfg["wind"]["bed_dx"])
    assert b["Z"].shape == (len(b["time"]), len(b["x"])) == (len(b["time"]), nx)
    assert np.allclose(b["x"], (np.arange(nx) + 0.5) * lx / nx)
    assert np.allclose(b["Z"].mean(axis=1), 0, atol=1e-9)  # Z is the deviation from the mean
    assert np.array_equal(a["time"], b["time"])
    # amplitude: sqrt(2) rms(Z) of each profile
    assert np.allclose(a["amplitude"], np.sqrt(2) * b["Z"].std(axis=1), rtol=1e-9)
    # the sine bed's mode: a 2 d sinusoid at first
    assert a["summary"]["followed_mode"][0] == cfg["bed"]["wavenumber_mode"]
    assert abs(a["mode_amplitude"][0] - cfg["bed"]["amplitude"]) < 0.5
    assert b.units["Z"] == "d" and a.units["mode_phase"] == "rad"
    assert a["summary"].units["growth_rate"] == "sqrt(g/d)"
    assert np.array_equal(res.read("bed_analysis/summary/growth_rate"), a["summary"]["growth_rate"])
    assert res.read("bed_analysis/nothing") is None


def test_diagnostics_and_summary(res):
    s, d, cfg = res.summary, res.diagnostics, res.config
    blocks = d["blocks"]
    nb = int(cfg["time"]["duration"] // cfg["diagnostics"]["block_time"])
    assert blocks["time_start"].shape == blocks["q_s"].shape == (nb,)
    assert blocks["phi"].shape == (nb, len(d["z"]))
    # contiguous blocks of block_time (at the first sample past it), the last one cut by the end of the run
    length = blocks["time_end"] - blocks["time_start"]
    assert np.array_equal(blocks["time_start"][1:], blocks["time_end"][:-1]) and blocks["time_start"][0] == 0
    assert np.allclose(length[:-1], cfg["diagnostics"]["block_time"], atol=0.01)
    assert 0 < length[-1] <= cfg["diagnostics"]["block_time"] + 0.01
    assert abs(blocks["time_end"][-1] - cfg["time"]["duration"]) < 0.01
    # summary.toml and /diagnostics/summary hold the same steady state
    tr = res.transport
    assert tr is d["summary"]
    assert np.allclose(tr["q_s"], s["q_s"]) and np.allclose(tr["erosion_rate"], s["erosion_rate"])
    assert tr["split"]["mode"][0] == cfg["bed"]["wavenumber_mode"]
    # q_s of the time series from the steady start, against summary.toml's value and error
    ts = res.timeseries
    late = ts["time"] >= s["steady_start"]
    q, err = s["q_s"]
    assert err > 0 and abs(ts["q_s"][late].mean() - q) < 2 * err
    qs = d["q_series"]
    assert abs(qs["q_s"][qs["time"] >= s["steady_start"]].mean() - q) < 2 * err
    assert tr.units["q_s"] == "d sqrt(g d)" and tr.units["phi_error"] == "sqrt(g d)"
    assert tr["split"].units["sigma_reptation"] == "sqrt(g/d)"
    assert res.units["diagnostics/summary/split/speed_total"] == "sqrt(g d)"


def test_configuration_attrs_tracks_and_beds(res, small_run):
    with open(os.path.join(small_run, "config.toml"), "rb") as f:
        assert res.config == tomllib.load(f)
    assert res.config["bed"]["count"] == 800
    assert res.attrs["density_ratio"] == res.config["wind"]["density_ratio"]
    assert res.attrs["u_star"] == 12
    tr = res.tracks
    assert list(tr["ids"]) == [100, 500]
    assert tr["x"].shape == (len(tr["time"]), 2) and tr.units["vx"] == "sqrt(g d)"
    fb = res.final_bed
    assert fb.attrs["format"] == "ripples-bed"
    assert np.array_equal(np.sort(fb["grains"]["id"]), np.arange(len(res.snapshot())))
    # final_bed.h5 is the last snapshot's state
    last = res.snapshot().by_id()
    o = np.argsort(fb["grains"]["id"])
    assert np.allclose(fb["grains"]["x"][o], last.position[:, 0]) and np.allclose(fb["grains"]["z"][o], last.position[:, 2])


def test_unfinished_run_has_no_summary(small_run, tmp_path):
    for name in ("run.h5", "config.toml"):
        shutil.copy(os.path.join(small_run, name), tmp_path / name)
    r = results.open(tmp_path)
    assert r.summary is None
    assert r.timeseries["time"].shape == results.open(small_run).timeseries["time"].shape
    assert results.open(tmp_path / "run.h5").path == str(tmp_path)  # a run.h5 opens its folder


def test_bad_input(tmp_path, small_run):
    missing = tmp_path / "nowhere"
    with pytest.raises(FileNotFoundError, match="nowhere: no such run folder"):
        results.open(missing)
    with pytest.raises(FileNotFoundError, match="has no run.h5"):
        results.open(tmp_path)
    (tmp_path / "run.h5").write_text("not HDF5")
    with pytest.raises(OSError, match="not a readable HDF5 file"):
        results.open(tmp_path)
    h5py.File(tmp_path / "run.h5", "w").close()
    with pytest.raises(ValueError, match="not a ripples run file"):
        results.open(tmp_path)
    with pytest.raises(results.NotARun, match="a run folder, not a sweep"):
        results.open_study(small_run)
    with pytest.raises(FileNotFoundError):
        results.open_study(missing)


def test_xarray_datasets(res):
    pytest.importorskip("xarray")
    ds = res.timeseries_dataset()
    assert ds["time"].attrs["units"] == "sqrt(d/g)" and ds["q_s"].attrs["units"] == "d sqrt(g d)"
    assert ds["q_s"].dims == ("time",) and ds.sizes["time"] == len(res.timeseries["time"])
    pd = res.profiles_dataset()
    assert pd["u"].dims == ("time", "z") and pd["phi"].dims == ("time", "phi_z")
    assert pd["u_mean"].dims == ("z",) and pd["z"].attrs["units"] == "d"
    bd = res.bed_dataset()
    assert bd["Z"].dims == ("time", "x") and bd["amplitude"].dims == ("time",)
    assert bd["x"].attrs["units"] == "d" and bd.attrs["density_ratio"] == res.attrs["density_ratio"]


def test_datasets_without_xarray(res, monkeypatch):
    monkeypatch.setitem(sys.modules, "xarray", None)  # import xarray now fails
    with pytest.raises(ImportError, match="python3-xarray"):
        res.timeseries_dataset()


def test_a_running_process_lock(small_run, tmp_path):
    """A run.h5 held open for writing by another process (as by a run still going) is refused
    with a message that says so; locking=False reads it."""
    shutil.copy(os.path.join(small_run, "run.h5"), tmp_path / "run.h5")
    holder = subprocess.Popen([sys.executable, "-c", textwrap.dedent(f"""
        import sys, time, h5py
        f = h5py.File({str(tmp_path / 'run.h5')!r}, "a")
        print("open", flush=True)
        sys.stdin.read()
        """)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "open"
        with pytest.raises(OSError, match="locked by the process writing it"):
            results.open(tmp_path)
        r = results.open(tmp_path, locking=False)
        assert len(r.timeseries["time"]) > 0
    finally:
        holder.communicate("")


def test_study(small_dispersion):
    st = results.open_study(small_dispersion)
    assert st.kind == "dispersion" and len(st) == 3 and len(st.finished) == 3
    d = st.dispersion
    assert [round(p["k"] * 60 / (2 * np.pi)) for p in d["point"]] == [1, 2, 3]
    names = sorted(st.summaries)
    assert names == st.names and all("q_s" in s for s in st.summaries.values())
    assert st.threshold is None
    table = st.table
    assert list(table["run"]) == names and np.allclose(table["bed.wavenumber_mode"], [1, 2, 3])
    assert np.allclose(table["q_s"], [st.summaries[n]["q_s"][0] for n in names])
    assert st[names[1]].config["bed"]["wavenumber_mode"] == 2 and st[0].path == st.runs[0]
    assert [r.config["bed"]["wavenumber_mode"] for r in st] == [1, 2, 3]
    with pytest.raises(FileNotFoundError, match="open_study"):
        results.open(small_dispersion)
