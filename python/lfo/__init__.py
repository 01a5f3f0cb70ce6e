"""lfo — low-frequency oscillations (LFOs) of vertically vibrated granular columns.

An event-driven simulator of rough inelastic spheres in a vibrated box (libsim), the paper's
continuum and thermodynamic models and a hydrodynamic model of the LFO (libmodel), and studies of
many runs (librun), from Python. The same code as the command-line tools ``lfo-sim`` and
``lfo-model``: the same run folders, the same bits, the same one-line errors.

A first run, its fit and its spectrum::

    import lfo
    cfg = lfo.Config()                      # the built-in column (data/configs/column.toml)
    cfg["run.periods"] = 300                # validated by the schema, as --set is
    lfo.run(cfg, "col", seeds=[1, 2, 3], jobs=3)
    df = lfo.fit(["col"])                   # omega0 (fit, ACF, argmax) ± errors beside every model
    s = lfo.spectrum("col")                 # arrays: omega, psd, psd_smoothed, psd_fit, ...
    r = lfo.read_run("col/seed-0001")       # every dataset of run.h5 as numpy arrays

Units are the simulation's: lengths in particle diameters d, times in t_g = sqrt(d/g),
frequencies in rad/t_g (docs/file-formats.md). Errors are :class:`lfo.Error` subclasses
(:class:`ConfigError`, :class:`InputError`, :class:`CheckpointError`, :class:`SweepSpecError`,
:class:`RunError`). docs/python.md is the guide.
"""

import os
import sys
import warnings

from . import _lfo
from ._errors import CheckpointError, ConfigError, Error, InputError, RunError, SweepSpecError

__version__ = _lfo.__version__
__all__ = [
    "Config", "keys", "run", "resume", "Sweep", "SweepPlan", "Run", "read_run", "status", "fit", "fit_result",
    "spectrum", "predict", "phase", "Simulation", "Error", "ConfigError", "CheckpointError", "InputError",
    "SweepSpecError", "RunError", "__version__",
]


def _path(p, what):
    if isinstance(p, (bytes, bytearray)):
        p = os.fsdecode(p)
    if not isinstance(p, (str, os.PathLike)):
        raise TypeError(f"{what}: allowed a path (str or os.PathLike), got {type(p).__name__}")
    p = os.fspath(p)
    if p == "":
        raise ValueError(f"{what}: the path is empty")
    return p


def _paths(dirs, what):
    if isinstance(dirs, (str, bytes, os.PathLike)):
        dirs = [dirs]
    out = [_path(d, what) for d in dirs]
    if not out:
        raise ValueError(f"{what}: no folder given")
    return out


