"""Recording formats behind one registry: every writer round-trips through its reader,
and LabVIEW LVM files read as LabVIEW writes them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from magclamp.errors import MagclampError, RecordingError
from magclamp.recordings import (
    FORMATS,
    SUFFIXES,
    Recording,
    channel_si,
    read_recording,
    write_recording,
)

# The header layout of a LabVIEW "Write to Measurement File" export with decimal commas
# and no X column (the layout of lvm-read's own short.lvm sample); the samples are ours.
LVM_NO_X = """LabVIEW Measurement\t
Writer_Version\t2
Reader_Version\t2
Separator\tTab
Decimal_Separator\t,
Multi_Headings\tYes
X_Columns\tNo
Time_Pref\tAbsolute
Operator\tmagclamp
Date\t2026/12/14
Time\t09:51:39,19
***End_of_Header***\t
\t
Channels\t2\t\t
Samples\t4\t4\t
Date\t2026/12/14\t2026/12/14\t
Time\t09:51:40,72\t09:51:40,72\t
Y_Unit_Label\tNewtons\tm/s^2\t
X_Dimension\tTime\tTime\t
X0\t0,0000000000000000E+0\t0,0000000000000000E+0\t
Delta_X\t3,906250E-5\t3,906250E-5\t
***End_of_Header***\t\t\t
X_Value\tExcitation (Trigger)\tResponse (Trigger)\tComment
\t0,914018\t1,204792
\t0,537321\t1,208403
\t0,616905\t1,213915
\t-0,895449\t1,212205
"""

LVM_WITH_X = """LabVIEW Measurement\t
Writer_Version\t2
Separator\tTab
Decimal_Separator\t.
X_Columns\tOne
***End_of_Header***\t
\t
Channels\t1\t
Samples\t3\t
Y_Unit_Label\tV\t
X_Dimension\tTime\t
X0\t0.0\t
Delta_X\t0.001\t
***End_of_Header***\t\t
X_Value\tslave\tComment
0.000\t0.25
0.001\t-0.5
0.002\t0.125
"""


def test_lvm_decimal_commas_and_delta_x(tmp_path):
    p = tmp_path / "hit.lvm"
    p.write_text(LVM_NO_X, encoding="utf-8")
    rec = read_recording(p)
    assert list(rec.channels) == ["Excitation (Trigger)", "Response (Trigger)"]
    # decimal commas read as the header declares: 0,914018 is 0.914018, never 914018
    np.testing.assert_array_equal(
        rec.channels["Excitation (Trigger)"], [0.914018, 0.537321, 0.616905, -0.895449]
    )
    np.testing.assert_allclose(rec.t, np.arange(4) * 3.90625e-5, rtol=0, atol=1e-18)
    assert rec.fs == pytest.approx(25600.0, rel=1e-12)  # 1 / 3.90625e-5
    # LabVIEW's "Newtons" label is a unit of force (1:1 to N)
    _, f = channel_si(rec, "Excitation (Trigger)", "force", check_clipping=False)
    np.testing.assert_array_equal(f, rec.channels["Excitation (Trigger)"])
    assert not (tmp_path / "hit.lvm.pkl").exists()  # lvm_read.read would leave a pickle


def test_lvm_time_from_its_x_column(tmp_path):
    p = tmp_path / "decay.lvm"
    p.write_text(LVM_WITH_X, encoding="utf-8")
    rec = read_recording(p)
    np.testing.assert_array_equal(rec.t, [0.0, 0.001, 0.002])
    np.testing.assert_array_equal(rec.channels["slave"], [0.25, -0.5, 0.125])
    assert rec.units["slave"] == "V"


def test_lvm_not_lvm_is_refused_with_the_file_named(tmp_path):
    p = tmp_path / "bad.lvm"
    p.write_text("this is not\na measurement\n", encoding="utf-8")
    with pytest.raises(RecordingError, match=r"bad\.lvm"):
        read_recording(p)


@pytest.mark.parametrize("fmt", [f for f in FORMATS if f.writer], ids=lambda f: f.name)
def test_every_writer_round_trips_through_its_reader(tmp_path, fmt):
    t = np.arange(50) / 1000.0
    rec = Recording(
        t,
        {"slave": np.sin(40 * t), "hammer": np.cos(9 * t)},
        {"slave": "V", "hammer": "N"},
        "round trip",
    )
    p = tmp_path / f"rec{fmt.suffixes[0]}"
    write_recording(rec, p)
    back = read_recording(p)
    assert set(back.channels) == {"slave", "hammer"}
    # text formats keep what they print, half a unit of the last digit: CSV 9 significant
    # digits (5e-9 relative), UFF 58 ASCII 12 (5e-12); TDMS and MAT keep every bit
    rtol = {"CSV": 5e-9, "UFF 58": 5e-12}.get(fmt.name, 0.0)
    for k in rec.channels:
        np.testing.assert_allclose(back.channels[k], rec.channels[k], rtol=rtol, atol=1e-300)
    np.testing.assert_allclose(back.t, t, rtol=0, atol=1e-12)


def test_registry_is_the_one_list_of_suffixes(tmp_path):
    assert SUFFIXES == tuple(s for f in FORMATS for s in f.suffixes)
    p = tmp_path / "x.wav"
    p.write_bytes(b"RIFF")
    with pytest.raises(RecordingError, match=r"\.lvm"):  # the message lists the registry
        read_recording(p)


@pytest.mark.parametrize(
    ("unit", "factor"), [("ms", 1e-3), ("us", 1e-6), ("s", 1.0), ("min", 60.0)]
)
def test_time_column_unit_in_the_header_is_converted(tmp_path, unit, factor):
    # issue 10: `time [ms]` was read as seconds
    f = tmp_path / "r.csv"
    f.write_text(f"time [{unit}],a [m/s^2]\n0,1\n2,3\n5,4\n")
    rec = read_recording(f)
    np.testing.assert_allclose(rec.t, np.array([0.0, 2.0, 5.0]) * factor, rtol=1e-15)


def test_time_column_in_a_unit_that_is_not_time_is_refused(tmp_path):
    f = tmp_path / "r.csv"
    f.write_text("time [mm],a\n0,1\n2,3\n")
    with pytest.raises(RecordingError, match="not a unit of time"):
        read_recording(f)


def test_european_csv_with_bom_semicolons_decimal_commas_and_units_in_parentheses(tmp_path):
    # issue 10: what a spreadsheet in a European locale writes
    from magclamp.recordings import STANDARD_GRAVITY, channel_si

    f = tmp_path / "eu.csv"
    f.write_bytes("\ufefftime (ms);accel (g)\n0;0,5\n1;1,5\n2;-0,25\n".encode())
    rec = read_recording(f)
    np.testing.assert_allclose(rec.t, [0.0, 1e-3, 2e-3], rtol=1e-15)
    _, a = channel_si(rec, "accel", "acceleration", check_clipping=False)
    np.testing.assert_allclose(a, np.array([0.5, 1.5, -0.25]) * STANDARD_GRAVITY, rtol=1e-12)


def test_mat_time_vector_of_any_name_and_refusals(tmp_path):
    from scipy import io

    t = np.arange(100) / 1e3
    io.savemat(tmp_path / "a.mat", {"tt": t, "accel": np.sin(200 * t)})
    rec = read_recording(tmp_path / "a.mat")  # the one strictly increasing vector
    np.testing.assert_array_equal(rec.t, t)
    assert list(rec.channels) == ["accel"]
    io.savemat(tmp_path / "b.mat", {"fs": "1kHz", "accel": np.sin(t)})
    with pytest.raises(RecordingError, match="'fs' must be one real number"):
        read_recording(tmp_path / "b.mat")
    io.savemat(tmp_path / "c.mat", {"time": t, "accel": np.sin(t) * (1 + 1j)})
    with pytest.raises(RecordingError, match="complex"):
        read_recording(tmp_path / "c.mat")


def test_the_time_column_or_variable_named_by_the_user(tmp_path):
    # issue 10: --time NAME; two increasing vectors in one MAT file need it, and a CSV
    # whose time column is called otherwise is read with it, its header unit honoured
    from scipy import io

    t = np.arange(100) / 1e3
    io.savemat(tmp_path / "two.mat", {"clock": t, "ramp": 5 * t, "accel": np.sin(200 * t)})
    rec = read_recording(tmp_path / "two.mat", time="clock")
    np.testing.assert_array_equal(rec.t, t)
    assert sorted(rec.channels) == ["accel", "ramp"]
    (tmp_path / "z.csv").write_text("Zeit [ms],a\n0,1\n2,2\n4,3\n")
    rec = read_recording(tmp_path / "z.csv", time="Zeit")
    assert rec.t.tolist() == [0.0, 0.002, 0.004] and list(rec.channels) == ["a"]
    with pytest.raises(RecordingError, match="no time column 'zeit'; it holds Zeit, a"):
        read_recording(tmp_path / "z.csv", time="zeit")
    write_recording(Recording(t, {"a": np.sin(t)}, {"a": ""}, "x"), tmp_path / "r.tdms")
    with pytest.raises(RecordingError, match="carries its own time base"):
        read_recording(tmp_path / "r.tdms", time="clock")


def _uff(path, sets):
    pyuff = pytest.importorskip("pyuff")
    prepared = [
        pyuff.prepare_58(
            func_type=1, rsp_node=1, rsp_dir=1, ref_node=1, ref_dir=1, data=v, x=x,
            abscissa_min=float(x[0]), abscissa_inc=float(x[1] - x[0]), abscissa_spacing=1,
            ord_data_type=4, id1=name, rsp_ent_name=name, ref_ent_name=name,
            ordinate_spec_data_type=dtype, ordinate_axis_units_lab=label,
            abscissa_spec_data_type=17, abscissa_axis_units_lab="s",
            orddenom_spec_data_type=0, z_axis_spec_data_type=0,
            orddenom_axis_units_lab="", z_axis_axis_units_lab="",
        )
        for name, x, v, dtype, label in sets
    ]  # fmt: skip
    pyuff.UFF(str(path)).write_sets(prepared, mode="overwrite")


def test_uff_none_label_falls_back_to_the_data_type(tmp_path):
    # issue 10: pyuff's default label NONE made magclamp refuse the channel
    t = np.arange(50) / 1e3
    _uff(tmp_path / "a.uff", [("accel", t, np.sin(50 * t), 12, "NONE")])
    rec = read_recording(tmp_path / "a.uff")
    assert rec.units["accel"] == "m/s^2"


def test_uff_channels_on_different_time_bases_are_refused(tmp_path):
    t1, t2 = np.arange(50) / 1e3, np.arange(50) / 2e3
    sets = [("a", t1, np.sin(t1), 12, "m/s^2"), ("b", t2, np.cos(t2), 12, "m/s^2")]
    _uff(tmp_path / "b.uff", sets)
    with pytest.raises(RecordingError, match="own time base"):
        read_recording(tmp_path / "b.uff")


def test_tdms_channel_of_text_is_refused_in_one_line(tmp_path):
    # issue 10: a TDMS channel of strings was an internal error
    nptdms = pytest.importorskip("nptdms")
    path = tmp_path / "s.tdms"
    with nptdms.TdmsWriter(str(path)) as w:
        w.write_segment(
            [
                nptdms.ChannelObject(
                    "g", "slave", np.arange(10.0), properties={"wf_increment": 1e-3}
                ),
                nptdms.ChannelObject("g", "note", np.array(["a"] * 10)),
            ]
        )
    with pytest.raises(RecordingError, match="'note' holds text"):
        read_recording(path)


def _cell_by_cell(text: str) -> dict[str, list[float]]:
    """An independent reading: the standard library's csv module, one float() a cell."""
    import csv
    import io

    rows = [r for r in csv.reader(io.StringIO(text)) if any(c.strip() for c in r)]
    return {h: [float(r[j]) for r in rows[1:]] for j, h in enumerate(rows[0])}


