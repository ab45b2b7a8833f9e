"""A method step from Python equals the CLI's `artvs servo` on the same images: the same correspondences, phase,
alignment angle and IBVS twist, compared as the program prints them."""
import re

import numpy as np
import pytest

from conftest import run_cli


def servo_text(artvs, method_name, desired, current, depth, camera, seed, phase, robust=None):
    """What `artvs servo --align` prints, computed through the bindings (robust: the law, None for the default)."""
    settings = {"method": method_name, "matches": 24}
    if method_name in ("artvs", "vitvs"):
        settings["backbone"] = "builtin"
    if phase == "tiled":
        settings["phase"] = "tiled"
    method = artvs.make_method(settings)
    method.set_desired(desired, seed=seed)
    lines = []
    a = method.align_rotation(current, depth)
    if a is None:
        lines.append(f"rotation alignment: not used by {method_name}")
    else:
        lines.append(f"rotation alignment: rotate the image by {a:g} deg, i.e. roll the camera by {-a:g} deg about its "
                     "optical axis")
    step = method.match(current, depth)
    if robust is None:
        robust = artvs.default_robust_control(method_name, settings.get("backbone", "builtin"))
    residual = artvs.default_robust_residual(method_name, settings.get("backbone", "builtin"))
    out = artvs.IbvsController(camera, gain=0.1, robust=robust, robust_residual=residual).update(step.matches, depth)
    backbones = method.describe()["backbones"]
    if len(backbones) == 2:
        lines.append(f"backbones: {backbones[0]} (coarse), {backbones[1]} (tiles)")
    elif len(backbones) == 1:
        lines.append(f"backbone: {backbones[0]}")
    m = step.matches
    lines.append(f"phase: {step.phase}, candidates: {step.candidates}, correspondences: {len(m)}, used: {out.used}, "
                 f"dropped for depth: {out.dropped_depth}")
    lines.append("mean pixel error: %.2f px" % m.mean_pixel_error())
    lines.append("# tile current_u current_v desired_u desired_v score")
    for t, c, d, s in zip(m.tile, m.current, m.desired, m.score):
        lines.append("%d %.2f %.2f %.2f %.2f %.4f" % (t, c[0], c[1], d[0], d[1], s))
    if out.valid:
        lines.append("twist (vx vy vz [m/s] wx wy wz [rad/s]): " + " ".join("%.6f" % v for v in out.command))
    else:
        lines.append(f"twist: 0 0 0 0 0 0 (iteration skipped: {out.reason})")
    return "\n".join(lines) + "\n", step


@pytest.fixture(scope="module")
def servo_files(artvs_module, renderer, tmp_path_factory):
    """Desired and current views (PNG) and the current depth (.npy), as a user would hand them to `artvs servo`."""
    folder = tmp_path_factory.mktemp("servo")
    goal = artvs_module.desired_pose()
    near = artvs_module.integrate_body_twist(goal, [0.03, -0.02, 0.05, 0.02, -0.01, 0.35], 1.0)
    desired, _ = renderer.render(goal)
    current, depth = renderer.render(near)
    artvs_module.imwrite(str(folder / "desired.png"), desired)
    artvs_module.imwrite(str(folder / "current.png"), current)
    np.save(folder / "depth.npy", depth)
    return folder


@pytest.mark.parametrize(
    "method_name,phase,seed,robust",
    [("artvs", "coarse", 7, None), ("artvs", "tiled", 3, None), ("artvs", "tiled", 3, False),
     ("vitvs", "coarse", 0, None), ("orb", "coarse", 0, None), ("orb", "coarse", 0, True)],
)
def test_step_equals_cli_servo(artvs_module, renderer, servo_files, method_name, phase, seed, robust):
    k = renderer.camera
    args = ["servo", "--desired", servo_files / "desired.png", "--current", servo_files / "current.png",
            "--depth", servo_files / "depth.npy", "--intrinsics", f"{k.fx!r},{k.fy!r},{k.cx!r},{k.cy!r}",
            "--method", method_name, "--seed", seed, "--phase", phase, "--align"]
    if robust is not None:  # the law named on the command line instead of the default
        args += ["--robust-control", "true" if robust else "false"]
    expected = run_cli(*args)
    desired = artvs_module.imread(str(servo_files / "desired.png"))
    current = artvs_module.imread(str(servo_files / "current.png"))
    depth = np.load(servo_files / "depth.npy")
    camera = artvs_module.Camera(k.fx, k.fy, k.cx, k.cy, current.shape[1], current.shape[0])
    got, step = servo_text(artvs_module, method_name, desired, current, depth, camera, seed, phase, robust)
    assert got == expected
    assert len(step.matches) >= 4 and step.phase == phase