# ---------------------------------------------------------------------------------------------
# Configs
# ---------------------------------------------------------------------------------------------
class Config:
    """A run's configuration: every key of the schema (``lfo.keys()``, docs/config.md), resolved
    and validated.

    ``Config()`` is the built-in column (data/configs/column.toml), ``Config("my.toml")`` a file,
    ``Config.empty()`` the schema's defaults alone (``box.lx`` etc. still required before a run).
    ``sets=["drive.strength=64"]`` applies overrides as ``--set`` does.

    Keys are read and set by name; a value is validated exactly as a config file or ``--set`` is,
    with the same one-line message (:class:`ConfigError`)::

        cfg["drive.strength"] = 64
        cfg["drive.strength"]          # 64.0
        cfg.check()["period"]          # the derived values (omega, T, S, Gamma, N, memory, ...)

    Setting one member of an exclusive group (``drive.omega`` / ``drive.strength`` /
    ``drive.gamma``; ``particles.n`` / ``particles.filling``; the run-length keys) replaces the
    others, as in a file. A Config is a value: ``copy()`` it to branch.
    """

    __slots__ = ("_p",)

    def __init__(self, source=None, *, sets=None):
        sets = list(sets or [])
        if isinstance(source, Config):
            self._p = _lfo.config_copy(source._p) if not sets else _lfo.config_parse(source.to_toml(), sets)
        elif source is None:
            self._p = _lfo.config_default(sets)
        else:
            self._p = _lfo.config_load(_path(source, "Config"), sets)

    @classmethod
    def builtin(cls, sets=None):
        """The built-in column (data/configs/column.toml)."""
        return cls(None, sets=sets)

    @classmethod
    def empty(cls, sets=None):
        """The schema's defaults alone: no box, no drive given (set them before a run)."""
        c = cls.__new__(cls)
        c._p = _lfo.config_empty(list(sets or []))
        return c

    @classmethod
    def from_toml(cls, text, sets=None):
        """A config from TOML text (e.g. a run's ``config.toml``, or ``run.attrs["config"]``)."""
        c = cls.__new__(cls)
        c._p = _lfo.config_parse(str(text), list(sets or []))
        return c

    def __getitem__(self, key):
        return _lfo.config_get(self._p, self._key(key))

    def __setitem__(self, key, value):
        self._p = _lfo.config_set(self._p, self._key(key), value)

    def __contains__(self, key):
        return isinstance(key, str) and _lfo.is_key(key)

    def __iter__(self):
        return iter(self.keys())

    def __eq__(self, other):
        return isinstance(other, Config) and self.to_toml() == other.to_toml()

    def __repr__(self):
        try:
            d = self.check()
            return (f"<lfo.Config N={d.get('n')} S={d.get('strength')} Gamma={d.get('gamma')} "
                    f"periods={d.get('duration', 0) / d['period'] if d.get('period') else 'n/a'}>")
        except Error as e:
            return f"<lfo.Config (not runnable: {e})>"

    @staticmethod
    def _key(key):
        if not isinstance(key, str):
            raise TypeError(f"config keys are strings 'section.key', got {type(key).__name__}")
        return key

    def keys(self):
        """The keys this config holds a value for, in documentation order (a group's members
        resolved through another member, e.g. drive.omega where drive.strength was given, are left out)."""
        out = []
        for k in _lfo.config_keys():
            try:
                _lfo.config_get(self._p, k)
                out.append(k)
            except ConfigError:
                pass
        return out

    def items(self):
        """(key, value) pairs, as ``keys()``."""
        return [(k, self[k]) for k in self.keys()]

    def set(self, **values):
        """Sets several keys at once, given as ``section__key=value`` (``drive__strength=64``);
        returns self. Keys that must come together (init.kind and init.continue_from) are applied in order."""
        self._p = _lfo.config_set_many(self._p, [(k.replace("__", "."), v) for k, v in values.items()])
        return self

    def update(self, mapping):
        """Sets the keys of ``mapping`` ({"drive.strength": 64, ...}) in order; returns self."""
        self._p = _lfo.config_set_many(self._p, list(dict(mapping).items()))
        return self

    def copy(self):
        """An independent copy."""
        return Config(self)

    def check(self):
        """The derived values (physics.md §1.1, §2.1) as a dict — omega, frequency, period, strength,
        gamma, n, t_end, samples, memory_bytes, ... — after checking that the engine resolves the
        time step (as ``lfo-sim check`` does). Raises :class:`ConfigError` if not."""
        return _lfo.config_derived(self._p)

    def to_toml(self):
        """The resolved config as TOML: every key, runnable as it is (config.toml's bytes)."""
        return _lfo.config_toml(self._p)

    def to_dict(self):
        """The resolved config as {section: {key: value}}."""
        return _lfo.config_dict(self._p)

    def save(self, path):
        """Writes the TOML to ``path`` whole or not at all (a temporary file, then a rename)."""
        path = _path(path, "save")
        tmp = os.path.join(os.path.dirname(path) or ".", f".{os.path.basename(path)}.{os.getpid()}.tmp")
        with open(tmp, "w") as f:
            f.write(self.to_toml())
        os.replace(tmp, path)

    @property
    def ensemble_key(self):
        """The hash that groups runs differing only in their seed (run.h5 attribute ensemble_key)."""
        return _lfo.config_ensemble_key(self._p)


