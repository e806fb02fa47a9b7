"""Reading the output of ripples: a run folder (`open`) and a sweep, threshold or dispersion folder
(`open_study`), as numpy arrays and dicts, with the units of every array.

Units are the grain's throughout: lengths in d (the mean grain diameter), times in sqrt(d/g),
velocities in sqrt(g d), masses in m (a grain of diameter d). Every group of arrays is a `Table`
(a dict of numpy arrays) whose `units` dict gives each array's unit as a string, e.g.
`res.timeseries.units["q_s"] == "d sqrt(g d)"`; "1" means a pure number.

Files are opened read-only, each time something is read, and closed at once, so that an open
`Results` never holds run.h5 open (a `ripples resume` of the same folder can write it). A run still
going holds its run.h5 locked; reading it then needs `locking=False` (see `open`).

Only numpy, h5py and Python's tomllib are needed; xarray (python3-xarray) only for the
`*_dataset` methods.
"""
import builtins
import csv
import dataclasses
import glob
import os
import tomllib

import h5py
import numpy as np

__all__ = ["open", "open_study", "Results", "Study", "Snapshot", "Snapshots", "Table", "UNITS", "NotARun",
           "read_toml", "read_group", "run_config", "summary", "finished_runs", "transport_summary",
           "ripple_split", "growth_and_split", "wind_ratio", "wind_label", "dispersion",
           "dispersion_folders", "sine_bed_runs"]

# ---------------------------------------------------------------------------------------------
# Units, by group and array name. An array named NAME_error has the unit of NAME.

SQ_T = "sqrt(d/g)"      # time
SQ_V = "sqrt(g d)"      # velocity, and the bulk vertical flux densities and erosion/deposition rates
SQ_RATE = "sqrt(g/d)"   # growth rates, angular velocities
FLUX = "d sqrt(g d)"    # q_s: bulk volume per unit width and time
STRESS = "m g/d^2"      # shear stresses (rho_f u_*^2)
PER_LENGTH = "sqrt(g d)/d"  # psi(l) and the hop-height distributions: per unit hop length or height

UNITS = {
    "attrs": {"density_ratio": "1", "reynolds": "1", "u_star": SQ_V, "rho_f": "m/d^3",
              "nu": "d sqrt(g d)", "phi_b": "1", "shields": "1", "profiles_mean_samples": "1"},
    "timeseries": {"time": SQ_T, "step": "1", "kinetic_energy": "m g d", "potential_energy": "m g d",
                   "elastic_energy": "m g d", "contacts": "1", "max_overlap": "d", "q_s": FLUX,
                   "u_star": SQ_V},
    "snapshots": {"time": SQ_T, "step": "1", "position": "d", "velocity": SQ_V, "spin": SQ_RATE,
                  "diameter": "d", "id": "1", "fixed": "1"},
    "profiles": {"time": SQ_T, "z": "d", "u": SQ_V, "l": "d", "tau_p": STRESS, "tau_f": STRESS,
                 "phi": "1", "phi_z": "d"},
    "bed_elevation": {"time": SQ_T, "x": "d", "Z": "d"},
    "bed_analysis": {"time": SQ_T, "amplitude": "d", "dominant_mode": "1", "mode_amplitude": "d",
                     "mode_phase": "rad", "wavelength_mode": "d", "wavelength_autocorrelation": "d",
                     "followed_mode": "(1, d)", "growth_rate": SQ_RATE, "speed_phase": SQ_V,
                     "speed_spacetime": SQ_V, "independent_samples": "1",
                     "roughness_floor": f"({SQ_RATE}, {SQ_V})", "emergence": "1"},
    "diagnostics": {
        "z": "d", "x": "d", "levels": "d", "length_edges": "d", "height_edges": "d", "bed_surface": "d",
        "reptation_height": "d", "time": SQ_T, "time_start": SQ_T, "time_end": SQ_T, "q_s": FLUX,
        "phi": SQ_V, "flux": SQ_V, "volume_fraction": "1", "collisions": "1/(d^3 sqrt(d/g))",
        "psi": PER_LENGTH, "psi_bed": PER_LENGTH, "psi_upper": PER_LENGTH, "hop_height": PER_LENGTH,
        "hop_height_bed": PER_LENGTH, "erosion": SQ_V, "deposition": SQ_V, "hop_flux": FLUX,
        "erosion_rate": SQ_V, "erosion_bed": SQ_V, "deposition_bed": SQ_V, "landing_rate": SQ_V,
        "hop_flux_bed": FLUX, "hop_flux_upper": FLUX, "q_s_drift": FLUX, "z_bed": "d",
        "levels_used": "d", "steady_start": SQ_T, "p_coll": "1/d", "collision_rate": "1/(d^3 sqrt(d/g))",
        "xi": "d", "crest": "d", "bed": "d", "flux_below": FLUX,
        "mode": "(1, d, d, 1)", "hops": "1", "short_hops": SQ_V, "x_erosion": SQ_V, "x_deposition": SQ_V,
        "x_hop_flux": FLUX, "x_flux_below": FLUX, "x_flux": FLUX, "x_bed": "d", "x_bed_below": "d"},
    "bed_file": {"diameter": "d", "fixed": "1", "id": "1", "x": "d", "z": "d", "vx": SQ_V, "vz": SQ_V,
                 "omega": SQ_RATE, "id_a": "1", "id_b": "1", "spring": "d", "wall_id": "1", "wall_spring": "d"},
    "tracks": {"ids": "1", "time": SQ_T, "x": "d", "z": "d", "vx": SQ_V, "vz": SQ_V, "omega": SQ_RATE},
}


