"""Sweeps: engines agree bit for bit, values equal the direct calls, resume, bad specs."""

from __future__ import annotations

import json

import numpy as np
import pytest

# the tests whose engines start worker processes or Dask clusters are marked serial (they
# run in the main pytest process); the serial engine's run in the xdist workers

xr = pytest.importorskip("xarray")

from magclamp import ClampParameters, simulate, steady_state  # noqa: E402
from magclamp.cli import main  # noqa: E402
from magclamp.errors import InputError  # noqa: E402
from magclamp.motions import sine  # noqa: E402
from magclamp.sweep import load, parse_spec, run  # noqa: E402

SPEC = """
[clamp]
mass = "0.67kg"
stiffness = "14967N/m"
damping = 0.909
friction_force = "11.3N"
[motion]
kind = "sine"
amplitude = "2mm"
frequency = "5Hz"
duration = "0.5s"
fs = "10kHz"
[sweep]
frequency = ["2Hz", "5Hz", "20Hz"]
friction_force = { start = "2N", stop = "12N", num = 4 }
[output]
metrics = ["max_error", "stick_fraction", "amplitude_ratio"]
[run]
batch = 3
"""


def same(a, b):
    return all(np.array_equal(a[v].values, b[v].values, equal_nan=True) for v in a.data_vars)


@pytest.fixture(scope="module")
def serial():
    return run(parse_spec(SPEC), engine="serial", progress=False)


def test_dimensions_coordinates_and_attributes(serial):
    assert serial["max_error"].dims == ("frequency", "friction_force")
    np.testing.assert_array_equal(serial["frequency"], [2.0, 5.0, 20.0])  # Hz, as named
    np.testing.assert_allclose(
        serial["friction_force"], [2.0, 5.333333333333333, 8.666666666666666, 12.0]
    )
    assert (
        serial["friction_force"].attrs["units"] == "N"
        and serial["max_error"].attrs["units"] == "m"
    )
    assert 'kind = "sine"' in serial.attrs["spec"] and serial.attrs["magclamp_version"]
    assert bool(serial["done"].all())


@pytest.mark.serial  # starts worker processes or a Dask cluster
@pytest.mark.parametrize("engine", ["processes", "dask"])
def test_every_engine_gives_the_same_dataset(engine, serial):
    ds = run(parse_spec(SPEC), engine=engine, workers=2, progress=False)
    assert same(ds, serial) and ds.attrs == serial.attrs


@pytest.mark.serial  # starts worker processes or a Dask cluster
def test_dask_tasks_of_several_batches_give_the_same_dataset(serial):
    # one case a batch: 12 batches, three a task for 1 worker (sweep.run._groups), each
    # written back to its own region
    from magclamp.sweep.run import _groups, batches

    spec = parse_spec(SPEC.replace("batch = 3", "batch = 1"))
    sizes = [len(g) for g in _groups(batches(spec), 1)]
    assert sum(sizes) == spec.n_cases and max(sizes) == 3
    ds = run(spec, engine="dask", workers=1, progress=False)
    assert same(ds, serial)


def test_a_sweep_value_is_the_direct_simulate_call(serial):
    c = ClampParameters(0.67, 14967.0, 0.909, 12.0)
    m = sine(2e-3, 20.0, 0.5, 1e4)
    r = simulate(c, m.t, m.r1, model="coulomb")
    v = serial.sel(frequency=20.0, friction_force=12.0)
    assert float(v["max_error"]) == r.max_error  # bitwise: the same kernel
    assert float(v["stick_fraction"]) == r.stick_fraction


def test_a_spec_of_the_old_metric_name_still_runs_and_says_so(serial):
    # one release of grace for sweep specs written before the glossary: max_lag is
    # max_error's number (round trip against the new name's sweep), under its old name
    old = SPEC.replace('"max_error"', '"max_lag"')
    with pytest.warns(FutureWarning, match="'max_lag' is now 'max_error'"):
        spec = parse_spec(old)
    ds = run(spec, engine="serial", progress=False)
    assert np.array_equal(ds["max_lag"].values, serial["max_error"].values)
    assert ds["max_lag"].attrs["units"] == "m"


