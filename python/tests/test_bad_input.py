"""Bad input raises a clear Python exception: TypeError for a wrong type or dtype, ValueError for a wrong shape or
a non-contiguous array (never a silent copy), artvs.Error (a RuntimeError) with the library's own message for
what the library refuses (missing model folder, bad setting, calls out of order)."""
import numpy as np
import pytest


@pytest.fixture(scope="module")
def small_image():
    return np.zeros((64, 80, 3), np.uint8)


def test_error_is_a_runtime_error(artvs_module):
    assert issubclass(artvs_module.Error, RuntimeError)


@pytest.mark.parametrize(
    "bad,exc,words",
    [
        (np.zeros((64, 80, 3), np.float32), TypeError, ["dtype uint8", "float32", "astype(np.uint8)"]),
        (np.zeros((64, 80, 3), np.uint16), TypeError, ["dtype uint8", "uint16"]),
        ([[[0, 0, 0]]], TypeError, ["numpy.ndarray", "list"]),
        (np.zeros((64, 80), np.uint8), ValueError, ["(H, W, 3)", "(64, 80)"]),
        (np.zeros((64, 80, 4), np.uint8), ValueError, ["(H, W, 3)", "(64, 80, 4)"]),
        (np.zeros((0, 80, 3), np.uint8), ValueError, ["empty"]),
        (np.zeros((64, 160, 3), np.uint8)[:, ::2], ValueError, ["not C-contiguous", "np.ascontiguousarray"]),
        (np.asfortranarray(np.zeros((64, 80, 3), np.uint8)), ValueError, ["not C-contiguous"]),
    ],
    ids=["float32", "uint16", "list", "gray", "bgra", "empty", "strided", "fortran"],
)
def test_bad_images_are_refused(artvs_module, builtin, bad, exc, words):
    method = artvs_module.make_method({"method": "orb"})
    calls = [
        lambda: builtin.extract(bad),
        lambda: builtin.extract([np.zeros((64, 80, 3), np.uint8), bad]),
        lambda: method.set_desired(bad),
        lambda: method.match(bad),
        lambda: artvs_module.imwrite("/tmp/never.png", bad),
    ]
    for call in calls:
        with pytest.raises(exc) as info:
            call()
        for w in words:
            assert w in str(info.value), str(info.value)


def test_a_list_element_is_named(builtin, small_image):
    with pytest.raises(TypeError, match=r"images\[1\] must have dtype uint8"):
        builtin.extract([small_image, small_image.astype(np.float64)])


@pytest.mark.parametrize(
    "depth,exc,words",
    [
        (np.ones((64, 80), np.float64), TypeError, ["depth must have dtype float32", "float64"]),
        (np.ones((64, 80, 1), np.float32), ValueError, ["(H, W)"]),
        (np.ones((64, 160), np.float32)[:, ::2], ValueError, ["not C-contiguous", "np.ascontiguousarray"]),
        (np.ones((32, 80), np.float32), ValueError, ["same size"]),
    ],
    ids=["float64", "3-d", "strided", "size"],
)
def test_bad_depth_is_refused(artvs_module, small_image, depth, exc, words):
    method = artvs_module.make_method({"method": "orb"})
    with pytest.raises(exc) as info:
        method.match(small_image, depth)
    for w in words:
        assert w in str(info.value)


def test_controller_refuses_bad_depth_and_pose(artvs_module):
    control = artvs_module.IbvsController(artvs_module.simulation_camera())
    matches = artvs_module.Matches(np.zeros((4, 2)), np.ones((4, 2)))
    with pytest.raises(TypeError, match="float32"):
        control.update(matches, np.ones((1080, 1440)))
    with pytest.raises(ValueError, match="np.ascontiguousarray"):
        control.update(matches, np.ones((1080, 1440), np.float32).T)
    with pytest.raises(ValueError, match="K x 2"):
        artvs_module.Matches(np.zeros((4, 3)), np.ones((4, 3)))
    with pytest.raises(ValueError, match="4 x 4"):
        artvs_module.Renderer().render(np.eye(3))
    with pytest.raises(ValueError, match="6 numbers"):
        artvs_module.integrate_body_twist(np.eye(4), [0, 0, 1], 0.1)


def test_missing_model_folder_names_it(artvs_module, tmp_path):
    missing = tmp_path / "no-such-model"
    with pytest.raises(artvs_module.Error) as info:
        artvs_module.open_backbone(str(missing))
    assert str(missing) in str(info.value) and "not found" in str(info.value)
    with pytest.raises(artvs_module.Error, match="no-such-model"):
        artvs_module.make_method({"method": "vitvs", "backbone": str(missing)})
    empty = tmp_path / "empty-model"
    empty.mkdir()
    with pytest.raises(artvs_module.Error):
        artvs_module.open_backbone(str(empty))
    with pytest.raises(ValueError, match="precision"):
        artvs_module.open_backbone("builtin", precision="f16")


def test_library_refusals_keep_their_message(artvs_module, small_image, desired_frame):
    with pytest.raises(artvs_module.Error, match="unknown setting 'no_such_key'"):
        artvs_module.make_method({"no_such_key": 1})
    with pytest.raises(artvs_module.Error, match="setting 'tau': 'fast' is not a number"):
        artvs_module.make_method(method="artvs", tau="fast")
    with pytest.raises(artvs_module.Error, match="unknown method 'nope'"):
        artvs_module.make_method({"method": "nope"})
    with pytest.raises(artvs_module.Error, match="'gain' does not configure a method"):
        artvs_module.make_method({"method": "orb", "gain": 0.1})
    with pytest.raises(artvs_module.Error, match="oracle needs the simulated scene"):
        artvs_module.make_method({"method": "oracle"})
    with pytest.raises(TypeError, match="setting 'matches' must be"):
        artvs_module.make_method({"matches": [24]})
    with pytest.raises(artvs_module.Error, match="artvs: match before setDesired"):
        artvs_module.make_method({"method": "artvs", "backbone": "builtin"}).match(*desired_frame)
    with pytest.raises(artvs_module.Error, match="builtin backbone: input size must be positive multiples of 16"):
        artvs_module.open_backbone("builtin").extract(small_image, size=(100, 100))
    with pytest.raises(artvs_module.Error, match="trial index 500 outside"):
        artvs_module.run_trial({"method": "orb"}, 500)
    with pytest.raises(artvs_module.Error, match="'out' does not apply to run_trial"):
        artvs_module.run_trial({"method": "orb", "out": "x.jsonl"}, 0)
    with pytest.raises(artvs_module.Error, match="cannot read image"):
        artvs_module.imread("/no/such/image.png")
    with pytest.raises(artvs_module.Error, match="no-such-poster.png"):
        artvs_module.Renderer(poster="/no-such-poster.png")