def _unit(kind, name):
    """The unit of array name in a group of kind, or None when it is not known."""
    table = UNITS[kind]
    if name in table:
        return table[name]
    if name.endswith("_error") and name[:-6] in table:
        return table[name[:-6]]
    if kind == "diagnostics" and name.startswith(("sigma_", "speed_")):  # the growth-rate split
        base = name[:-6] if name.endswith("_error") else name
        return SQ_RATE if base.startswith("sigma_") else SQ_V
    if kind == "diagnostics" and name.startswith(("erosion_", "deposition_")):
        return SQ_V
    if kind == "diagnostics" and name.startswith("hop_flux_"):
        return FLUX
    return None


class NotARun(ValueError):
    """A file or folder that exists but is not the ripples output it was opened as."""


class Table(dict):
    """A group of arrays: a dict of numpy arrays (subgroups as Tables) by name, and `units`, a dict
    of the units of those arrays whose unit is known (see UNITS), by the same names."""

    def __init__(self, data=(), units=None, name=""):
        super().__init__(data)
        self.units = dict(units or {})
        self.name = name

    def __repr__(self):
        items = ", ".join(f"{k}: {type(v).__name__ if isinstance(v, Table) else np.shape(v)}"
                          for k, v in self.items())
        return f"Table({self.name!r}, {{{items}}})"


def _table(group, kind, name=None):
    """A Table of the datasets of an h5py group, read whole (scalars as 0-d arrays, strings as str),
    its subgroups as Tables."""
    data, units = {}, {}
    for k, v in group.items():
        if isinstance(v, h5py.Group):
            data[k] = _table(v, kind, f"{name or group.name.lstrip('/')}/{k}")
        else:
            data[k] = _value(v)
            u = _unit(kind, k)
            if u is not None:
                units[k] = u
    return Table(data, units, name or group.name.lstrip("/"))


def _value(dataset):
    v = dataset[()]
    if isinstance(v, bytes):
        return v.decode()
    return v if isinstance(v, np.ndarray) else np.asarray(v)


# ---------------------------------------------------------------------------------------------
# The readers of the figure scripts (one TOML reader, one group reader, one per output).

def read_toml(path):
    """The TOML file at path, as a dict."""
    with builtins.open(path, "rb") as f:
        return tomllib.load(f)


def read_group(group):
    """A dict of the datasets in an h5py group, by name, each read whole (a scalar as a scalar);
    its subgroups as dicts of the same kind."""
    return {k: read_group(v) if isinstance(v, h5py.Group) else v[()] for k, v in group.items()}


def run_config(f):
    """The run's effective configuration, from run.h5's /config (TOML text), as a dict."""
    text = f["config"][()]
    return tomllib.loads(text.decode() if isinstance(text, bytes) else text)


def summary(run_dir):
    """The run's summary.toml (its steady-state results), or None if the run has not finished."""
    path = os.path.join(run_dir, "summary.toml")
    return read_toml(path) if os.path.isfile(path) else None


