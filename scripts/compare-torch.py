#!/usr/bin/env python3
"""Speed of the ViT engine against PyTorch on the same random-weight architecture, in the same run.

Runs DINOv3-S/16 (12 layers, D 384, 6 heads, 4 registers, RoPE) at 256 x 256, batch 1, f32, written here with plain
torch operations, then the engine's bench_vit for the same case, and prints both times and the ratio.
Needs Debian's PyTorch (apt-get install python3-torch; use /usr/bin/python3 if another python3 comes first on PATH).
Without torch it prints a skip message and exits 0.

  scripts/compare-torch.py [--bench build-engine/bin/bench_vit] [--threads N] [--size 256]
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--bench", default=os.path.join(root, "build-engine", "bin", "bench_vit"))
    parser.add_argument("--threads", type=int, default=os.cpu_count())
    parser.add_argument("--size", type=int, default=256, help="square input side (multiple of 16)")
    parser.add_argument("--runs", type=int, default=10)
    args = parser.parse_args()
    try:
        import torch
    except ImportError:
        print("compare-torch: skipped: PyTorch is not importable by %s (apt-get install python3-torch; "
              "Debian's is /usr/bin/python3)" % sys.executable)
        return 0

    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    D, H, L, F, P, R, theta = 384, 6, 12, 1536, 16, 4, 100.0
    hd = D // H

    def rnd(*shape, scale=None):
        fan_in = shape[-1] if len(shape) > 1 else 1
        return torch.randn(*shape) * (scale if scale is not None else 1.0 / math.sqrt(fan_in))

    layers = [dict(n1w=1 + 0.1 * torch.randn(D), n1b=0.02 * torch.randn(D), qkv_w=rnd(3 * D, D), qkv_b=0.02 * torch.randn(3 * D),
                   o_w=rnd(D, D), o_b=0.02 * torch.randn(D), ls1=0.1 + 0.02 * torch.randn(D),
                   n2w=1 + 0.1 * torch.randn(D), n2b=0.02 * torch.randn(D), f1_w=rnd(F, D), f1_b=0.02 * torch.randn(F),
                   f2_w=rnd(D, F), f2_b=0.02 * torch.randn(D), ls2=0.1 + 0.02 * torch.randn(D)) for _ in range(L)]
    patch_w, patch_b = rnd(D, 3, P, P, scale=1 / math.sqrt(3 * P * P)), 0.02 * torch.randn(D)
    cls, regs = 0.5 * torch.randn(1, 1, D), 0.5 * torch.randn(1, R, D)
    norm_w, norm_b = torch.ones(D), torch.zeros(D)

    hp = wp = args.size // P
    ys = (torch.arange(hp, dtype=torch.float32) + 0.5) / hp * 2 - 1
    xs = (torch.arange(wp, dtype=torch.float32) + 0.5) / wp * 2 - 1
    coords = torch.stack(torch.meshgrid(ys, xs, indexing="ij"), dim=-1).reshape(-1, 2)
    inv_freq = theta ** (-torch.arange(hd // 4, dtype=torch.float32) * 4 / hd)
    angles = (2 * math.pi * coords[:, :, None] * inv_freq).reshape(-1, hd // 2).repeat(1, 2)
    cos, sin = angles.cos(), angles.sin()

    def rope(x):  # x: [B, H, N_patches, hd]
        half = torch.cat([-x[..., hd // 2:], x[..., :hd // 2]], dim=-1)
        return x * cos + half * sin

    def forward(img):
        x = torch.nn.functional.conv2d(img, patch_w, patch_b, stride=P).flatten(2).transpose(1, 2)
        b = x.shape[0]
        x = torch.cat([cls.expand(b, -1, -1), regs.expand(b, -1, -1), x], dim=1)
        n, pre = x.shape[1], 1 + R
        for l in layers:
            y = torch.nn.functional.layer_norm(x, (D,), l["n1w"], l["n1b"], 1e-5)
            q, k, v = torch.nn.functional.linear(y, l["qkv_w"], l["qkv_b"]).reshape(b, n, 3, H, hd).permute(2, 0, 3, 1, 4)
            q = torch.cat([q[:, :, :pre], rope(q[:, :, pre:])], dim=2)
            k = torch.cat([k[:, :, :pre], rope(k[:, :, pre:])], dim=2)
            a = torch.softmax(q @ k.transpose(-1, -2) * hd ** -0.5, dim=-1) @ v
            x = x + l["ls1"] * torch.nn.functional.linear(a.transpose(1, 2).reshape(b, n, D), l["o_w"], l["o_b"])
            y = torch.nn.functional.layer_norm(x, (D,), l["n2w"], l["n2b"], 1e-5)
            y = torch.nn.functional.linear(torch.nn.functional.gelu(torch.nn.functional.linear(y, l["f1_w"], l["f1_b"])),
                                           l["f2_w"], l["f2_b"])
            x = x + l["ls2"] * y
        return torch.nn.functional.layer_norm(x, (D,), norm_w, norm_b, 1e-5)[:, pre:]

    img = torch.randn(1, 3, args.size, args.size)
    with torch.inference_mode():
        forward(img)
        times = []
        for _ in range(args.runs):
            t0 = time.perf_counter()
            forward(img)
            times.append(time.perf_counter() - t0)
    torch_ms = sorted(times)[len(times) // 2] * 1e3
    print("compare-torch: PyTorch %s, %d threads, DINOv3-S/16 %dx%d f32: %.1f ms (median of %d)"
          % (torch.__version__, args.threads, args.size, args.size, torch_ms, args.runs))

    if not os.path.exists(args.bench):
        print("compare-torch: %s not built (cmake --build build-engine --target bench_vit); no ratio" % args.bench)
        return 0
    if args.size != 256:
        print("compare-torch: bench_vit runs 256 x 256; no ratio for --size %d" % args.size)
        return 0
    out = subprocess.run([args.bench, "--benchmark_filter=^vit/dinov3_s16_256/f32", "--benchmark_format=json",
                          "--threads=%d" % args.threads], check=True, capture_output=True, text=True).stdout
    ours = [b for b in json.loads(out)["benchmarks"] if b["name"].startswith("vit/dinov3_s16_256/f32")][0]
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[ours["time_unit"]]
    ours_ms = ours["real_time"] * scale
    print("compare-torch: artvs engine, same case: %.1f ms" % ours_ms)
    print("compare-torch: speed ratio (torch time / ours) = %.2fx (goal >= 5x)" % (torch_ms / ours_ms))
    return 0


if __name__ == "__main__":
    sys.exit(main())