def test_controller_takes_user_matches(artvs_module, renderer, servo_files):
    """Correspondences built from numpy arrays give the same twist as the method's own."""
    method = artvs_module.make_method(method="orb")
    method.set_desired(artvs_module.imread(str(servo_files / "desired.png")))
    current = artvs_module.imread(str(servo_files / "current.png"))
    depth = np.load(servo_files / "depth.npy")
    step = method.match(current, depth)
    mine = artvs_module.Matches(step.matches.current, step.matches.desired, step.matches.score, step.matches.tile)
    a = artvs_module.IbvsController(renderer.camera).update(step, depth)
    b = artvs_module.IbvsController(renderer.camera).update(mine, depth)
    assert a.valid and b.valid and a.rank == 6
    np.testing.assert_array_equal(a.command, b.command)
    np.testing.assert_array_equal(a.raw, b.raw)


def test_oracle_and_factory(artvs_module, renderer):
    """The simulator's oracle from Python (it needs the renderer's scene and the ground-truth poses), and a factory
    that loads a backbone once for several methods."""
    goal = artvs_module.desired_pose()
    pose = artvs_module.initial_poses()[7]
    oracle = artvs_module.make_method({"method": "oracle"}, renderer=renderer)
    oracle.set_desired(renderer.render(goal)[0], ground_truth=goal)
    image, depth = renderer.render(pose)
    with pytest.raises(artvs_module.Error, match="oracle method needs the ground-truth pose"):
        oracle.match(image, depth)
    assert oracle.align_rotation(image, ground_truth=pose) == artvs_module.ideal_rotation_deg(pose, goal)
    step = oracle.match(image, depth, ground_truth=pose)
    assert 4 <= len(step.matches) <= 24 and (step.matches.tile == -1).all()  # the points seen in both views

    factory = artvs_module.MethodFactory({"method": "artvs", "backbone": "builtin"})
    assert (factory.backbone.name, factory.tiled_backbone.name) == ("builtin", "builtin-centred")
    a, b = factory.make(), factory.make()
    assert a is not b and a.describe() == b.describe() == {
        "name": "artvs", "backbones": ["builtin", "builtin-centred"], "phase": "coarse"}