def finished_runs(folder, pattern="*", need_run_h5=False):
    """The run folders of folder (a sweep, a threshold or a dispersion folder) that match the glob
    pattern and hold summary.toml (and run.h5 with need_run_h5), in the order of their names."""
    runs = []
    for path in sorted(glob.glob(os.path.join(folder, pattern))):
        if os.path.isfile(os.path.join(path, "summary.toml")) and (
                not need_run_h5 or os.path.isfile(os.path.join(path, "run.h5"))):
            runs.append(path)
    return runs


def transport_summary(run_dir):
    """The steady-state transport of one run folder: the datasets of run.h5's
    /diagnostics/summary (its subgroups, the split of a followed mode, left out), the heights z,
    hop levels and histogram edges of /diagnostics, the wind's u_star, density_ratio, reynolds and
    phi_b, the bin height dz and the folder's name."""
    with _h5(os.path.join(run_dir, "run.h5")) as f:
        if "diagnostics/summary" not in f:
            raise NotARun(f"{run_dir}/run.h5 has no /diagnostics/summary (wind or diagnostics off, "
                             "or the run has not finished)")
        d = f["diagnostics"]
        s = d["summary"]
        r = {k: v[()] for k, v in s.items() if isinstance(v, h5py.Dataset)}
        r.update(z=d["z"][()], levels=d["levels"][()], length_edges=d["length_edges"][()],
                 height_edges=d["height_edges"][()])
        for key in ("u_star", "density_ratio", "reynolds", "phi_b"):
            r[key] = float(f.attrs[key])
    r["dz"] = float(r["z"][1] - r["z"][0])
    r["name"] = os.path.basename(os.path.normpath(run_dir))
    return r


def ripple_split(run_dir):
    """The growth-rate split of a run on a rippled bed (run.h5's /diagnostics/summary/{split,
    split_levels, ripple_frame}), the bed recorder's growth rate and phase speed ([nan, nan] when
    it has none) and the box length lx; None if the run has no split (no followed mode, or fewer
    than 3 blocks from output.average_start)."""
    with _h5(os.path.join(run_dir, "run.h5")) as f:
        d = f.get("diagnostics/summary")
        if d is None or "split" not in d:
            return None
        r = {"split": read_group(d["split"]), "levels": read_group(d["split_levels"]),
             "frame": read_group(d["ripple_frame"])}
        g = f["bed_analysis/summary"]
        nan = [float("nan"), float("nan")]
        r["bed_growth"] = g["growth_rate"][()] if "growth_rate" in g else nan
        r["bed_speed"] = g["speed_phase"][()] if "speed_phase" in g else nan
        r["lx"] = float(f["diagnostics/x"][-1] + f["diagnostics/x"][0])
    return r


def growth_and_split(run_dir):
    """The bed recorder's growth rate of a run's followed mode ([value, error]; [nan, nan] when it
    has none) and the run's growth-rate split (a dict of /diagnostics/summary/split; empty when it
    has none)."""
    with _h5(os.path.join(run_dir, "run.h5")) as f:
        s = f["diagnostics/summary"]
        split = read_group(s["split"]) if "split" in s else {}
        g = "bed_analysis/summary/growth_rate"
        return (f[g][()] if g in f else [float("nan"), float("nan")]), split


def wind_ratio(wind):
    """u_*/u_th of a configuration's [wind] table: u_star_over_threshold if given, else
    u_star / u_threshold; None when neither is known."""
    if wind.get("u_star_over_threshold", 0) > 0:
        return wind["u_star_over_threshold"]
    if wind.get("u_threshold", 0) > 0:
        return wind["u_star"] / wind["u_threshold"]
    return None


def wind_label(wind, u_star_format="g"):
    """How a figure names a run's wind: u*/u_th = R, or u* = U (in u_star_format) when the
    configuration gives no threshold."""
    if wind.get("u_star_over_threshold", 0) > 0:
        return f"u*/u_th = {wind['u_star_over_threshold']:g}"
    if wind.get("u_threshold", 0) > 0:
        return f"u*/u_th = {wind['u_star'] / wind['u_threshold']:.2f}"
    return f"u* = {wind['u_star']:{u_star_format}}"


def dispersion(folder):
    """A dispersion folder's dispersion.toml, as a dict."""
    return read_toml(os.path.join(folder, "dispersion.toml"))


def dispersion_folders(folder, d):
    """The folder and the folders its fit took runs from (`ripples dispersion --with`: [with]'s
    folders, relative to it); d is its dispersion.toml."""
    return [folder] + [os.path.join(folder, w) for w in d.get("with", {}).get("folders", [])]