def test_csv_read_in_blocks_equals_the_cell_by_cell_reading(tmp_path, monkeypatch):
    # blocks of ~200 characters: the 1 000 rows cross a block boundary dozens of times,
    # with blank lines, quoted cells and CRLF endings on the way
    import magclamp.recordings.delimited as delimited

    monkeypatch.setattr(delimited, "BLOCK_CHARS", 200)
    rng = np.random.default_rng(7)
    lines = ["time,a,b"]
    for i in range(1000):
        a, b = (float(v) for v in rng.normal(size=2) * 10.0 ** rng.integers(-6, 6, size=2))
        cell = f'"{a!r}"' if i % 97 == 0 else repr(a)
        lines.append(f"{i * 1e-4!r},{cell},{b!r}")
        if i % 131 == 0:
            lines.append("")
    text = "\r\n".join(lines) + "\r\n"
    p = tmp_path / "r.csv"
    p.write_bytes(text.encode())
    rec = read_recording(p)
    ref = _cell_by_cell(text)
    assert rec.t.tolist() == ref["time"]  # the same floats, bit for bit
    assert rec.channels["a"].tolist() == ref["a"]
    assert rec.channels["b"].tolist() == ref["b"]


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ("0,1\n0.1,2\n0.2,x\n", "row 4, column 'a': 'x' is not a number"),
        ("0,1\n0.1,2\n\n0.1,3\n", "time not strictly increasing at row 5"),
        ("0,1\n0.1,2\n0.2,inf\n", "row 4, column 'a': 'inf' is not finite"),
        ("0,1\n0.1,2,3\n", "row 3 has 3 cells, the header 2"),
    ],
)
def test_csv_errors_name_the_line_of_the_file_in_any_block(tmp_path, monkeypatch, body, message):
    # the line as an editor numbers it (the header is line 1, blank lines count), found
    # again by the careful reader after the fast one gave up on its block
    import magclamp.recordings.delimited as delimited

    monkeypatch.setattr(delimited, "BLOCK_CHARS", 8)
    p = tmp_path / "bad.csv"
    p.write_text("time,a\n" + body)
    with pytest.raises(RecordingError, match=message):
        read_recording(p)