def keys():
    """The config schema: one dict per key with key, type, unit, default, allowed, meaning (and
    min, max, min_exclusive, max_exclusive for numbers) — ``lfo-sim keys --json``."""
    return _lfo.schema()


def _config(cfg):
    if cfg is None:
        return Config()
    if isinstance(cfg, Config):
        return cfg
    if isinstance(cfg, (str, os.PathLike)):
        return Config(cfg)
    raise TypeError(f"config: allowed an lfo.Config, a config file's path or None (the built-in column), got {type(cfg).__name__}")


# ---------------------------------------------------------------------------------------------
# Runs
# ---------------------------------------------------------------------------------------------
def _in_notebook():
    try:
        from IPython import get_ipython
        return get_ipython() is not None and "IPKernelApp" in get_ipython().config
    except Exception:
        return False


class _Bar:
    """A tqdm bar fed by the progress dicts (percent of the work, events/s, runs done)."""

    def __init__(self, desc):
        from tqdm.auto import tqdm
        self.bar = tqdm(total=100.0, desc=desc, unit="%", bar_format="{l_bar}{bar}| {n:.1f}/100% [{elapsed}<{remaining}{postfix}]")

    def __call__(self, p):
        self.bar.n = round(100 * p["fraction"], 1)
        self.bar.set_postfix_str(f"{p['events_per_second']:.3g} events/s, {p['done']}/{p['runs']} runs", refresh=False)
        self.bar.refresh()

    def close(self):
        self.bar.close()


def _progress(progress, desc):
    """'auto': a tqdm bar on a terminal or in a notebook when tqdm is installed, else nothing;
    a callable: called with a dict (runs, done, fraction, events, events_per_second, elapsed, eta,
    t, t_end, period) about every 0.1 s on the calling thread; None or False: nothing."""
    if progress is None or progress is False:
        return None, None
    if callable(progress):
        return progress, None
    if progress == "auto":
        if not (sys.stderr.isatty() or _in_notebook()):
            return None, None
        try:
            bar = _Bar(desc)
        except ImportError:
            return None, None
        return bar, bar
    raise TypeError("progress: allowed 'auto', a callable taking a dict, or None")


def _with_progress(progress, desc, call):
    cb, bar = _progress(progress, desc)
    try:
        return call(cb)
    finally:
        if bar is not None:
            bar.close()


def _seeds(seeds):
    if seeds is None:
        return []
    if isinstance(seeds, str):
        return list(_lfo.parse_seeds(seeds))
    if isinstance(seeds, bool):
        raise TypeError("seeds: allowed an int, a list of ints or a range text 'A-B'")
    try:
        import numbers
        if isinstance(seeds, numbers.Integral):
            return [int(seeds)]
        out = [int(s) for s in seeds]
    except TypeError:
        raise TypeError("seeds: allowed an int, a list of ints or a range text 'A-B'") from None
    if not out:
        raise ValueError("seeds: the list is empty")
    return out


def _jobs(jobs, none_is_cores=True):
    """``jobs``: an integer ≥ 1, or None for the cores this process may use (where allowed)."""
    jobs = _cores() if jobs is None and none_is_cores else jobs
    if not isinstance(jobs, int) or isinstance(jobs, bool) or jobs < 1:
        raise ValueError(f"jobs: allowed an integer ≥ 1, got {jobs!r}")
    return jobs


def _cores():
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1))


