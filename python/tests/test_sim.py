"""The simulator from Python: a trial equals `artvs sim --index I` (the whole JSONL record but the timings and the
peak memory), rendered views equal `artvs render`, the 500 poses equal `artvs poses`, the report equals `artvs
report`, and long calls release the GIL."""
import csv
import json
import threading
import time

import numpy as np
import pytest

from conftest import SOURCE_DIR, require_shared, run_cli


def comparable(record):
    """A trial record without what differs from run to run: timings (*_s) and the process's peak memory."""
    return {k: v for k, v in record.items() if not k.endswith("_s") and k != "peak_rss_mb"}


def cli_records(tmp_path, *args):
    out = tmp_path / "cli.jsonl"
    run_cli("sim", *args, "--quiet", "--out", out)
    return [json.loads(line) for line in out.read_text().splitlines()]


@pytest.mark.parametrize(
    "settings,flags",
    [
        ({"method": "orb", "max_iterations": 40}, ["--method", "orb", "--max-iterations", "40"]),
        ({"method": "orb", "max_iterations": 40, "perturb": True, "seed": 5},
         ["--method", "orb", "--max-iterations", "40", "--perturb", "--seed", "5"]),
        ({"method": "artvs", "backbone": "builtin", "max_iterations": 12, "tau": 0.5},
         ["--method", "artvs", "--backbone", "builtin", "--max-iterations", "12", "--tau", "0.5"]),
        ({"max_iterations": 60, "clock": "fps:20", "label": "truth"},
         ["--max-iterations", "60", "--clock", "fps:20", "--label", "truth"]),
    ],
    ids=["orb", "orb-perturbed", "artvs-builtin", "oracle"],
)
def test_trial_equals_cli_sim_index(artvs_module, tmp_path, settings, flags):
    index = 3
    (expected,) = cli_records(tmp_path, *flags, "--index", index)
    got = artvs_module.run_trial(settings, index)
    assert set(got) == set(expected)
    assert comparable(got) == comparable(expected)
    assert got["iterations"] > 0 and got["compute_s"] > 0


def test_preset_file_and_keywords(artvs_module, tmp_path):
    """A YAML preset loads to the settings the CLI reads from it; keyword arguments add keys (as flags do)."""
    path = tmp_path / "preset.yaml"
    path.write_text("label: orb-preset\nmethod: orb\nclock: fps:22.4\nperturb: true\nseed: 2\n")
    preset = artvs_module.load_preset(str(path))
    assert preset == {"label": "orb-preset", "method": "orb", "clock": "fps:22.4", "perturb": "true", "seed": "2"}
    (expected,) = cli_records(tmp_path, "--config", path, "--max-iterations", "30", "--index", "10")
    got = artvs_module.run_trial(preset, 10, max_iterations=30)
    assert comparable(got) == comparable(expected)


@pytest.mark.shared
def test_table_row_preset_equals_cli(artvs_module, tmp_path, monkeypatch):
    """A Table I preset as committed (configs/orb.yaml: the Hollywood poster, a path relative to the repository)."""
    require_shared("benchmark/hollywood/poster.png")
    monkeypatch.chdir(SOURCE_DIR)
    out = tmp_path / "cli.jsonl"
    run_cli("sim", "--config", "configs/orb.yaml", "--max-iterations", "30", "--index", "10", "--quiet", "--out", out,
            cwd=SOURCE_DIR)
    (expected,) = [json.loads(line) for line in out.read_text().splitlines()]
    got = artvs_module.run_trial(artvs_module.load_preset("configs/orb.yaml"), 10, max_iterations=30)
    assert got["poster"] == "../shared/benchmark/hollywood/poster.png"
    assert comparable(got) == comparable(expected)


def test_trace(artvs_module):
    r = artvs_module.run_trial({"method": "oracle", "max_iterations": 25}, 0, with_trace=True)
    trace = r["trace"]
    assert len(trace["iteration"]) == r["iterations"] == 25
    assert trace["command"].shape == (25, 6)
    assert trace["et_cm"][-1] == pytest.approx(r["et_cm"])
    assert (trace["correct"] == trace["matches"]).all()  # the oracle's matches are the ground truth