def test_channel_in_si_is_handed_out_read_only_not_copied():
    rec = Recording(np.arange(4.0), {"a": np.ones(4)}, {"a": ""}, "x")
    _, a = channel_si(rec, "a", "acceleration", check_clipping=False)
    assert np.shares_memory(a, rec.channels["a"]) and not a.flags.writeable


def test_text_exports_with_commented_headers_and_white_space(tmp_path):
    # numpy.savetxt's layout, and a logger's German one (tabs, decimal commas), as .txt
    t = np.arange(5) / 1e3
    np.savetxt(tmp_path / "a.txt", np.column_stack([t, t**2]), header="time (s), accel (g)")
    rec = read_recording(tmp_path / "a.txt")
    np.testing.assert_array_equal(rec.t, t)
    np.testing.assert_array_equal(rec.channels["accel"], t**2)
    assert rec.units == {"accel": "g"}
    (tmp_path / "b.dat").write_text("time [ms]\tslave\n0\t1,5\n1\t2,5\n")
    rec = read_recording(tmp_path / "b.dat")
    assert rec.t.tolist() == [0.0, 0.001] and rec.channels["slave"].tolist() == [1.5, 2.5]
    (tmp_path / "c.txt").write_text("# time a\n0 1\n1 x\n")
    with pytest.raises(RecordingError, match="row 3, column 'a': 'x' is not a number"):
        read_recording(tmp_path / "c.txt")