def run(config=None, out=None, *, seeds=None, jobs=1, force=False, progress="auto"):
    """Runs a simulation into the run folder ``out`` (``lfo-sim run``): run.h5, summary.json, the
    CSV profiles, final_state.bin and config.toml (docs/file-formats.md).

    ``config``: an :class:`lfo.Config`, a config file's path, or None (the built-in column).
    ``seeds``: an ensemble — a list of seeds, an int, or "1-10" — one run each in
    ``out/seed-NNNN/`` (``jobs`` at a time); None runs the config's own ``init.seed`` into ``out``.
    ``force``: overwrite a folder that holds a run. ``progress``: see below.

    The engine runs with the GIL released. Ctrl-C checkpoints every running run and raises
    KeyboardInterrupt; :func:`lfo.resume` continues it bit for bit. Returns the summaries (the
    content of each summary.json, and the run's folder as "dir"), one per run, in seed order —
    always a list.

    ``progress``: 'auto' (a tqdm bar on a terminal or in a notebook, when tqdm is installed), a
    callable taking a dict (runs, done, fraction, events, events_per_second, elapsed, eta, t,
    t_end, period; about every 0.1 s, on this thread), or None.
    """
    cfg = _config(config)
    if out is None:
        out = "column-run"
    out = _path(out, "out")
    jobs = _jobs(jobs, none_is_cores=False)
    s = _seeds(seeds)
    return _with_progress(progress, f"lfo run {out}", lambda cb: _lfo.run(cfg._p, out, s, jobs, bool(force), cb))


def resume(dir, *, jobs=None, progress="auto"):
    """Continues an interrupted run from its last checkpoint (``lfo-sim resume``), or finishes an
    ensemble folder's unfinished members. The result is bit for bit the uninterrupted run's.
    Returns the summaries of the runs it finished (a list). :class:`InputError` for a finished run
    or a folder that is neither a run nor an ensemble."""
    dir = _path(dir, "resume")
    jobs = _jobs(jobs)
    return _with_progress(progress, f"lfo resume {dir}", lambda cb: _lfo.resume(dir, jobs, cb))


def status(dir):
    """A run folder's state from its files: 'empty' (no config.toml), 'configured' (not started,
    or stopped before its first checkpoint), 'interrupted' (a checkpoint to resume) or 'finished'."""
    return _lfo.folder_status(_path(dir, "status"))


# ---------------------------------------------------------------------------------------------
# Sweeps
# ---------------------------------------------------------------------------------------------
class SweepPlan:
    """The runs of one shard of a sweep, planned against what its folder holds: the folders are
    made and locked (no other process writes them while this plan lives) and config.toml written.
    ``jobs`` lists the folders to run, ``skipped`` the runs finished before, ``others`` the runs of
    other shards. ``run()`` runs them; ``release()`` gives the folders up without running."""

    def __init__(self, plan):
        self._plan = plan

    out = property(lambda self: self._plan.out, doc="the sweep's folder")
    jobs = property(lambda self: self._plan.jobs, doc="the run folders this plan runs, in order")
    runs = property(lambda self: self._plan.runs, doc="runs of the whole sweep")
    skipped = property(lambda self: self._plan.skipped, doc="this shard's runs finished before")
    others = property(lambda self: self._plan.others, doc="runs of the other shards")

    def run(self, jobs=None, progress="auto"):
        """Runs the planned runs, ``jobs`` at a time (default: the cores; a walk's steps run in
        order, one chain per grid point and seed), rewriting sweep.json before and after. Ctrl-C
        checkpoints them (KeyboardInterrupt); planning the sweep again continues. Returns the
        summaries of the runs it finished."""
        jobs = _jobs(jobs)
        return _with_progress(progress, f"lfo sweep {self.out}", lambda cb: self._plan.run(jobs, cb))

    def release(self):
        """Gives the folders' locks up without running."""
        self._plan.release()

    def __repr__(self):
        return f"<lfo.SweepPlan {self.out}: {len(self.jobs)} to run, {self.skipped} finished before, {self.others} in other shards>"