def test_run_simulation_writes_what_cli_writes(artvs_module, tmp_path):
    out = tmp_path / "py.jsonl"
    summary = artvs_module.run_simulation({"max_iterations": 20, "stride": 125, "out": str(out)})
    assert summary["trials"] == 4 and summary["iterations"] == 80
    got = [json.loads(line) for line in out.read_text().splitlines()]
    expected = cli_records(tmp_path, "--max-iterations", "20", "--stride", "125")
    assert [comparable(r) for r in got] == [comparable(r) for r in expected]
    assert artvs_module.select_trial_indices({"stride": 125}) == [0, 125, 250, 375]
    # The report of those records, from dicts or from the file, is the one `artvs report` prints.
    text = run_cli("report", out)
    assert artvs_module.report([str(out)]) == text
    assert artvs_module.report(artvs_module.read_records(str(out))) == text
    rows = artvs_module.summarise(got)
    assert rows[0]["trials"] == 4 and rows[0]["label"] == "oracle"
    assert artvs_module.report(got, format="csv").startswith(run_cli("report", out, "--csv", "/dev/stdout")[:20])


def test_render_equals_cli_render(artvs_module, tmp_path):
    index, seed = 80, 4
    run_cli("render", "--pose-index", index, "--perturb", "--seed", seed, "--out", tmp_path / "v.png",
            "--depth-out", tmp_path / "d.npy")
    pose = artvs_module.initial_poses()[index]
    renderer = artvs_module.Renderer(perturbation_seed=artvs_module.perturbation_seed(seed, index))
    image, depth = renderer.render(pose)
    assert image.shape == (1080, 1440, 3) and image.dtype == np.uint8 and depth.dtype == np.float32
    assert type(image.base).__name__ == "PyCapsule"  # the renderer's buffer, not a copy
    np.testing.assert_array_equal(image, artvs_module.imread(str(tmp_path / "v.png")))
    np.testing.assert_array_equal(depth, np.load(tmp_path / "d.npy"))  # NaN where the ray misses: equal too


def test_poses_equal_cli_poses(artvs_module):
    poses = artvs_module.initial_poses()
    assert poses.shape == (500, 4, 4)
    rows = list(csv.DictReader(run_cli("poses", "--trials", "500").splitlines()))
    goal = artvs_module.desired_pose()
    for i in (0, 1, 17, 499):
        p, row = poses[i], rows[i]
        assert list(p[:3, 3]) == [float(row[k]) for k in "xyz"]
        assert [p[r, c] for r in range(3) for c in range(3)] == [float(row[f"r{r}{c}"]) for r in range(3)
                                                                 for c in range(3)]
        assert artvs_module.translation_error_cm(p, goal) == float(row["et0_cm"])
        assert artvs_module.rotation_error_deg(p, goal) == float(row["er0_deg"])


def main_thread_progress_during(call):
    """Runs `call` in a thread and counts the main thread's loop turns while it runs: near zero if the call held
    the GIL throughout."""
    done = threading.Event()

    def worker():
        call()
        done.set()

    t = threading.Thread(target=worker)
    turns = 0
    t.start()
    time.sleep(0.002)  # let the worker enter the call
    while not done.is_set():
        turns += 1
        time.sleep(0.0005)
    t.join()
    return turns


def test_long_calls_release_the_gil(artvs_module, builtin, desired_frame):
    image, depth = desired_frame
    assert main_thread_progress_during(lambda: artvs_module.run_trial({"method": "orb", "max_iterations": 20}, 0)) > 50
    big = np.ascontiguousarray(np.concatenate([image, image]))
    assert main_thread_progress_during(lambda: builtin.extract(big, size=(1440, 2160))) > 20


def test_threads_share_objects_safely(artvs_module, builtin, desired_frame, renderer):
    """With the GIL released, calls on one backbone or method from several threads are serialized per object and
    give what sequential calls give."""
    from concurrent.futures import ThreadPoolExecutor

    image, depth = desired_frame
    near, near_depth = renderer.render(artvs_module.integrate_body_twist(artvs_module.desired_pose(),
                                                                         [0.02, 0.01, 0.03, 0, 0, 0.2], 1.0))
    views = [np.ascontiguousarray(image[:540]), np.ascontiguousarray(near[540:]), image, near]
    expected = [builtin.extract(v) for v in views]
    with ThreadPoolExecutor(4) as pool:
        got = list(pool.map(builtin.extract, views * 3))
    for g, e in zip(got, expected * 3):
        np.testing.assert_array_equal(g, e)

    orb = artvs_module.make_method(method="orb")
    orb.set_desired(image)
    reference = orb.match(near, near_depth).matches.current
    with ThreadPoolExecutor(4) as pool:
        steps = list(pool.map(lambda _: orb.match(near, near_depth), range(8)))
    for s in steps:
        np.testing.assert_array_equal(s.matches.current, reference)