def test_steady_kind_is_the_direct_steady_state_call():
    text = SPEC.replace('kind = "sine"', 'kind = "steady"')
    spec = parse_spec(text.replace('"stick_fraction", ', ""))
    ds = run(spec, engine="serial", progress=False)
    st = steady_state(ClampParameters(0.67, 14967.0, 0.909, 2.0), 2e-3, 5.0).as_dict()
    v = ds.sel(frequency=5.0, friction_force=2.0)
    assert float(v["max_error"]) == st["max_error"]
    assert float(v["amplitude_ratio"]) == st["amplitude_simulated"] / 2e-3


@pytest.mark.serial  # starts worker processes or a Dask cluster
def test_a_killed_sweep_resumed_gives_the_same_dataset(tmp_path, serial):
    out = tmp_path / "r.zarr"

    def kill(n):
        if n == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run(parse_spec(SPEC), engine="serial", out=out, progress=False, on_batch=kill)
    part = xr.open_zarr(out)
    assert 0 < int(part["done"].sum()) < 12
    part.close()
    ds = run(parse_spec(SPEC), engine="processes", workers=2, out=out, resume=True, progress=False)
    on_disk = load(out).dataset
    assert same(ds, serial) and same(on_disk, serial)
    with pytest.raises(InputError, match="exists"):
        run(parse_spec(SPEC), engine="serial", out=out, progress=False)
    with pytest.raises(InputError, match="another spec"):
        run(parse_spec(SPEC.replace('"20Hz"', '"21Hz"')), engine="serial", out=out, resume=True)


def test_a_store_with_a_lost_chunk_resumes_to_the_full_result(tmp_path, serial):
    # issue 21: a chunk file of results deleted (or never written when interrupted) read
    # back as NaN under done = True, and resume said "12/12 done"; resume checks the data
    out = tmp_path / "r.zarr"
    run(parse_spec(SPEC), engine="serial", out=out, progress=False)
    chunks = sorted(p for p in (out / "max_error").iterdir() if not p.name.startswith("."))
    assert len(chunks) > 1
    chunks[0].unlink()
    hole = xr.open_zarr(out).load()
    assert np.isnan(hole["max_error"].values).any() and bool(hole["done"].all())
    ds = run(parse_spec(SPEC), engine="serial", out=out, resume=True, progress=False)
    assert same(ds, serial) and same(load(out).dataset, serial)


def test_the_sweep_commands_never_overwrite_their_inputs(tmp_path, capsys, serial):
    spec = tmp_path / "s.toml"
    spec.write_text(SPEC)
    result = tmp_path / "r.nc"
    run(parse_spec(SPEC), engine="serial", out=result, progress=False)
    before = (spec.read_bytes(), result.read_bytes())
    for argv in (
        ["sweep", str(spec), "--out", str(spec), "--engine", "serial"],
        ["sweep", "plot", str(result), "--x", "frequency", "--metric", "max_error", "--out",
         str(result)],
        ["sweep", str(spec), "--out", str(tmp_path), "--engine", "serial"],  # a folder
    ):  # fmt: skip
        assert main(argv) == 2
        assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert (spec.read_bytes(), result.read_bytes()) == before


def test_a_bad_later_case_is_refused_before_any_store_is_begun(tmp_path):
    # only case 0 was checked: the store was begun and left behind
    bad = SPEC.replace('friction_force = { start = "2N", stop = "12N", num = 4 }',
                       'friction_force = ["2N", "-1N"]')  # fmt: skip
    out = tmp_path / "r.zarr"
    with pytest.raises(InputError, match=r"case 1 .*friction_force"):
        run(parse_spec(bad), engine="serial", out=out, progress=False)
    assert not out.exists()


