"""Backbones from Python: features equal the C++ program's (`artvs extract`) bit for bit, and come back as float32
arrays that own the C++ buffer."""
import numpy as np
import pytest

from conftest import require_shared, run_cli


def test_builtin_grid_layout_and_ownership(artvs_module, builtin, desired_frame):
    image, _ = desired_frame
    assert (builtin.name, builtin.patch_size, builtin.native_size) == ("builtin", 16, 256)
    grid = builtin.extract(image)  # None: the native 256 x 256
    assert grid.shape == (16, 16, builtin.token_dim) and grid.dtype == np.float32
    assert grid.flags.c_contiguous and grid.flags.writeable
    # The array owns the C++ vector (its base is the capsule that frees it), it is not a copy of a numpy array.
    assert type(grid.base).__name__ == "PyCapsule"
    assert builtin.extract(image, size=(320, 256)).shape == (16, 20, builtin.token_dim)
    assert builtin.extract(image, size=256).shape == (16, 16, builtin.token_dim)
    batch = builtin.extract([image, image[:540].copy()], size=(256, 256))
    assert isinstance(batch, list) and len(batch) == 2
    np.testing.assert_array_equal(batch[0], grid)


def test_builtin_extract_equals_cli(artvs_module, builtin, desired_frame, tmp_path):
    png = tmp_path / "view.png"
    artvs_module.imwrite(str(png), desired_frame[0][::2, ::2].copy())  # 720 x 540
    run_cli("extract", "--model", "builtin", "--image", png, "--size", "256x192", "--out", tmp_path / "x.npy")
    expected = np.load(tmp_path / "x.npy")
    got = builtin.extract(artvs_module.imread(str(png)), size=(256, 192))
    assert got.shape == expected.shape == (12, 16, builtin.token_dim)
    np.testing.assert_array_equal(got, expected)


@pytest.mark.shared
@pytest.mark.parametrize("model,case", [("dinov3_vits16", "g256"), ("dinov2_vits14_hf", "g224")])
def test_fixture_extract_equals_cli(artvs_module, model, case, tmp_path):
    folder = require_shared(f"fixtures/vit/{model}")
    image = folder / f"{case}.png"
    run_cli("extract", "--model", folder, "--image", image, "--out", tmp_path / "x.npy")
    expected = np.load(tmp_path / "x.npy")
    backbone = artvs_module.open_backbone(str(folder))
    pixels = artvs_module.imread(str(image))
    got = backbone.extract(pixels, size=(pixels.shape[1], pixels.shape[0]))  # the CLI's default: the image's size
    assert got.dtype == np.float32 and got.shape == expected.shape
    np.testing.assert_array_equal(got, expected)
