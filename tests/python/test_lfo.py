"""`import lfo` against the C++ tools on the same data, to the bit; its errors; Ctrl-C and resume.

Run by ctest (python.lfo) with PYTHONPATH at the build's package and LFO_SIM / LFO_MODEL naming
the tools. Every comparison with a tool is exact (==): the module and the tools call the same
library code, and JSON carries doubles exactly (shortest round-trip form on both sides).
"""
import json
import os
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import lfo

SIM = os.environ.get("LFO_SIM", "lfo-sim")
MODEL = os.environ.get("LFO_MODEL", "lfo-model")
SRC = os.environ.get("LFO_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
# A short column: 40 periods after 10 (the default suite's budget; about 0.1 s per run).
SHORT = ["run.periods=40", "run.transient_periods=10"]


def tool(*args, check=True):
    r = subprocess.run([*args], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"{args}: exit {r.returncode}: {r.stderr}")
    return r


def short_config(**kw):
    cfg = lfo.Config(sets=SHORT)
    cfg.update(kw)
    return cfg


def slurp(path):
    with open(path, "rb") as f:
        return f.read()


@pytest.fixture(scope="module")
def ensemble(tmp_path_factory):
    """A three-seed ensemble made by lfo-sim (the tool), for the analysis bindings."""
    d = tmp_path_factory.mktemp("ens") / "e"
    tool(SIM, "run", "--out", str(d), "--seeds", "1-3", "--jobs", "2", "--quiet", *sum((["--set", s] for s in SHORT), []))
    return d


# --- configs ------------------------------------------------------------------------------------
def test_config_matches_lfo_sim_check():
    cfg = lfo.Config(sets=["drive.strength=64", "box.lx=6"])
    j = json.loads(tool(SIM, "check", "--set", "drive.strength=64", "--set", "box.lx=6", "--json").stdout)
    assert cfg.to_dict() == j["config"]
    assert cfg.check() == j["derived"]
    # Setting by key is the same as --set: the same resolved config, byte for byte.
    by_key = lfo.Config()
    by_key["drive.strength"] = 64
    by_key["box.lx"] = 6
    assert by_key.to_toml() == cfg.to_toml()
    assert by_key.ensemble_key == cfg.ensemble_key


def test_keys_are_the_schema():
    assert lfo.keys() == json.loads(tool(SIM, "keys", "--json").stdout)
    assert "drive.strength" in lfo.Config()


def test_config_errors_carry_the_tools_message():
    cfg = lfo.Config()
    with pytest.raises(lfo.ConfigError, match=r"drive\.strength = -1 is out of range: allowed > 0") as e:
        cfg["drive.strength"] = -1
    assert isinstance(e.value, ValueError) and isinstance(e.value, lfo.Error)
    cli = tool(SIM, "check", "--set", "drive.strength=-1", check=False)
    assert cli.returncode == 2 and "drive.strength = -1 is out of range: allowed > 0" in cli.stderr
    with pytest.raises(lfo.ConfigError, match="unknown key 'drive.strenght'.*did you mean 'drive.strength'"):
        cfg["drive.strenght"] = 1
    with pytest.raises(lfo.ConfigError, match="drive.strength"):
        cfg["drive.strength"] = float("nan")
    with pytest.raises(TypeError, match="allowed a number"):
        cfg["drive.strength"] = {"a": 1}
    with pytest.raises(FileNotFoundError):
        lfo.Config("/nonexistent/config.toml")
    assert cfg["drive.strength"] == 400.0  # a refused value leaves the config as it was


def test_exclusive_group_gives_way():
    cfg = lfo.Config()
    cfg["drive.gamma"] = 10.0
    assert cfg["drive.gamma"] == 10.0
    with pytest.raises(lfo.ConfigError):
        cfg["drive.strength"]  # resolved through drive.gamma now


# --- runs ---------------------------------------------------------------------------------------
def test_run_is_the_tools_run_bit_for_bit(tmp_path):
    py, cli = tmp_path / "py", tmp_path / "cli"
    summaries = lfo.run(short_config(**{"init.seed": 7}), py, progress=None)
    tool(SIM, "run", "--out", str(cli), "--seed", "7", "--quiet", *sum((["--set", s] for s in SHORT), []))
    assert len(summaries) == 1 and summaries[0]["events"] > 0
    for f in ("config.toml", "final_state.bin", "profile_lab.csv", "profile_centred.csv", "profile_floor.csv"):
        assert slurp(py / f) == slurp(cli / f), f
    a, b = lfo.read_run(py), lfo.read_run(cli)
    for g in ("series", "profiles"):
        for k, v in a[g].items():
            if isinstance(v, np.ndarray):
                np.testing.assert_array_equal(v, b[g][k])
    assert lfo.status(py) == "finished"


def test_an_ensemble_and_its_refusals(tmp_path):
    calls = []
    out = lfo.run(short_config(), tmp_path / "e", seeds="1-2", jobs=2, progress=calls.append)
    assert [os.path.basename(s["dir"]) for s in out] == ["seed-0001", "seed-0002"]
    assert os.path.isdir(tmp_path / "e" / "seed-0002")
    assert all(0 <= c["fraction"] <= 1 and c["runs"] == 2 for c in calls)
    with pytest.raises(lfo.InputError, match="holds a run .use --force"):
        lfo.run(short_config(), tmp_path / "e", seeds=[1])
    with pytest.raises(ValueError, match="seed is given twice"):
        lfo.run(short_config(), tmp_path / "f", seeds=[3, 3])
    with pytest.raises(ValueError, match="jobs: allowed an integer"):
        lfo.run(short_config(), tmp_path / "g", jobs=0)
    with pytest.raises(lfo.InputError, match="all 2 members have finished"):
        lfo.resume(tmp_path / "e")


def test_read_run_is_run_h5(ensemble):
    h5py = pytest.importorskip("h5py")
    r = lfo.read_run(ensemble / "seed-0001")
    with h5py.File(ensemble / "seed-0001" / "run.h5") as f:
        def check(name, obj):
            if isinstance(obj, h5py.Dataset):
                np.testing.assert_array_equal(r[name], obj[()], err_msg=name)
                assert r[name].dtype == obj.dtype or r[name].dtype.kind == obj.dtype.kind, name
        f.visititems(check)
        assert r.attrs["config"] == f.attrs["config"]
        assert r.attrs["seed"] == f.attrs["seed"]
        assert r.units["series/z_cm"] == f["series/z_cm"].attrs["units"]
    assert r.z_cm is r["series/z_cm"]  # a property is the array itself, not a copy
    assert r.summary == json.load(open(ensemble / "seed-0001" / "summary.json"))
    assert r.params.to_toml() == open(ensemble / "seed-0001" / "config.toml").read()


def test_read_run_refuses_what_is_not_a_run(tmp_path):
    with pytest.raises(FileNotFoundError):
        lfo.read_run(tmp_path / "nothing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(lfo.InputError, match="run.h5"):
        lfo.read_run(tmp_path / "empty")
    with pytest.raises(TypeError, match="allowed a path"):
        lfo.read_run(3)


# --- analysis -----------------------------------------------------------------------------------
def test_fit_is_lfo_model_fit_json(ensemble):
    cli = json.loads(tool(MODEL, "fit", str(ensemble), "--json", "--no-spectrum").stdout)
    assert lfo.fit_result(ensemble) == cli
    assert set(cli) == {"ensembles", "power_laws"}
    rows = lfo.fit(ensemble, as_frame=False)
    assert rows == cli["ensembles"] and rows[0]["runs"] == 3


def test_fit_as_a_dataframe(ensemble):
    pd = pytest.importorskip("pandas")
    df = lfo.fit(ensemble)
    assert isinstance(df, pd.DataFrame) and len(df) == 1
    assert df["omega0_continuum"][0] == lfo.fit_result(ensemble)["ensembles"][0]["omega0_continuum"]
    assert "power_laws" in df.attrs


def test_spectrum_of_runs_and_of_an_array(ensemble):
    s = lfo.spectrum(ensemble)
    e = lfo.fit_result(ensemble, hydro=False)["ensembles"][0]
    for k in ("omega0_fft", "omega0_continuum", "omega0_thermodynamic"):
        assert s[k] == e[k], k
    assert s["omega"].shape == s["psd"].shape == s["psd_fit"].shape and s["runs"] == 3
    # The periodogram of one run's z_cm(t) from the array path equals the run path's for that run.
    r = lfo.read_run(ensemble / "seed-0001")
    one = lfo.spectrum(ensemble / "seed-0001")
    arr = lfo.spectrum(r.z_cm, dt=r.attrs["sample_interval"], omega_drive=r.attrs["omega"])
    np.testing.assert_array_equal(arr["omega"], one["omega"])
    np.testing.assert_array_equal(arr["psd"], one["psd"])


def test_spectrum_refuses_bad_arrays():
    with pytest.raises(TypeError, match="must be numbers"):
        lfo.spectrum(np.array(["a"] * 100), dt=0.1, omega_drive=1.0)
    with pytest.raises(ValueError, match="at least 16 samples"):
        lfo.spectrum(np.array([]), dt=0.1, omega_drive=1.0)
    with pytest.raises(ValueError, match="NaN"):
        lfo.spectrum(np.r_[np.zeros(99), np.nan], dt=0.1, omega_drive=1.0)
    with pytest.raises(ValueError, match="one-dimensional"):
        lfo.spectrum(np.zeros((10, 10)), dt=0.1, omega_drive=1.0)
    with pytest.raises(ValueError, match="dt"):
        lfo.spectrum(np.zeros(100), dt=float("nan"), omega_drive=1.0)
    with pytest.raises(ValueError, match="needs dt"):
        lfo.spectrum(np.zeros(100))


def test_predict_is_lfo_model_predict(ensemble):
    cli = json.loads(tool(MODEL, "predict", "--hydro", "--amplitude", "1", "--strength", "400", "--json").stdout)
    assert lfo.predict(hydro=True, amplitude=1, strength=400) == cli
    run = json.loads(tool(MODEL, "predict", "--hydro", "--run", str(ensemble / "seed-0001"), "--json").stdout)
    assert lfo.predict(hydro=True, run=ensemble / "seed-0001") == run
    p = json.loads(tool(MODEL, "predict", "--rho-g", "0.2", "--m-s", "30", "--h-g", "4", "--json").stdout)
    q = lfo.predict(rho_g=0.2, m_s=30, h_g=4)
    assert q["omega0_continuum"] == p["omega0_continuum"] and q["omega0_thermodynamic"] == p["omega0_thermodynamic"]
    with pytest.raises(TypeError, match="unknown control parameter"):
        lfo.predict(hydro=True, amplitude=1, strength=400, amplitud=2)
    with pytest.raises(lfo.InputError):
        lfo.predict(hydro=True, amplitude=-1, strength=400)


def test_phase_is_lfo_model_phase(ensemble):
    cli = json.loads(tool(MODEL, "phase", str(ensemble), "--json").stdout)
    assert lfo.phase(ensemble) == cli
    with pytest.raises(lfo.InputError, match="unknown"):
        lfo.phase(ensemble, not_a_threshold=1)


# --- sweeps -------------------------------------------------------------------------------------
def test_sweep_plans_as_lfo_sim_sweep(tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text(textwrap.dedent("""
        seeds = [1, 2]
        [set]
        run.periods = 30
        run.transient_periods = 5
        [grid]
        drive.strength = [30.0, 40.0, 50.0]
    """))
    sw = lfo.Sweep(spec)
    cli_out, py_out = tmp_path / "cli", tmp_path / "py"
    tool(SIM, "sweep", str(spec), "--out", str(cli_out), "--shard", "1/4", "--jobs", "2", "--quiet")
    plan = sw.plan(py_out, shard="1/4")
    assert plan.jobs == [r["dir"] for r in sw.runs(py_out, shard="1/4")]
    done = plan.run(jobs=2, progress=None)
    finished = lambda root: sorted(os.path.relpath(os.path.dirname(p), root) for p in
                                   subprocess.run(["find", str(root), "-name", "summary.json"], capture_output=True, text=True).stdout.split())
    assert finished(py_out) == finished(cli_out) and len(done) == len(finished(py_out))
    for d in finished(py_out):
        assert slurp(py_out / d / "final_state.bin") == slurp(cli_out / d / "final_state.bin"), d
    st = sw.status(py_out)
    assert st == json.loads(tool(SIM, "sweep", "--status", str(py_out), "--json").stdout)
    assert st["runs_total"] == 6 and st["counts"]["finished"] == len(done) and st["counts"]["pending"] == 6 - len(done)
    m = json.load(open(py_out / "sweep.json"))
    assert m["runs_finished"] == len(done) and m["spec_hash"] == sw.hash
    # The tool continues what Python began: the other shards, nothing redone.
    r = tool(SIM, "sweep", str(spec), "--out", str(py_out), "--jobs", "2")
    assert f"{len(done)} finished before" in r.stderr
    # A dynamic claimer from Python shares the sweep with the tool: the rest, nothing twice.
    dyn = sw.run(py_out, shard="dynamic", jobs=2, progress=None)
    assert dyn["status"] == 0 and dyn["ran"] == 0 and dyn["skipped_finished"] == 6, dyn
    with pytest.raises(lfo.SweepSpecError, match="unknown entry 'grdi'"):
        bad = tmp_path / "bad.toml"
        bad.write_text("seeds = [1]\n[grdi]\nx = [1]\n")
        lfo.Sweep(bad)


# --- Ctrl-C and resume --------------------------------------------------------------------------
def test_ctrl_c_checkpoints_and_resume_finishes_bit_for_bit(tmp_path):
    # 1500 periods: a few seconds, long enough to be interrupted after 1 s.
    sets = ["run.periods=1500", "run.transient_periods=10", "init.seed=3"]
    script = textwrap.dedent(f"""
        import lfo, sys
        print("started", flush=True)
        try:
            lfo.run(lfo.Config(sets={sets!r}), {str(tmp_path / 'cut')!r}, progress=None)
            print("finished")
        except KeyboardInterrupt:
            print("interrupted", lfo.status({str(tmp_path / 'cut')!r}))
    """)
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True, env=os.environ)
    assert p.stdout.readline().strip() == "started"
    import time
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=60)
    if out.strip() == "finished":
        pytest.skip("the run finished within 1 s (a fast machine): nothing to interrupt")
    assert out.strip() == "interrupted interrupted", out
    assert os.path.exists(tmp_path / "cut" / "checkpoint.bin")
    lfo.resume(tmp_path / "cut", progress=None)
    lfo.run(lfo.Config(sets=sets), tmp_path / "whole", progress=None)
    assert slurp(tmp_path / "cut" / "final_state.bin") == slurp(tmp_path / "whole" / "final_state.bin")
    assert slurp(tmp_path / "cut" / "profile_centred.csv") == slurp(tmp_path / "whole" / "profile_centred.csv")


# --- interactive --------------------------------------------------------------------------------
def test_simulation_views_and_steps():
    cfg = short_config()
    sim = lfo.Simulation(cfg)
    x0 = sim.positions
    assert x0.shape == (sim.n, 3) and not x0.flags.writeable
    with pytest.raises(ValueError):
        x0[0, 0] = 1.0
    sim.run_periods(3)
    assert abs(sim.time - 3 * cfg.check()["period"]) < 1e-12
    assert sim.statistics["events"] > 0
    # Particles stay in the box (0.5 d from the side walls, above the floor).
    x = sim.positions
    lx = cfg["box.lx"]
    assert (x[:, 0] >= 0.5 - 1e-9).all() and (x[:, 0] <= lx - 0.5 + 1e-9).all()
    assert (x[:, 2] >= sim.wall["z"] + 0.5 - 1e-9).all()
    with pytest.raises(ValueError, match="before the simulation's time"):
        sim.advance_to(0.0)


def test_help_is_useful():
    assert "lfo.run" in lfo.__doc__ or "lfo.run(" in lfo.__doc__
    for name in lfo.__all__:
        obj = getattr(lfo, name)
        if callable(obj) and not isinstance(obj, type(lfo.Error)) or isinstance(obj, type) and not issubclass(obj, BaseException):
            assert obj.__doc__ and len(obj.__doc__) > 40, name


# --- the docs -----------------------------------------------------------------------------------
def python_blocks(doc):
    text = open(os.path.join(SRC, "docs", doc)).read()
    blocks, inside = [], None
    for line in text.splitlines():
        if inside is None and line.strip() == "```python":
            inside = []
        elif inside is not None and line.strip() == "```":
            blocks.append("\n".join(inside))
            inside = None
        elif inside is not None:
            inside.append(line)
    assert blocks, f"docs/{doc} has no python block"
    return blocks


def docs_folder(tmp_path):
    """A folder laid out as the repository's top after a build: build/, data/ and docs/ linked."""
    build = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(lfo.__file__))))  # BUILD/python/lfo/__init__.py → BUILD
    os.symlink(build, tmp_path / "build")
    for d in ("data", "docs"):
        os.symlink(os.path.join(os.path.realpath(SRC), d), tmp_path / d)
    return tmp_path