class Sweep:
    """A sweep spec (docs/sweeps.md): a base config, fixed overrides, a grid (and zip) over keys,
    seeds, and optionally a walk. The same planning as ``lfo-sim sweep``: the same folder names,
    seed-major order, walk chains and shard membership (``shard="I/N"`` or "auto" for a SLURM array
    task), so that a sweep started from the command line continues from Python and back.

        sw = lfo.Sweep("data/studies/phase-mini.toml")
        sw.run("runs/phase-mini", jobs=4)      # or: sw.plan(out, shard="0/4").run()
        sw.status("runs/phase-mini")           # counts by state, and every run
    """

    def __init__(self, spec):
        self._spec = _lfo.SweepSpec(_path(spec, "Sweep"))

    path = property(lambda self: self._spec.path, doc="the spec file")
    hash = property(lambda self: self._spec.hash, doc="the spec's hash (sweep.json spec_hash)")
    seeds = property(lambda self: self._spec.seeds, doc="the seeds of every point")
    swept = property(lambda self: self._spec.swept, doc="the swept keys, in order")
    walk_key = property(lambda self: self._spec.walk_key, doc="the walked key, or None")
    points = property(lambda self: self._spec.points, doc="the points: name, keys, and a walk's step, leg and predecessor")

    def runs(self, out, shard=None):
        """Every run (or one shard's) as a dict — dir, point, seed, unit (seed-major place), chain,
        keys, status — resolved and validated without writing anything."""
        return self._spec.runs(_path(out, "out"), shard or "")

    def plan(self, out, *, shard=None, force=False):
        """Plans this shard's runs into ``out`` (see :class:`SweepPlan`): a finished run of the same
        config is skipped, an interrupted one resumes, one of another config is refused unless
        ``force``. Writes sweep.json."""
        return SweepPlan(self._spec.plan(_path(out, "out"), shard or "", bool(force)))

    def run(self, out, *, jobs=None, shard=None, force=False, progress="auto"):
        """Runs the sweep (or a shard of it) into ``out``. ``shard="I/N"`` or "auto":
        ``plan(out, shard=shard, force=force).run(jobs, progress)`` (returns the summaries).
        ``shard="dynamic"``: claim the next unfinished, unlocked run until none is left, as
        ``lfo-sim sweep --shard dynamic`` does, so that this process shares the sweep with any
        others (returns {"ran", "finished", "skipped_finished", "skipped_locked", "status", "log"};
        status 75: interrupted, resumable)."""
        if shard == "dynamic":
            jobs = _jobs(jobs)
            return _with_progress(progress, f"lfo sweep {out}", lambda cb: self._spec.run_dynamic(_path(out, "out"), jobs, bool(force), cb))
        return self.plan(out, shard=shard, force=force).run(jobs=jobs, progress=progress)

    def status(self, out):
        """Where the sweep in ``out`` stands (``lfo-sim sweep --status --json``): {"counts": {finished,
        running, interrupted, failed, pending}, "runs": [dir, point, seed, state, since, and pid/host
        (running), error (failed), wall_seconds (finished)], "runs_total", "spec", "spec_hash"}."""
        return _lfo.sweep_status(_path(out, "out"))

    def __repr__(self):
        return f"<lfo.Sweep {self.path}: {len(self.points)} points × {len(self.seeds)} seeds>"