def test_roi_step_equals_cli_servo(artvs_module, tmp_path):
    """ROI mode from Python (roi= on set_desired, align_rotation and match) equals `artvs servo --roi --current-roi`
    on a cluttered scene; the pairs lie in their boxes."""
    d, c, depth_path = tmp_path / "d.png", tmp_path / "c.png", tmp_path / "c.npy"
    listing = run_cli("render", "--clutter", 3, "--desired", "--out", d)
    run_cli("render", "--clutter", 3, "--pose-index", 25, "--out", c, "--depth-out", depth_path)
    # "object 0 (target): box [W x H from (X, Y)], visible V"
    w, h, x, y = (float(v) for v in re.search(r"box \[(\S+) x (\S+) from \((\S+), (\S+)\)\]", listing).groups())
    box, current_box = (x, y, w, h), (700.0, 300.0, 500.0, 500.0)
    k = artvs_module.simulation_camera()
    expected = run_cli("servo", "--desired", d, "--current", c, "--depth", depth_path, "--intrinsics",
                       f"{k.fx!r},{k.fy!r},{k.cx!r},{k.cy!r}", "--align", "--roi", f"{x!r},{y!r},{w!r},{h!r}",
                       "--current-roi", "700,300,500,500")
    desired, current = artvs_module.imread(str(d)), artvs_module.imread(str(c))
    depth = np.load(depth_path)
    method = artvs_module.make_method({"method": "artvs", "backbone": "builtin", "roi": "true"})
    method.set_desired(desired, roi=box)
    method.align_rotation(current, depth, roi=current_box)
    step = method.match(current, depth, roi=current_box)
    rows = ["%d %.2f %.2f %.2f %.2f %.4f" % (t, cc[0], cc[1], dd[0], dd[1], s)
            for t, cc, dd, s in zip(step.matches.tile, step.matches.current, step.matches.desired, step.matches.score)]
    table = expected.split("# tile current_u current_v desired_u desired_v score\n")[1].splitlines()
    assert rows == table[:len(rows)] and len(rows) >= 4
    for cc in step.matches.current:
        assert 700 <= cc[0] <= 1200 and 300 <= cc[1] <= 800
    with pytest.raises(ValueError):
        method.match(current, depth, roi=(1, 2, 3))
    with pytest.raises(RuntimeError, match="tracked box"):
        method.match(current, depth)  # ROI mode without the current box


def test_default_robust_control_follows_the_settings_layer(artvs_module):
    """The robust law is the built-in backbone's default for ART-VS only (what `artvs servo` applies)."""
    assert artvs_module.default_robust_control("artvs", "builtin")
    assert artvs_module.default_robust_control("artvs", "builtin-centred")
    assert not artvs_module.default_robust_control("vitvs", "builtin")
    assert not artvs_module.default_robust_control("orb", "builtin")
    assert not artvs_module.default_robust_control("artvs", "/weights/dinov2-small")
    assert artvs_module.default_robust_residual("artvs", "builtin") == "model"
    assert artvs_module.default_robust_residual("vitvs", "builtin") == "error"
    assert artvs_module.default_robust_residual("artvs", "/weights/dinov2-small") == "error"


def test_default_coarse_fallback_follows_the_settings_layer(artvs_module):
    """ART-VS on the built-in backbones falls back to a 512 coarse pass by default; a key turns it off, and a
    step reports whether it ran at the fallback input."""
    assert artvs_module.default_coarse_fallback_size("artvs", "builtin") == 512
    assert artvs_module.default_coarse_fallback_size("vitvs", "builtin") == 0
    assert artvs_module.default_coarse_fallback_size("artvs", "/weights/dinov2-small") == 0
    renderer = artvs_module.Renderer()
    desired, depth = renderer.render(artvs_module.desired_pose())
    # A desired image matched against a blank one: the native pass finds no command, the fallback runs at once.
    blank = desired.copy()
    blank[:] = 128
    native = artvs_module.make_method({"method": "artvs", "backbone": "builtin"})
    native.set_desired(desired, depth, seed=1)
    assert not native.match(desired, depth).coarse_fallback  # the native pass works on the goal view
    on = artvs_module.make_method({"method": "artvs", "backbone": "builtin"})
    on.set_desired(desired, depth, seed=1)
    assert on.match(blank, depth).coarse_fallback
    off = artvs_module.make_method({"method": "artvs", "backbone": "builtin", "coarse_fallback_size": "0"})
    off.set_desired(desired, depth, seed=1)
    assert not off.match(blank, depth).coarse_fallback


def test_alignment_rescoring_is_a_settings_key(artvs_module):
    """The alignment's rescoring is set like any other key; without the refinement it is refused by name."""
    renderer = artvs_module.Renderer()
    desired, depth = renderer.render(artvs_module.desired_pose())
    method = artvs_module.make_method({"method": "artvs", "backbone": "builtin", "alignment": "fine",
                                       "align_rescore": "3"})
    method.set_desired(desired, depth, seed=1)
    angle = method.align_rotation(desired, depth)
    assert min(angle, 360.0 - angle) <= 3.0
    with pytest.raises(artvs_module.Error, match="align_rescore"):
        artvs_module.make_method({"method": "artvs", "backbone": "builtin", "alignment": "paper",
                                  "align_rescore": "3"})


