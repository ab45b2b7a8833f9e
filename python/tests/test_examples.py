"""The example script and the overhead benchmark run, and a Python call adds under 1 % to a method step."""
import os
import re
import subprocess
import sys

from conftest import SOURCE_DIR


def run_script(*args):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    return subprocess.run([sys.executable, *map(str, args)], env=env, capture_output=True, text=True, check=True)


def test_servo_loop_example_moves_towards_the_goal():
    out = run_script(SOURCE_DIR / "python" / "examples" / "servo_loop.py", 105, 12).stdout.splitlines()
    assert len(out) == 12
    et = [float(re.search(r"et +([0-9.]+) cm", line).group(1)) for line in out]
    assert out[0].split()[1] == "coarse" and et[-1] < et[0]  # the camera nears the goal


def test_python_call_overhead_is_below_one_percent_of_a_step():
    sys.path.insert(0, str(SOURCE_DIR / "python" / "bench"))
    try:
        import bench_overhead
    finally:
        sys.path.pop(0)
    r = bench_overhead.measure(iterations=15)
    assert r["phase"] == "coarse" and r["step_s"] > 0
    assert r["ratio"] < 0.01, r
    out = run_script(SOURCE_DIR / "python" / "bench" / "bench_overhead.py", "--iterations", 3).stdout
    assert "overhead / step" in out