# ---------------------------------------------------------------------------------------------
# Reading runs
# ---------------------------------------------------------------------------------------------
class Run:
    """A finished run folder, read whole: every dataset of run.h5 as a numpy array (read straight
    into it; the properties below return those same arrays, never copies), its attributes, the
    resolved config and summary.json.

    ``run["series/z_cm"]`` reaches any dataset by its path; ``run.units[path]`` and
    ``run.descriptions[path]`` say what it is. Groups: ``series``, ``profiles`` (``lab``, ``floor``,
    ``centred``), ``fields``, ``phase``, and ``profiles/heat_flux`` when recorded.
    """

    def __init__(self, dir):
        self.dir = _path(dir, "read_run")
        if not os.path.isdir(self.dir):
            raise FileNotFoundError(2, "no such run folder", self.dir)
        tree = _lfo.read_h5(self.dir)
        self.attrs = tree.pop("_attrs")
        self.units = tree.pop("_units")
        self.descriptions = tree.pop("_descriptions")
        self.data = tree
        summary = os.path.join(self.dir, "summary.json")
        self.summary = _lfo.read_json(summary) if os.path.exists(summary) else None

    def __getitem__(self, path):
        node = self.data
        for part in str(path).strip("/").split("/"):
            try:
                node = node[part]
            except (KeyError, TypeError):
                raise KeyError(f"{self.dir}: run.h5 has no '{path}'") from None
        return node

    def __contains__(self, path):
        try:
            self[path]
            return True
        except KeyError:
            return False

    def group(self, name):
        """A group's datasets as a dict (its attributes under '_attrs')."""
        return self[name]

    series = property(lambda self: self.data.get("series", {}), doc="the time series (time, z_cm, wall_z, ...)")
    profiles = property(lambda self: self.data.get("profiles", {}), doc="the profiles: lab, floor, centred (z − z_cm)")
    fields = property(lambda self: self.data.get("fields", {}), doc="the 2-D (x, z) fields")
    phase_data = property(lambda self: self.data.get("phase", {}), doc="the phase observer's data (docs/phase.md)")
    t = property(lambda self: self["series/time"], doc="sample times [t_g]")
    z_cm = property(lambda self: self["series/z_cm"], doc="centre-of-mass height z_cm(t) [d]")
    wall_z = property(lambda self: self["series/wall_z"], doc="floor position z_w(t) [d]")
    centred = property(lambda self: self["profiles/centred"], doc="the centred profile ρ(z − z_cm): zeta, number_density, ...")
    lab = property(lambda self: self["profiles/lab"], doc="the lab-frame profile: z, number_density, packing_fraction, temperature, ...")

    @property
    def config(self):
        """The resolved config as {section: {key: value}}."""
        return Config.from_toml(self.attrs["config"]).to_dict()

    @property
    def params(self):
        """The run's config as an :class:`lfo.Config` (e.g. to run it again with changes)."""
        return Config.from_toml(self.attrs["config"])

    @property
    def phase(self):
        """The run's state label (summary.json 'phase', docs/phase.md), or None."""
        return (self.summary or {}).get("phase")

    def __repr__(self):
        a = self.attrs
        return f"<lfo.Run {self.dir}: N={a.get('n')} S={a.get('strength')} A={a.get('amplitude')} samples={len(self.t) if 'series' in self.data else 0}>"


def read_run(dir):
    """Reads a finished run folder (see :class:`Run`). :class:`InputError` names what is missing
    when the folder is not a run; FileNotFoundError when there is no such folder."""
    return Run(dir)


# ---------------------------------------------------------------------------------------------
# Analysis
# ---------------------------------------------------------------------------------------------
def fit_result(dirs, *, gamma=1.67, resample="jackknife", bootstrap_samples=200, bootstrap_seed=1, hydro=True, write_spectra=False):
    """``lfo-model fit --json``, as a dict: {"ensembles": [...], "power_laws": [...]} — the same
    numbers to the bit. ``dirs``: run folders, ensemble folders (their finished members) or sweep
    folders (their finished runs, each with its point and swept keys); runs are grouped into
    ensembles by their ensemble key. Runs left out (unfinished) are named in a UserWarning.
    ``write_spectra``: also write spectrum.csv and spectrum_welch.csv as the tool does."""
    if not isinstance(bootstrap_samples, int) or not isinstance(bootstrap_seed, int):
        raise TypeError("bootstrap_samples and bootstrap_seed: allowed integers")
    return _lfo.fit(_paths(dirs, "fit"), float(gamma), str(resample), bootstrap_samples, bootstrap_seed, bool(hydro), bool(write_spectra))


def fit(dirs, *, as_frame=None, **options):
    """The ensembles of ``dirs`` with every quantity and its error (``omega0_fit``,
    ``omega0_fit_error``, ``omega0_acf``, ..., the models' ω₀ and their ratios to the simulated one,
    the hydrodynamic model's ``omega0_hydro``) — one row per ensemble.

    A pandas DataFrame when pandas is installed (``as_frame=None`` or True; the power laws in
    ``df.attrs["power_laws"]``), else (or with ``as_frame=False``) a list of dicts. Options as
    :func:`fit_result`."""
    r = fit_result(dirs, **options)
    if as_frame is False:
        return r["ensembles"]
    try:
        import pandas as pd
    except ImportError:
        if as_frame:
            raise
        return r["ensembles"]
    df = pd.DataFrame(r["ensembles"])
    df.attrs["power_laws"] = r["power_laws"]
    return df