def test_netcdf_result(tmp_path, serial):
    out = tmp_path / "r.nc"
    run(parse_spec(SPEC), engine="serial", out=out, progress=False)
    assert same(xr.open_dataset(out).load(), serial)


def test_monte_carlo_and_space_filling_designs_are_reproducible():
    text = (
        SPEC.split("[sweep]")[0]
        + """
[random]
n = 64
seed = 7
method = "{m}"
friction_force = {{ dist = "normal", mean = "11.3N", std = "1N" }}
damping = {{ dist = "uniform", low = 0.5, high = 1.5 }}
stiffness = {{ dist = "lognormal", median = "14967N/m", sigma = 0.05 }}
"""
    )
    for m in ("mc", "sobol", "lhs"):
        a, b = parse_spec(text.format(m=m)), parse_spec(text.format(m=m))
        assert a.dims == ("sample",) and a.shape == (64,)
        np.testing.assert_array_equal(a.samples["friction_force"], b.samples["friction_force"])
        f = a.samples["friction_force"]
        assert abs(f.mean() - 11.3) < 3 * 1.0 / 8  # 3 standard errors of 64 samples
        d = a.samples["damping"]
        assert d.min() >= 0.5 and d.max() <= 1.5
    ds = run(parse_spec(text.format(m="sobol")), engine="serial", progress=False)
    assert ds["max_error"].dims == ("sample",) and "friction_force" in ds.coords


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (("damping = 0.909", "dampng = 0.909"), r"\[clamp\] dampng: unknown key"),
        (('stiffness = "14967N/m"', 'stiffness = "14967N"'), r"\[clamp\] stiffness"),
        (("num = 4", "num = 0"), r"\[sweep\] friction_force: num"),
        # issue 21, point 10: refused before the axis is built (1e10 floats are 80 GB)
        (("num = 4", "num = 10000000000"), r"friction_force: num 1e\+10 exceeds"),
        (
            ('frequency = ["2Hz", "5Hz", "20Hz"]', "frequency = []"),
            r"\[sweep\] frequency: an empty",
        ),
        (("batch = 3", "batch = -1"), r"\[run\] batch"),
        (("[output]", "[outputs]"), r"unknown section \[outputs\]"),
        (('"amplitude_ratio"]', '"max_rotation"]'), "not reported by kind"),
        (('kind = "sine"', 'kind = "spiral"'), r"\[motion\] kind"),
    ],
)
def test_bad_specs_fail_naming_the_key(edit, match):
    with pytest.raises(InputError, match=match):
        parse_spec(SPEC.replace(*edit))


@pytest.mark.parametrize(
    ("n", "match"),
    [
        ("-3", r"\[random\] n: the number"),
        ("1e9", r"\[random\] n: the number"),  # TOML's float, not a count
        # issue 21, point 10: 1e9 samples were drawn (7.8 GB) before the count was checked
        ("1000000000", r"\[random\] n: 1e\+09 samples exceed"),
    ],
)
def test_bad_sample_counts_fail_naming_the_key(n, match):
    bad = (
        SPEC.split("[sweep]")[0]
        + f'[random]\nn = {n}\nfriction_force = {{ dist = "uniform", low = 1, high = 2 }}\n'
    )
    with pytest.raises(InputError, match=match):
        parse_spec(bad)