def sine_bed_runs(folders):
    """The sine-bed run folders (NNN_wavenumber_mode=M...) of the given dispersion folders, sorted
    by path; unfinished ones too."""
    return sorted(r for p in folders for r in glob.glob(os.path.join(p, "*_wavenumber_mode=*")))


# ---------------------------------------------------------------------------------------------
# Opening files

def _h5(path, locking=True):
    """run.h5 (or a bed file) opened read-only, with HDF5's file locking unless locking is False."""
    try:
        return h5py.File(path, "r") if locking else h5py.File(path, "r", locking=False)
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: no such file") from None
    except OSError as e:
        if "lock" in str(e).lower():
            raise OSError(f"{path}: locked by the process writing it (a run still going): copy the folder "
                          f"and open the copy, or open it with locking=False ({e})") from None
        raise OSError(f"{path}: not a readable HDF5 file ({e})") from None


def open(path, *, locking=True):  # noqa: A001 (ripples.open, as the package names it)
    """The results of one run folder (run.h5, config.toml, summary.toml, bed.h5, final_bed.h5), or
    of the folder of the run.h5 given. FileNotFoundError names what is missing; ValueError says
    why a run.h5 is not one ripples wrote.

    locking=False reads a run.h5 that a running `ripples run` holds (HDF5's file locking off for
    this object's reads): what was written last may be incomplete, since the writer flushes only
    at its own pace; a copy of the folder is the safe way."""
    return Results(path, locking=locking)


def open_study(path):
    """A sweep, threshold or dispersion folder (`ripples sweep`, `threshold`, `dispersion`)."""
    return Study(path)


@dataclasses.dataclass(frozen=True)
class Snapshot:
    """One snapshot of the grains: N grains (the floor's glued grains included), in the order of
    run.h5 (not by id). position and velocity are N x 3 (x, y, z; y is 0: the box is
    quasi-two-dimensional), spin the angular velocity about y (N), diameter (N), id (N, a
    permutation of 0..N-1), fixed (N, bool: glued to the floor)."""
    index: int
    time: float
    step: int
    position: np.ndarray
    velocity: np.ndarray
    spin: np.ndarray
    diameter: np.ndarray
    id: np.ndarray
    fixed: np.ndarray
    units = UNITS["snapshots"]

    def __len__(self):
        return len(self.id)

    def by_id(self):
        """The same snapshot with the grains sorted by id."""
        o = np.argsort(self.id, kind="stable")
        return dataclasses.replace(self, position=self.position[o], velocity=self.velocity[o], spin=self.spin[o],
                                   diameter=self.diameter[o], id=self.id[o], fixed=self.fixed[o])


class Snapshots:
    """The snapshots of a run: len(s), s[i] (a Snapshot; negative i from the end), s.times, s.steps,
    s.at(t) (the snapshot nearest in time to t), and iteration over all of them."""

    def __init__(self, results):
        self._res = results
        with results._file() as f:
            g = f.get("snapshots")
            self.names = sorted(g.keys()) if g is not None else []
            self.times = np.array([float(g[n].attrs["time"]) for n in self.names])
            self.steps = np.array([int(g[n].attrs["step"]) for n in self.names], dtype=np.int64)
        self.units = {"times": SQ_T, "steps": "1"}

    def __len__(self):
        return len(self.names)

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(len(self)))]
        n = len(self.names)
        k = int(i)
        if not -n <= k < n:
            raise IndexError(f"snapshot {i}: the run has {n}" + (f" (0..{n - 1})" if n else ""))
        k %= n
        with self._res._file() as f:
            g = f["snapshots"][self.names[k]]
            return Snapshot(index=k, time=float(g.attrs["time"]), step=int(g.attrs["step"]),
                            position=g["position"][()], velocity=g["velocity"][()], spin=g["spin"][()],
                            diameter=g["diameter"][()], id=g["id"][()], fixed=g["fixed"][()].astype(bool))

    def __iter__(self):
        return (self[k] for k in range(len(self)))

    def at(self, time):
        """The snapshot nearest in time to time."""
        if not len(self):
            raise IndexError("the run has no snapshots (output.snapshot_interval = 0)")
        return self[int(np.argmin(np.abs(self.times - time)))]


