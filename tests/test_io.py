"""Pore-image files: HDF5, TIFF stacks and .npy round trips, and clear errors on bad files."""

import h5py
import numpy as np
import pytest
import tifffile
from numpy.testing import assert_array_equal

from fractalpore import io
from fractalpore.io import FileFormatError


@pytest.fixture
def im():
    rng = np.random.default_rng(0)
    return rng.random((9, 7, 5)) < 0.4


@pytest.mark.parametrize("suffix", [".h5", ".hdf5", ".tif", ".tiff", ".npy"])
def test_round_trip_keeps_every_voxel_and_the_axis_order(tmp_path, im, suffix):
    path = io.save_image(tmp_path / f"im{suffix}", im, voxel_size=2.5)
    back, voxel_size = io.load_image(path)
    assert back.dtype == bool
    assert_array_equal(back, im)
    assert voxel_size == (2.5 if suffix in (".h5", ".hdf5") else None)
    assert not list(tmp_path.glob("*.part"))


def test_tiff_pages_are_z_slices_with_255_for_pore(tmp_path, im):
    path = io.write_tiff(tmp_path / "im.tif", im)
    pages = tifffile.imread(path)
    assert pages.shape == (5, 9, 7)
    assert set(np.unique(pages)) <= {0, 255}
    assert_array_equal(pages[2] == 255, im[:, :, 2])


def test_foreign_hdf5_with_one_3d_dataset_is_read(tmp_path, im):
    with h5py.File(tmp_path / "ct.h5", "w") as f:
        f.create_dataset("scan/binary", data=im.astype(np.uint8))
    back, voxel_size = io.load_image(tmp_path / "ct.h5")
    assert_array_equal(back, im)
    assert voxel_size is None


def test_0_255_npy_image_is_read_as_binary(tmp_path, im):
    np.save(tmp_path / "a.npy", im.astype(np.uint8) * 255)
    assert_array_equal(io.load_image(tmp_path / "a.npy")[0], im)


def test_grey_level_image_is_refused_with_the_values_named(tmp_path):
    np.save(tmp_path / "grey.npy", np.arange(27).reshape(3, 3, 3))
    with pytest.raises(ValueError, match="must be binary"):
        io.load_image(tmp_path / "grey.npy")


def test_tiff_with_the_wrong_number_of_dimensions_is_refused(tmp_path):
    tifffile.imwrite(tmp_path / "flat.tif", np.zeros((8, 8), np.uint8))
    with pytest.raises(ValueError, match=r"must be a 3D stack .*\(2 dimensions\)"):
        io.load_image(tmp_path / "flat.tif")


def test_truncated_and_corrupt_files_give_clear_errors(tmp_path, im):
    good = io.save_image(tmp_path / "im.h5", im).read_bytes()
    (tmp_path / "trunc.h5").write_bytes(good[: len(good) // 2])
    with pytest.raises(FileFormatError, match="not a readable HDF5 file"):
        io.load_image(tmp_path / "trunc.h5")
    (tmp_path / "junk.tif").write_bytes(b"not a tiff at all")
    with pytest.raises(FileFormatError, match="not a readable TIFF file"):
        io.load_image(tmp_path / "junk.tif")
    (tmp_path / "junk.npy").write_bytes(b"\x93NUMPY garbage")
    with pytest.raises(FileFormatError, match="not a readable .npy file"):
        io.load_image(tmp_path / "junk.npy")
    with h5py.File(tmp_path / "two.h5", "w") as f:
        f["a"] = np.zeros((2, 2, 2))
        f["b"] = np.zeros((2, 2, 2))
    with pytest.raises(FileFormatError, match="pass `dataset`"):
        io.load_image(tmp_path / "two.h5")


def test_missing_file_unknown_suffix_and_missing_folder(tmp_path, im):
    with pytest.raises(FileNotFoundError, match="no such file"):
        io.load_image(tmp_path / "nope.h5")
    with pytest.raises(ValueError, match="must end in .h5"):
        io.save_image(tmp_path / "im.png", im)
    with pytest.raises(FileNotFoundError, match="folder .* does not exist"):
        io.save_image(tmp_path / "no" / "such" / "im.h5", im)


def test_failed_write_keeps_the_previous_file(tmp_path, im):
    path = io.save_image(tmp_path / "im.npy", im)
    before = path.read_bytes()
    with pytest.raises(ValueError, match="must be binary"):
        io.save_image(path, np.full((2, 2, 2), 7))
    with pytest.raises(RuntimeError, match="interrupted"):
        with io.atomic_path(path) as tmp:
            tmp.write_bytes(b"half")
            raise RuntimeError("interrupted")
    assert path.read_bytes() == before
    assert not list(tmp_path.glob("*.part"))


def test_saved_files_get_the_mode_of_a_plain_open_not_a_private_one(tmp_path, im):
    import os

    plain = tmp_path / "plain.bin"
    plain.write_bytes(b"x")
    path = io.save_image(tmp_path / "im.npy", im)
    assert os.stat(path).st_mode & 0o777 == os.stat(plain).st_mode & 0o777