def test_cli_sweep_and_plot(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text(SPEC)
    out = tmp_path / "r.zarr"
    assert main(["sweep", str(spec), "--out", str(out), "--engine", "serial", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["cases"] == 12 and d["dims"] == {"frequency": 3, "friction_force": 4}
    fig = tmp_path / "m.png"
    plot = ["sweep", "plot", str(out), "--metric", "max_error", "--out", str(fig)]
    assert main([*plot, "--x", "frequency", "--y", "friction_force"]) == 0
    assert fig.read_bytes()[:4] == b"\x89PNG"
    capsys.readouterr()
    assert main([*plot, "--x", "frequency"]) == 0  # curves, one per friction force
    assert main([*plot, "--x", "panel"]) == 2
    assert "not a dimension" in capsys.readouterr().err


def test_cli_bad_spec_exits_2_before_any_work(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text(SPEC.replace("num = 4", "num = -2"))
    out = tmp_path / "r.zarr"
    assert main(["sweep", str(spec), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "friction_force" in err and not out.exists()


def test_envelope_is_the_largest_value_within_the_limit_from_below():
    from magclamp.sweep import envelope

    amp = np.array([1.0, 2.0, 3.0, 4.0])
    lag = np.array([[0.1, 0.2, 0.9, 0.3], [0.6, 0.7, 0.8, 0.9]])  # row 0: 4.0 is a lucky case
    ds = xr.Dataset(
        {"max_error": (("panel", "amplitude"), lag)},
        coords={
            "panel": [1.0, 2.0],
            "amplitude": xr.Variable(("amplitude",), amp, {"units": "m"}),
        },
    )
    env = envelope(ds, over="amplitude", metric="max_error", limit=0.5)
    assert env.sel(panel=1.0) == 2.0 and np.isnan(env.sel(panel=2.0))
    assert env.attrs["units"] == "m"


def test_cli_sweep_summary_prints_units(tmp_path, capsys):
    # issue 20, point 12: "max_error: 0.000298621 .. 0.00912082" named no unit
    spec = tmp_path / "s.toml"
    spec.write_text(SPEC)
    assert main(["sweep", str(spec), "--out", str(tmp_path / "r.nc"), "--engine", "serial"]) == 0
    out = capsys.readouterr().out
    line = next(ln for ln in out.splitlines() if ln.strip().startswith("max_error:"))
    assert line.endswith(" mm")
    lo = float(line.split(":")[1].split("..")[0])
    d = json.loads(_json_run(tmp_path, spec, capsys))
    assert lo == pytest.approx(d["metrics"]["max_error"]["min"] * 1e3, rel=1e-5)
    assert d["metrics"]["max_error"]["units"] == "m"


def _json_run(tmp_path, spec, capsys):
    out = tmp_path / "j.nc"
    assert main(["sweep", str(spec), "--out", str(out), "--engine", "serial", "--json"]) == 0
    return capsys.readouterr().out


def test_a_stored_sweep_loads_as_the_result_it_was(tmp_path, serial):
    # round trip: run -> zarr -> load gives the same dataset and the same summary
    from magclamp.sweep import SweepResult, load

    out = tmp_path / "r.zarr"
    res = run(parse_spec(SPEC), engine="serial", out=out, progress=False)
    back = load(out, metrics=["max_error"])
    assert isinstance(back, SweepResult) and same(back.dataset, res.dataset)
    assert back.as_dict() == res.as_dict() == serial.as_dict()
    d = serial.as_dict()
    assert d["cases"] == d["done"] == 12 and d["dims"] == {"frequency": 3, "friction_force": 4}
    assert d["metrics"]["max_error"]["max"] == float(serial.dataset["max_error"].max())
    df = serial.to_dataframe()
    assert len(df) == 12 and {"frequency", "friction_force", "max_error"} <= set(df.columns)
    with pytest.raises(InputError, match="holds no 'rms_error'"):
        load(out, metrics=["rms_error"])
    with pytest.raises(InputError, match="`x`: 'panel' is not a dimension"):
        serial.select("max_error", x="panel")
    with pytest.raises(InputError, match="`metric`: 'stops' is not in the sweep"):
        serial.select("stops")
    da, x, y = serial.select()  # the first metric as a map over the first two dimensions
    assert (da.name, x, y) == ("max_error", "frequency", "friction_force")


def _cut_short(chunk):
    """A chunk file cut to half its size (a full disk, a killed copy)."""
    chunk.write_bytes(chunk.read_bytes()[: chunk.stat().st_size // 2])


def _chunk_files(store, var):
    return sorted(p for p in (store / var).iterdir() if not p.name.startswith("."))


@pytest.mark.parametrize("var", ["max_error", "crc32_stick_fraction", "done"])
def test_a_store_with_a_chunk_cut_short_is_refused_by_load_and_recomputed_by_resume(
    tmp_path, capsys, serial, var
):
    # issue 35: chunks cut in half loaded as data (max_error 6.9e-310, every case "done")

    out = tmp_path / "r.zarr"
    run(parse_spec(SPEC), engine="serial", out=out, progress=False)
    _cut_short(_chunk_files(out, var)[1])
    named = "stick_fraction" if var.startswith("crc32_") else var
    with pytest.raises(InputError, match=rf"{named} does not read back in \d+ case"):
        load(out)
    plot = ["sweep", "plot", str(out), "--x", "frequency", "--metric", "max_error",
            "--out", str(tmp_path / "p.png")]  # fmt: skip
    assert main(plot) == 2 and not (tmp_path / "p.png").exists()
    assert named in capsys.readouterr().err
    ds = run(parse_spec(SPEC), engine="serial", out=out, resume=True, progress=False)
    assert same(ds, serial) and same(load(out).dataset, serial)


def test_a_chunk_that_decodes_to_other_numbers_fails_its_checksum(tmp_path, serial):
    # a chunk that decodes (another block's bytes in its place) but is not what was written

    out = tmp_path / "r.zarr"
    run(parse_spec(SPEC), engine="serial", out=out, progress=False)
    a, b = _chunk_files(out, "max_error")[:2]
    a.write_bytes(b.read_bytes())
    with pytest.raises(InputError, match=r"max_error does not read back in 3 case"):
        load(out)
    ds = run(parse_spec(SPEC), engine="serial", out=out, resume=True, progress=False)
    assert same(ds, serial)


def test_resume_onto_a_file_or_a_store_with_garbage_attributes_exits_2(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text(SPEC)
    onto_file = tmp_path / "f.zarr"
    onto_file.write_text("not a store")
    garbage = tmp_path / "g.zarr"
    run(parse_spec(SPEC), engine="serial", out=garbage, progress=False)
    (garbage / ".zattrs").write_text("{ not json")
    (garbage / ".zmetadata").unlink()
    for store in (onto_file, garbage):
        argv = ["sweep", str(spec), "--out", str(store), "--engine", "serial", "--resume"]
        assert main(argv) == 2, store
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "not a sweep store" in err[0], err
    assert onto_file.read_text() == "not a store"


@pytest.mark.serial  # starts worker processes and interrupts them
def test_an_interrupted_processes_sweep_with_a_chunk_cut_short_resumes_to_the_serial_result(
    tmp_path,
):
    # issue 35: a real processes-engine sweep stopped by Ctrl-C mid-run, a chunk of what it
    # wrote cut short, resumed on the processes engine: bitwise the serial engine's result
    import signal
    import subprocess
    import sys
    import time

    slow = SPEC.replace('duration = "0.5s"', 'duration = "40s"').replace("batch = 3", "batch = 1")
    spec = tmp_path / "s.toml"
    spec.write_text(slow)
    out = tmp_path / "r.zarr"
    argv = [sys.executable, "-m", "magclamp", "sweep", str(spec), "--out", str(out),
            "--engine", "processes", "--workers", "2"]  # fmt: skip
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and proc.poll() is None:
        if (out / "done").is_dir() and len(_chunk_files(out, "done")) >= 3:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    done = int(xr.open_zarr(out)["done"].sum())
    assert 3 <= done < 12, done
    written = [p.name for p in _chunk_files(out, "done")]
    _cut_short(out / "max_error" / written[0])
    truth = run(parse_spec(slow), engine="serial", progress=False)
    ds = run(parse_spec(slow), engine="processes", workers=2, out=out, resume=True,
             progress=False)  # fmt: skip
    assert same(ds, truth) and same(load(out).dataset, truth)