def _cached(fn):
    """A read-only property computed once."""
    name = "_" + fn.__name__

    def get(self):
        if name not in self.__dict__:
            self.__dict__[name] = fn(self)
        return self.__dict__[name]

    get.__doc__ = fn.__doc__
    return property(get)


class Results:
    """The results of one run folder. See docs/python.md, "Reading results".

    res.path (the folder as given), res.run_h5, res.config (dict), res.summary (dict, or None: not
    finished, or no wind), res.attrs (run.h5's attributes: s, R, u_*, rho_f, nu, phi_b, ...),
    res.timeseries, res.profiles, res.profiles_mean, res.bed, res.bed_analysis, res.diagnostics,
    res.tracks (Tables; None when the run has no such group), res.snapshots (Snapshots),
    res.snapshot(i) / res.snapshot(time=t), res.initial_bed / res.final_bed (bed.h5 and
    final_bed.h5, Tables or None), res.units (every known unit, by HDF5 path)."""

    def __init__(self, path, *, locking=True):
        path = os.fspath(path)
        if os.path.isfile(path) and path.endswith(".h5"):
            run_h5, path = path, os.path.dirname(path) or "."
        else:
            if not os.path.isdir(path):
                raise FileNotFoundError(f"{path}: no such run folder")
            run_h5 = os.path.join(path, "run.h5")
            if not os.path.isfile(run_h5):
                hint = ""
                if _study_kind(path) is not None:
                    hint = f": a {_study_kind(path)} folder (ripples.open_study)"
                raise FileNotFoundError(f"{path}: not a ripples run folder, it has no run.h5{hint}")
        self.path, self.run_h5, self.locking = path, run_h5, locking
        with self._file() as f:
            missing = [g for g in ("config", "timeseries") if g not in f]
            if missing:
                raise NotARun(f"{run_h5}: not a ripples run file (no /{', /'.join(missing)})")
            self.attrs = {k: (v.decode() if isinstance(v, bytes) else v.item() if isinstance(v, np.generic) else v)
                          for k, v in f.attrs.items()}

    def __repr__(self):
        return f"ripples.Results({self.path!r})"

    def _file(self):
        return _h5(self.run_h5, self.locking)

    def read(self, name):
        """One dataset of run.h5 by its path ("diagnostics/bed_surface"), read whole; None if absent."""
        with self._file() as f:
            v = f.get(name)
            return _value(v) if isinstance(v, h5py.Dataset) else None

    def _group(self, name, kind):
        with self._file() as f:
            return _table(f[name], kind) if name in f else None

    @_cached
    def config(self):
        """The run's effective configuration (run.h5's /config, else config.toml), as a dict."""
        with self._file() as f:
            if "config" in f:
                return run_config(f)
        return read_toml(os.path.join(self.path, "config.toml"))

    @property
    def summary(self):
        """summary.toml (the steady-state results), as a dict; None when the folder has none (a run
        not finished, or one without the wind)."""
        return summary(self.path)

    @_cached
    def timeseries(self):
        """/timeseries: time, step, kinetic_energy, potential_energy, elastic_energy, contacts,
        max_overlap, q_s, u_star, one value per output.timeseries_interval."""
        return self._group("timeseries", "timeseries")

    @_cached
    def snapshots(self):
        return Snapshots(self)

    def snapshot(self, index=None, *, time=None):
        """Snapshot index (default the last; negative from the end), or the one nearest to time."""
        if time is not None:
            return self.snapshots.at(time)
        return self.snapshots[-1 if index is None else index]

    @_cached
    def profiles(self):
        """/profiles (with the wind): time; z, the fluid column's nodes in the bed-following height
        z - Z(x); u, l, tau_p, tau_f (len(time) x len(z)); phi, the grains' volume fraction
        (len(time) x len(phi_z)) binned at the heights phi_z, also in z - Z(x)."""
        return self._group("profiles", "profiles")

    @_cached
    def profiles_mean(self):
        """/profiles_mean: the means of the profiles from output.average_start (u, l, tau_p, tau_f on
        profiles' z, phi on phi_z); None when the run has none."""
        t = self._group("profiles_mean", "profiles")
        if t is not None and "profiles_mean_samples" in self.attrs:
            t.samples = int(self.attrs["profiles_mean_samples"])
        return t

    @_cached
    def bed(self):
        """/bed_elevation: time, x (column centres), Z (len(time) x len(x)), the bed elevation Z(x, t)
        about its mean."""
        return self._group("bed_elevation", "bed_elevation")

    @_cached
    def bed_analysis(self):
        """/bed_analysis: the profile analysis at every bed sample, and its summary (a Table)."""
        return self._group("bed_analysis", "bed_analysis")

    @_cached
    def diagnostics(self):
        """/diagnostics: the transport diagnostics (blocks, q_series, summary, ...; docs/transport.md)."""
        return self._group("diagnostics", "diagnostics")

    @property
    def transport(self):
        """/diagnostics/summary, the steady-state transport (a Table; None when the run has none)."""
        d = self.diagnostics
        return d.get("summary") if d is not None else None

    @_cached
    def tracks(self):
        """/tracks: ids, time and x, z, vx, vz, omega (len(time) x len(ids)); None without tracks."""
        t = self._group("tracks", "tracks")
        return t if t else None

    def _bed_file(self, name):
        path = os.path.join(self.path, name)
        if not os.path.isfile(path):
            return None
        with _h5(path, self.locking) as f:
            t = _table(f, "bed_file", name)
            t.attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
            return t

    @_cached
    def initial_bed(self):
        """bed.h5, the settled bed the run started from: grains and contacts (Tables); None if absent."""
        return self._bed_file("bed.h5")

    @_cached
    def final_bed(self):
        """final_bed.h5, the bed at the end of the run; None if absent."""
        return self._bed_file("final_bed.h5")

    @property
    def units(self):
        """Every known unit, by HDF5 path ("timeseries/q_s", "profiles/u", ...; the root's
        attributes as "attrs/NAME")."""
        out = {f"attrs/{k}": u for k, u in UNITS["attrs"].items() if k in self.attrs}
        for t in (self.timeseries, self.profiles, self.profiles_mean, self.bed, self.bed_analysis,
                  self.diagnostics, self.tracks):
            if t is not None:
                out.update(_flat_units(t))
        out.update({f"snapshots/{k}": u for k, u in UNITS["snapshots"].items()})
        return out

    def transport_summary(self):
        """The dict of `transport_summary` (the figures' reader of /diagnostics/summary)."""
        return transport_summary(self.path)

    # xarray --------------------------------------------------------------------------------

    def timeseries_dataset(self):
        """/timeseries as an xarray Dataset on the coordinate time, with units attrs."""
        xr = _xarray()
        ts = self.timeseries
        t = ts["time"]
        return xr.Dataset({k: ("time", v, _attrs(ts, k)) for k, v in ts.items() if k != "time"},
                          coords={"time": ("time", t, _attrs(ts, "time"))}, attrs=self._dataset_attrs())

    def profiles_dataset(self):
        """/profiles as an xarray Dataset: u, l, tau_p, tau_f on (time, z), phi on (time, phi_z), and
        the means of /profiles_mean, when present, as u_mean, ... on z (phi_mean on phi_z)."""
        xr = _xarray()
        p = self.profiles
        if p is None:
            raise ValueError(f"{self.run_h5}: no /profiles (the wind is off, or output.profile_interval = 0)")
        data = {}
        for k, v in p.items():
            if k in ("time", "z", "phi_z"):
                continue
            data[k] = (("time", "phi_z" if k == "phi" else "z"), v, _attrs(p, k))
        m = self.profiles_mean
        for k, v in (m or {}).items():
            data[k + "_mean"] = (("phi_z" if k == "phi" else "z",), v, _attrs(m, k))
        coords = {c: (c, p[c], _attrs(p, c)) for c in ("time", "z", "phi_z")}
        return xr.Dataset(data, coords=coords, attrs=self._dataset_attrs())

    def bed_dataset(self):
        """/bed_elevation and the series of /bed_analysis as an xarray Dataset: Z on (time, x), the
        analysis on time (on analysis_time if its samples are not the bed's)."""
        xr = _xarray()
        b = self.bed
        if b is None:
            raise ValueError(f"{self.run_h5}: no /bed_elevation (the wind is off, or output.profile_interval = 0)")
        data = {"Z": (("time", "x"), b["Z"], _attrs(b, "Z"))}
        coords = {"time": ("time", b["time"], _attrs(b, "time")), "x": ("x", b["x"], _attrs(b, "x"))}
        a = self.bed_analysis
        if a is not None:
            at = a["time"]
            dim = "time" if np.array_equal(at, b["time"]) else "analysis_time"
            if dim != "time":
                coords[dim] = (dim, at, _attrs(a, "time"))
            for k, v in a.items():
                if k != "time" and not isinstance(v, Table) and np.shape(v) == at.shape:
                    data[k] = (dim, v, _attrs(a, k))
        return xr.Dataset(data, coords=coords, attrs=self._dataset_attrs())

    def _dataset_attrs(self):
        return {"run": self.path, **{k: v for k, v in self.attrs.items() if isinstance(v, (int, float, str))}}