def test_alignment_gives_its_candidates_and_rectifies_with_the_camera(artvs_module):
    """`alignment` returns what `artvs sim` records (candidates and scores); with depth and the camera given, the
    depth-rectified alignment (align_rectify, the built-in default) undoes a view's tilt and says by how much, and
    without the camera it scores the view as it is (rectified_tilt -1)."""
    renderer = artvs_module.Renderer()
    camera = artvs_module.simulation_camera()
    goal = artvs_module.desired_pose()
    desired, desired_depth = renderer.render(goal)
    # The goal camera tilted by 40 degrees about its x axis, orbiting the point it looks at.
    t = np.radians(40.0)
    tilt = np.array([[1, 0, 0, 0], [0, np.cos(t), -np.sin(t), 0], [0, np.sin(t), np.cos(t), 0], [0, 0, 0, 1.0]])
    pose = goal @ tilt
    target = goal[:3, 3] + goal[:3, 2] * goal[2, 3]
    pose[:3, 3] = target - pose[:3, 2] * goal[2, 3]
    current, depth = renderer.render(pose)
    method = artvs_module.make_method({"method": "artvs", "backbone": "builtin", "alignment": "fine-1024-rectified",
                                       "align_size": "512"})
    method.set_desired(desired, desired_depth, seed=1, camera=camera)
    a = method.alignment(current, depth, camera=camera)
    assert a["rectified_tilt"] == pytest.approx(40.0, abs=1.0)
    assert len(a["candidates"]) == 12 and a["spacing"] == 30.0
    assert all(c["refined_score"] == -1 or c["refined_score"] >= 0 for c in a["candidates"])
    assert min(a["angle"], 360.0 - a["angle"]) <= 3.0
    assert method.alignment(current, depth)["rectified_tilt"] == -1
    with pytest.raises(artvs_module.Error, match="align_rectify"):
        artvs_module.make_method({"method": "artvs", "backbone": "builtin", "align_rectify": "maybe"})


def test_model_residual_weights_keep_a_large_roll_and_drop_the_wrong_matches(artvs_module):
    """robust_residual='model' through the bindings: 24 matches of a 25-degree roll over a fronto-parallel plane and
    3 wrong ones; the model residual drops exactly the wrong ones and gives the twist of the right ones alone, the
    error-norm weights do not."""
    camera = artvs_module.simulation_camera()
    fx, fy, cx, cy = camera.fx, camera.fy, camera.cx, camera.cy
    rng = np.random.default_rng(4)
    current = np.column_stack([rng.uniform(20, 1420, 24), rng.uniform(20, 1060, 24)])
    a = np.deg2rad(25.0)
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    desired = (current - [cx, cy]) @ rot.T + [cx, cy]
    wrong = desired.copy()
    wrong[[0, 8, 16]] += [[-150, 90], [-150, 130], [-150, 170]]
    depth = np.full((1080, 1440), 0.6, np.float32)

    def twist(matches_desired, **law):
        out = artvs_module.IbvsController(camera, robust=True, **law).update(
            artvs_module.Matches(current, matches_desired), depth)
        assert out.valid
        return out

    clean = artvs_module.IbvsController(camera).update(artvs_module.Matches(current, desired), depth)
    model = twist(wrong, robust_residual="model")
    error = twist(wrong)
    assert model.outliers == 3
    np.testing.assert_allclose(model.raw, clean.raw, atol=1e-9 * np.linalg.norm(clean.raw))
    assert np.linalg.norm(error.raw - clean.raw) > 0.05 * np.linalg.norm(clean.raw)
    assert artvs_module.IbvsController(camera, robust_residual="model").params["robust_residual"] == "model"
    with pytest.raises(artvs_module.Error, match="error or model"):
        artvs_module.IbvsController(camera, robust_residual="huber")