def spectrum(source, *, dt=None, omega_drive=None, gamma=1.67):
    """The LFO spectrum as numpy arrays: ``omega``, ``psd`` (the raw periodogram), ``dof``,
    ``omega_smoothed``/``psd_smoothed`` (log-binned), ``psd_fit`` (the fitted oscillator
    P_L ω_n⁴/((ω_n² − ω²)² + γ²ω²) on the raw grid; NaN if the fit failed) and ``fit`` (its
    parameters), ``omega_f`` (the drive).

    ``source``: a run folder or an ensemble (folders, or an ensemble folder): their averaged
    spectrum as ``lfo-model fit`` computes it, with ``welch`` and the models' ω₀
    (omega0_fit, omega0_continuum, ...). Or a 1-D array z_cm(t) with ``dt`` [t_g] and
    ``omega_drive`` [rad/t_g]."""
    if isinstance(source, (str, bytes, os.PathLike)) or (isinstance(source, (list, tuple)) and source and isinstance(source[0], (str, os.PathLike))):
        if dt is not None or omega_drive is not None:
            raise ValueError("spectrum: dt and omega_drive are for an array; a run folder has its own")
        return _lfo.spectrum_runs(_paths(source, "spectrum"), float(gamma))
    import numpy as np
    z = np.asarray(source)
    if z.dtype.kind not in "fiu":
        raise TypeError(f"spectrum: z must be numbers, got dtype {z.dtype}")
    if dt is None or omega_drive is None:
        raise ValueError("spectrum: an array needs dt [t_g] and omega_drive [rad/t_g]")
    return _lfo.spectrum_series(z.astype(float, copy=False), float(dt), float(omega_drive))


def predict(*, rho_g=None, m_s=None, h_g=None, h_cushion=None, gamma=1.67, g=1.0, hydro=False, run=None, **control):
    """The models' ω₀ [rad/t_g].

    The paper's: ``predict(rho_g=..., m_s=..., h_g=...)`` → omega0_continuum = sqrt(g ρ_g/m_s),
    omega0_thermodynamic = sqrt(γ g/h_g) (and omega0_cushion with ``h_cushion``).

    The hydrodynamic model [PROPOSAL, docs/model.md] from the control parameters alone:
    ``predict(hydro=True, amplitude=1, strength=400, filling=12, restitution=0.95, ...)`` (also
    beta0, friction, lx, ly, periodic, drive, e_eff, cells) — ``lfo-model predict --hydro --json``:
    omega0_hydro, Q_hydro, z_cm_hydro, phi_max_hydro, ... ``run=DIR`` takes them from a run's config."""
    if hydro:
        if rho_g is not None or m_s is not None or h_g is not None or h_cushion is not None:
            raise ValueError("predict(hydro=True) takes control parameters (amplitude, strength, ...), not rho_g, m_s, h_g")
        if run is not None:
            if control:
                raise ValueError("predict(hydro=True, run=DIR) takes the control parameters from the run's config: drop " + ", ".join(control))
            control = _lfo.hydro_params_of_run(_path(run, "run"))
        allowed = {"amplitude", "strength", "filling", "restitution", "beta0", "friction", "lx", "ly", "periodic", "drive", "e_eff", "cells"}
        unknown = set(control) - allowed
        if unknown:
            raise TypeError(f"predict: unknown control parameter(s) {sorted(unknown)}; allowed {sorted(allowed)}")
        if "amplitude" not in control or "strength" not in control:
            raise ValueError("predict(hydro=True) needs amplitude and strength (or run=DIR)")
        return _lfo.predict_hydro(dict(control))
    if control:
        raise TypeError(f"predict: {sorted(control)} are control parameters of the hydrodynamic model: pass hydro=True")
    if run is not None:
        e = fit_result(run, gamma=gamma, hydro=False)["ensembles"]
        if len(e) != 1:
            raise InputError(f"run {run}: its runs are not one ensemble")
        return {k: e[0].get(k) for k in ("rho_g", "m_s", "h_g", "m_g", "h_cushion", "omega0_continuum", "omega0_thermodynamic",
                                          "omega0_cushion", "omega0_fit", "omega0_fit_error")}
    if rho_g is None or m_s is None or h_g is None:
        raise ValueError("predict: give rho_g, m_s and h_g (or run=DIR, or hydro=True with the control parameters)")
    out = {"rho_g": rho_g, "m_s": m_s, "h_g": h_g, "gamma": gamma,
           "omega0_continuum": _lfo.omega0_continuum(rho_g, m_s, g), "omega0_thermodynamic": _lfo.omega0_thermodynamic(h_g, gamma, g)}
    if h_cushion is not None:
        out["omega0_cushion"] = _lfo.omega0_cushion(h_cushion, gamma, g)
    return out


