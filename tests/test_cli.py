"""The fractalpore command: reports end to end, exit codes, and every bad input leaving nothing behind."""

import json

import numpy as np
import pytest
import tifffile

import fractalpore as fp
from fractalpore.cli import main


@pytest.fixture(scope="module")
def pore_image(tmp_path_factory):
    folder = tmp_path_factory.mktemp("img")
    g = fp.FractalGradation(2.5, 6.0, 24.0)
    d = g.sample(600, seed=0)
    c = np.random.default_rng(0).random((600, 3)) * 64
    im = fp.voxelize(fp.Packing(c, d / 2, box=(64, 64, 64), periodic=(False,) * 3), 64)
    path = fp.io.save_image(folder / "pores.h5", im, voxel_size=2e-5)
    return path, im


def test_analyze_writes_a_complete_report(tmp_path, pore_image, capsys):
    path, im = pore_image
    out = tmp_path / "rep"
    assert main(["analyze", str(path), "--out", str(out), "--quiet"]) == 0
    assert f"report in {out}/report.html" in capsys.readouterr().out
    summary = json.loads((out / "summary.json").read_text())
    a = summary["analysis"]
    assert summary["command"] == "analyze" and summary["fractalpore_version"] == fp.__version__
    assert summary["parameters"]["voxel_size"] == 2e-5
    assert a["porosity"] == pytest.approx(im.mean())
    for key in ("box_counting", "lacunarity", "succolarity", "pore_size_distribution", "weibull", "implied_swcc", "timings_s"):
        assert key in a
    assert 2.0 < a["box_counting"]["dimension"] <= 3.0
    assert a["weibull"]["r2"] > 0.95
    html = (out / "report.html").read_text()
    for png in ("pore_slice", "pore_size_slice", "box_counting", "lacunarity", "succolarity", "pore_size", "swcc"):
        assert (out / f"{png}.png").stat().st_size > 1000
        assert f'src="{png}.png"' in html
    assert not list(tmp_path.glob(".*part"))


def test_a_second_report_never_overwrites_the_first(tmp_path, pore_image, capsys):
    path, _ = pore_image
    out = tmp_path / "rep"
    assert main(["analyze", str(path), "--out", str(out), "--quiet"]) == 0
    before = (out / "summary.json").read_text()
    assert main(["analyze", str(path), "--out", str(out), "--quiet"]) == 2
    assert "already exists" in capsys.readouterr().err
    assert (out / "summary.json").read_text() == before


def _bad_inputs(tmp_path):
    np.save(tmp_path / "grey.npy", np.arange(64).reshape(4, 4, 4))
    np.save(tmp_path / "solid.npy", np.zeros((8, 8, 8), bool))
    np.save(tmp_path / "pore.npy", np.ones((8, 8, 8), bool))
    tifffile.imwrite(tmp_path / "flat.tif", np.zeros((8, 8), np.uint8))
    (tmp_path / "junk.h5").write_text("not hdf5")
    (tmp_path / "afile").write_text("x")
    return [
        (["analyze", str(tmp_path / "missing.npy")], "no such file"),
        (["analyze", str(tmp_path / "grey.npy")], "must be binary"),
        (["analyze", str(tmp_path / "solid.npy")], "all solid"),
        (["analyze", str(tmp_path / "pore.npy")], "all pore"),
        (["analyze", str(tmp_path / "flat.tif")], "3D stack"),
        (["analyze", str(tmp_path / "junk.h5")], "not a readable HDF5 file"),
        (["analyze", str(tmp_path / "solid.npy"), "--out", str(tmp_path / "afile" / "rep")], "afile"),
        (["run", "--D", "3.2"], "argument --D: must be in"),
        (["run", "--friction", "-1"], "argument --friction"),
        (["run", "--voxels", "4"], "argument --voxels"),
    ]


def test_every_bad_input_exits_2_with_a_clear_message_and_no_partial_report(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for argv, message in _bad_inputs(tmp_path):
        assert main(argv + ["--quiet"]) == 2, argv
        err = capsys.readouterr().err
        assert message in err, (argv, err)
        assert "Traceback" not in err
    assert not list(tmp_path.glob("fractalpore-report*"))
    assert not list(tmp_path.rglob("*.part"))


def test_debug_shows_the_traceback(tmp_path):
    with pytest.raises(FileNotFoundError):
        main(["analyze", str(tmp_path / "missing.npy"), "--debug"])


@pytest.mark.slow
def test_run_end_to_end_at_a_tiny_scale(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "--size", "2.5", "--voxels", "40", "--grains", "2500", "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["parameters"]["D"] == 2.5
    assert abs(summary["analysis"]["porosity"] - summary["exact_porosity"]) < 0.03
    assert fp.Packing.load(out / "packing.h5").n == 2500
    assert (out / "report.html").exists()