def test_measured_text_export_of_a_saturated_sensor_is_read_then_refused_as_clipped():
    # tests/data/shm-impact/acc_pcb_a0.txt, unchanged: the reader takes its layout, and
    # the clipping check finds the flat top that numpy sees in the file itself
    from magclamp.identification import identify

    path = Path(__file__).parent / "data" / "shm-impact" / "acc_pcb_a0.txt"
    raw = np.loadtxt(path)  # the independent reading
    rec = read_recording(path)
    np.testing.assert_array_equal(rec.t, raw[:, 0])
    np.testing.assert_array_equal(rec.channels["acceleration"], raw[:, 1])
    assert rec.units == {"acceleration": "g"} and rec.fs == pytest.approx(50e3, rel=1e-9)
    top = raw[:, 1].max()
    assert np.count_nonzero(raw[:, 1] == top) == 4
    with pytest.raises(RecordingError, match=r"clipped .*4 samples stuck at 546\.555"):
        identify(rec, 0.1)


@pytest.mark.parametrize("field", ["Delta_X", "X0"])
def test_an_lvm_header_that_is_not_a_number_is_refused_naming_it(field, tmp_path):
    # issue 21: non-numeric Delta_X / X0 gave internal errors and stopped a folder batch
    from pathlib import Path

    from magclamp.recordings import read_recording

    src = Path(__file__).parent / "data" / "shm-impact" / "Test_002_trimmed.lvm"
    lines = src.read_text().splitlines()
    bad = [
        (f"{field},abc,abc,abc,abc,abc,abc," if ln.startswith(f"{field},") else ln) for ln in lines
    ]
    f = tmp_path / "bad.lvm"
    f.write_text("\n".join(bad) + "\n")
    # refused in one line naming the file (lvm_read refuses the header itself here; a
    # header it reads as text is refused naming the field)
    with pytest.raises(RecordingError, match=r"bad\.lvm"):
        read_recording(f)


def test_dominant_component_refuses_non_finite_samples():
    from magclamp import dominant_component

    t = np.arange(64) / 100.0
    x = np.sin(t)
    x[3] = np.nan
    with pytest.raises(MagclampError, match="finite"):
        dominant_component(t, x)


def test_a_header_of_no_columns_is_refused(tmp_path):
    # found by the fuzzer: a CSV holding "#" alone raised IndexError
    p = tmp_path / "x.csv"
    p.write_bytes(b"#")
    with pytest.raises(RecordingError, match="names no column"):
        read_recording(p, fs=1.0)
