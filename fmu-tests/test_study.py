"""The study generator (study/paper_study.py) in --quick mode: every file type is produced and every
number in it is finite. The FMU is target/fmu/TrainTrack.fmu under the repository root (the parent
of fmu-tests/); TRAINTRACK_FMU overrides the path (e.g. for a worktree without a build)."""

import math
import os
import pathlib
import re
import struct
import subprocess
import sys
import zlib

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
FMU = pathlib.Path(os.environ.get("TRAINTRACK_FMU", ROOT / "target" / "fmu" / "TrainTrack.fmu"))
SCRIPT = ROOT / "study" / "paper_study.py"
FIGURES = ["fig4_track_L4_velocity_acceleration.png", "fig5_track_L4_acceleration_zoom.png",
           "fig6_front_bogie_displacement.png", "fig7_body_acceleration.png",
           "fig8_front_wheelset_kH.png", "fig9_front_bogie_kH.png"]
NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
NONFINITE = re.compile(r"\b(nan|inf|infinity)\b", re.IGNORECASE)


def expected_runs():
    sys.path.insert(0, str(ROOT / "study"))
    try:
        import paper_study
        return [r.name for r in paper_study.scenarios(paper_study.QUICK)]
    finally:
        sys.path.pop(0)


@pytest.fixture(scope="module")
def quick_out(tmp_path_factory):
    if not FMU.exists():
        pytest.skip(f"FMU not built: {FMU} is missing (run `make fmu`)")
    out = tmp_path_factory.mktemp("study_quick")
    proc = subprocess.run([sys.executable, str(SCRIPT), "--fmu", str(FMU), "--out", str(out), "--quick"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, f"generator failed:\n{proc.stdout}\n{proc.stderr}"
    return out, proc.stdout


def test_progress_is_reported(quick_out):
    _, stdout = quick_out
    n = len(expected_runs())
    for k in range(1, n + 1):
        assert f"run {k}/{n} " in stdout, stdout


def test_every_csv_exists_with_units_and_finite_numbers(quick_out):
    out, _ = quick_out
    names = expected_runs()
    assert len(names) >= 6
    for name in names:
        path = out / "csv" / f"{name}.csv"
        assert path.is_file(), path
        with open(path) as f:
            header = f.readline().strip().split(",")
        assert header[0] == "time [s]"
        assert all(re.fullmatch(r"\S+ \[[^\]]+\]", h) for h in header), header
        for var in ("probe[1].w [m]", "probe[1].a [m/s2]", "vehicle[1].body.a [m/s2]",
                    "vehicle[1].bogie[1].z [m]", "vehicle[1].wheelset[1].P [N]"):
            assert var in header, (var, header)
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        assert data.shape[1] == len(header) and data.shape[0] > 100
        assert np.isfinite(data).all(), f"non-finite values in {path}"
        assert np.all(np.diff(data[:, 0]) > 0)


def _png_chunks(blob):
    assert blob[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG signature"
    pos, chunks = 8, []
    while pos < len(blob):
        length, ctype = struct.unpack(">I4s", blob[pos:pos + 8])
        body = blob[pos + 8:pos + 8 + length]
        crc = struct.unpack(">I", blob[pos + 8 + length:pos + 12 + length])[0]
        assert zlib.crc32(ctype + body) & 0xFFFFFFFF == crc, f"bad CRC in chunk {ctype}"
        chunks.append((ctype, body))
        pos += 12 + length
    return chunks


def test_all_six_figures_are_valid_pngs(quick_out):
    out, _ = quick_out
    for name in FIGURES:
        path = out / name
        assert path.is_file(), path
        blob = path.read_bytes()
        assert len(blob) > 5000, f"{path} is suspiciously small"
        chunks = _png_chunks(blob)
        assert chunks[0][0] == b"IHDR" and chunks[-1][0] == b"IEND"
        w, h = struct.unpack(">II", chunks[0][1][:8])
        assert w >= 300 and h >= 200
        assert any(c == b"IDAT" for c, _ in chunks)


def _table_cells(text):
    for line in text.splitlines():
        line = line.strip()
        if line.startswith("|") and not re.fullmatch(r"\|[-| :]+\|", line):
            yield from (c.strip() for c in line.strip("|").split("|"))


@pytest.mark.parametrize("fname", ["report.md", "findings.md"])
def test_report_tables_are_finite(quick_out, fname):
    out, _ = quick_out
    text = (out / fname).read_text()
    cells = list(_table_cells(text))
    assert len(cells) > 20
    numbers = 0
    for cell in cells:
        assert not NONFINITE.search(cell), f"non-finite value in {fname}: {cell!r}"
        for tok in NUMBER.findall(cell):
            assert math.isfinite(float(tok)), (fname, cell)
            numbers += 1
    assert numbers > 50


def test_report_content(quick_out):
    out, _ = quick_out
    text = (out / "report.md").read_text()
    for section in ("## 0. Sanity checks", "## 1. Peak", "## 2. The paper's claims tested", "## 3. Mesh check"):
        assert section in text
    verdicts = re.findall(r"\*\*(REPRODUCED|NOT REPRODUCED|PARTLY)\*\*", text)
    assert len(verdicts) >= 8
    for name in FIGURES:
        assert name in text
    assert "Non-finite values in all recorded outputs: 0." in text