def _flat_units(t, prefix=None):
    prefix = t.name if prefix is None else prefix
    out = {f"{prefix}/{k}": u for k, u in t.units.items()}
    for k, v in t.items():
        if isinstance(v, Table):
            out.update(_flat_units(v, f"{prefix}/{k}"))
    return out


def _attrs(table, name):
    u = table.units.get(name)
    return {"units": u} if u is not None else {}


def _xarray():
    try:
        import xarray
    except ImportError:
        raise ImportError("ripples' *_dataset methods need xarray: install python3-xarray "
                          "(apt-get install python3-xarray)") from None
    return xarray


# ---------------------------------------------------------------------------------------------
# Studies: sweep, threshold and dispersion folders

def _study_kind(path):
    if os.path.isfile(os.path.join(path, "dispersion.toml")):
        return "dispersion"
    if os.path.isfile(os.path.join(path, "threshold.toml")):
        return "threshold"
    if os.path.isfile(os.path.join(path, "summary.csv")) or os.path.isfile(os.path.join(path, "summary.h5")):
        return "sweep"
    if any(os.path.isfile(os.path.join(p, "run.h5")) for p in glob.glob(os.path.join(path, "*"))):
        return "sweep"
    return None


class Study:
    """A sweep, threshold or dispersion folder: study.kind ("sweep", "threshold" or "dispersion"),
    study.runs (the run folders in it, by name), study.finished (those with summary.toml),
    study.summaries ({run name: summary.toml}, finished runs), study.threshold and
    study.dispersion (threshold.toml, dispersion.toml as dicts, or None), study.table (summary.csv
    as {column: numpy array}, or None), len(study), study[i] or study["NAME"] (ripples.open of
    that run) and iteration over the finished runs' Results."""

    def __init__(self, path):
        path = os.fspath(path)
        if not os.path.isdir(path):
            raise FileNotFoundError(f"{path}: no such folder")
        if os.path.isfile(os.path.join(path, "run.h5")):
            raise NotARun(f"{path}: a run folder, not a sweep (ripples.open)")
        self.path = path
        self.kind = _study_kind(path)
        if self.kind is None:
            raise FileNotFoundError(f"{path}: not a sweep, threshold or dispersion folder (no run folders, "
                                    "summary.csv, threshold.toml or dispersion.toml)")
        self.runs = sorted(p for p in glob.glob(os.path.join(path, "*"))
                           if os.path.isfile(os.path.join(p, "run.h5")) or os.path.isfile(os.path.join(p, "config.toml")))
        self.finished = finished_runs(path)
        self.names = [os.path.basename(p) for p in self.runs]

    def __repr__(self):
        return f"ripples.Study({self.path!r}, {self.kind}, {len(self.finished)}/{len(self.runs)} finished)"

    def __len__(self):
        return len(self.runs)

    def __getitem__(self, key):
        if isinstance(key, str):
            if key not in self.names:
                raise KeyError(f"{self.path}: no run {key!r}")
            return Results(os.path.join(self.path, key))
        return Results(self.runs[key])

    def __iter__(self):
        return (Results(p) for p in self.finished)

    @property
    def summaries(self):
        return {os.path.basename(p): summary(p) for p in self.finished}

    @property
    def threshold(self):
        p = os.path.join(self.path, "threshold.toml")
        return read_toml(p) if os.path.isfile(p) else None

    @property
    def dispersion(self):
        p = os.path.join(self.path, "dispersion.toml")
        return read_toml(p) if os.path.isfile(p) else None

    @property
    def table(self):
        p = os.path.join(self.path, "summary.csv")
        if not os.path.isfile(p):
            return None
        with builtins.open(p, newline="") as fh:
            rows = list(csv.DictReader(fh))
        if not rows:
            return {}
        out = {}
        for k in rows[0]:
            col = [r[k] for r in rows]
            try:
                out[k] = np.array([float(v) if v != "" else np.nan for v in col])
            except ValueError:
                out[k] = np.array(col)
        return out