def phase(dirs, *, as_frame=False, **thresholds):
    """Each run's state (bouncing bed, bursts, undulations, Leidenfrost, convection, gas) with its
    indicators — ``lfo-model phase --json``: one dict per run (phase, phase_rule,
    phase_indicators, dir, S, A, gamma, lx, ly, seed; a sweep's point and keys). Classifier
    thresholds by name (docs/phase.md), e.g. ``phase(dirs, gas_phi_max=0.12)``."""
    rows = _lfo.phase(_paths(dirs, "phase"), {k: float(v) for k, v in thresholds.items()})
    if as_frame:
        import pandas as pd
        return pd.DataFrame(rows)
    return rows


# ---------------------------------------------------------------------------------------------
# Interactive simulation
# ---------------------------------------------------------------------------------------------
class Simulation:
    """The engine, for interactive work: build it from a config, advance it, look at it.

        sim = lfo.Simulation(cfg)
        sim.run_periods(10)
        z = sim.positions[:, 2]           # (N, 3) read-only arrays at sim.time

    No recorder: nothing is written and no series is kept (use :func:`lfo.run` for a run folder).
    ``positions``, ``velocities`` and ``spins`` are read-only (N, 3) arrays of the particles at
    ``time`` in their initial order (the engine advances particles lazily, so each access
    computes them; keep the array rather than asking again). Never a per-event callback into
    Python: advance in steps and look between them. Ctrl-C stops ``advance_to`` at a consistent
    time before its target (KeyboardInterrupt)."""

    def __init__(self, config=None):
        self.config = _config(config).copy()
        self._sim = _lfo.Simulation(self.config._p)

    def advance_to(self, t):
        """Advances to time ``t`` [t_g] (GIL released)."""
        self._sim.advance_to(float(t))
        return self

    def run_periods(self, n):
        """Advances ``n`` drive periods."""
        self._sim.run_periods(float(n))
        return self

    time = property(lambda self: self._sim.time, doc="simulated time [t_g]")
    n = property(lambda self: self._sim.n, doc="number of particles")
    positions = property(lambda self: self._sim.positions, doc="(N, 3) positions [d] at time, read-only")
    velocities = property(lambda self: self._sim.velocities, doc="(N, 3) velocities [d/t_g] at time, read-only")
    spins = property(lambda self: self._sim.spins, doc="(N, 3) angular velocities [1/t_g] at time, read-only")
    wall = property(lambda self: self._sim.wall, doc="the floor: z, v, a")
    statistics = property(lambda self: self._sim.statistics, doc="event and collision counts, energy budget")
    total_energy = property(lambda self: self._sim.total_energy, doc="kinetic + potential energy [m d²/t_g²]")

    @property
    def z_cm(self):
        """Centre-of-mass height [d] at time."""
        return float(self.positions[:, 2].mean())

    def __repr__(self):
        return f"<lfo.Simulation N={self.n} t={self.time:.6g} t_g>"