def run_python(code, cwd):
    r = subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True, text=True, env={**os.environ, "MPLBACKEND": "Agg"})
    assert r.returncode == 0, f"the docs' snippet failed:\n{code}\n--- stderr:\n{r.stderr}"
    return r.stdout


def test_python_md_snippets_work_as_written(tmp_path):
    cwd = docs_folder(tmp_path)
    for code in python_blocks("python.md"):
        run_python(code, cwd)
    assert lfo.status(cwd / "runs" / "first" / "seed-0003") == "finished"


def test_file_formats_snippet_works_as_written(tmp_path):
    cwd = docs_folder(tmp_path)
    (code,) = python_blocks("file-formats.md")
    first = code.splitlines()[0]
    assert first.startswith("# the run: build/tools/lfo-sim run"), first
    cmd = first[len("# the run: "):].split()
    subprocess.run(cmd, cwd=cwd, check=True)
    out = run_python(code, cwd)
    assert "omega0_fit" in out and "samples; mean z_cm" in out


def test_the_example_plots_headless(tmp_path):
    r = subprocess.run([sys.executable, os.path.join(SRC, "docs", "examples", "first_column.py"), "--out", str(tmp_path / "ex"),
                        "--periods", "100", "--seeds", "1-2", "--jobs", "2"], capture_output=True, text=True,
                       env={**os.environ, "MPLBACKEND": "Agg"})
    assert r.returncode == 0, r.stderr
    assert "omega0 (fit of the spectrum)" in r.stdout and "hydro" in r.stdout
    png = tmp_path / "ex" / "first_column.png"
    assert png.exists() and slurp(png)[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20000
