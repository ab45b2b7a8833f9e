#!/usr/bin/python3
"""Overhead of the Python call around a method step.

Times `method.match(image, depth)` from Python (time.perf_counter around the call) against the same call's wall
time measured inside C++ around ServoMethod::match (MethodStep.call_s), per call, in one run. The difference is
what the binding adds: argument checks, the cv::Mat headers, releasing and re-taking the GIL, the result object.
Default: ART-VS's coarse step with the built-in backbone at its native 256 x 256 on 1440 x 1080 simulated frames.

    PYTHONPATH=build/python /usr/bin/python3 python/bench/bench_overhead.py [--iterations N] [--method M]
"""
import argparse
import statistics
import time

import artvs


def measure(iterations=50, method="artvs", warmup=3):
    renderer = artvs.Renderer()
    goal = artvs.desired_pose()
    desired, desired_depth = renderer.render(goal)
    settings = {"method": method}
    if method in ("artvs", "vitvs"):
        settings["backbone"] = "builtin"  # native size: size unset
    m = artvs.make_method(settings)
    m.set_desired(desired, desired_depth, seed=1)
    image, depth = renderer.render(artvs.integrate_body_twist(goal, [0.03, -0.02, 0.05, 0.02, -0.01, 0.35], 1.0))
    python_s, cpp_s, inner_s = [], [], []
    for i in range(warmup + iterations):
        t0 = time.perf_counter()
        step = m.match(image, depth)
        t1 = time.perf_counter()
        if i >= warmup:
            python_s.append(t1 - t0)
            cpp_s.append(step.call_s)
            inner_s.append(step.detect_s + step.match_s)
    overhead = [p - c for p, c in zip(python_s, cpp_s)]
    return {
        "method": method,
        "phase": step.phase,
        "iterations": iterations,
        "step_s": statistics.median(cpp_s),
        "python_call_s": statistics.median(python_s),
        "detect_plus_match_s": statistics.median(inner_s),
        "overhead_s": statistics.median(overhead),
        "ratio": statistics.median(overhead) / statistics.median(cpp_s),
        "ratio_of_totals": (sum(python_s) - sum(cpp_s)) / sum(cpp_s),
        "max_overhead_s": max(overhead),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=50)
    parser.add_argument("--method", default="artvs")
    args = parser.parse_args()
    r = measure(args.iterations, args.method)
    print(f"{r['method']} ({r['phase']} step), {r['iterations']} calls, medians:")
    print(f"  step in C++ (ServoMethod::match)  {r['step_s'] * 1e3:9.3f} ms"
          f"  (detect_s + match_s {r['detect_plus_match_s'] * 1e3:.3f} ms)")
    print(f"  the call from Python              {r['python_call_s'] * 1e3:9.3f} ms")
    print(f"  overhead per call                 {r['overhead_s'] * 1e6:9.1f} us (max {r['max_overhead_s'] * 1e6:.1f} us)")
    print(f"  overhead / step                   {r['ratio'] * 100:9.4f} %  (ratio of totals {r['ratio_of_totals'] * 100:.4f} %)")
    print("target: below 1 %:", "met" if r["ratio"] < 0.01 else "NOT met")


if __name__ == "__main__":
    main()
