"""Benchmark torchsph.neighbours.find_pairs on jittered lattices.

Usage: python scripts/bench_neighbours.py [--device cpu|cuda] [--dtype float64|float32] [--repeats 5]
"""

import argparse
import statistics
import time

import torch

from torchsph.neighbours import Box, find_pairs, _cell_search


def lattice(d: int, n_side: int, dx: float, jitter: float, dtype, device, seed: int = 0):
    g = torch.Generator().manual_seed(seed)
    axes = [torch.arange(n_side, dtype=torch.float64) * dx + 0.5 * dx] * d
    x = torch.stack(torch.meshgrid(*axes, indexing="ij"), -1).reshape(-1, d)
    x = x + jitter * dx * (torch.rand(x.shape, generator=g, dtype=torch.float64) - 0.5)
    box = Box.from_bounds([0.0] * d, [n_side * dx] * d, periodic=[False] * d, dtype=dtype, device=device)
    return x.to(dtype=dtype, device=device), box


def sync(device):
    if device.type == "cuda":
        torch.cuda.synchronize()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--dtype", default="float64")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--threads", type=int, default=0)
    args = ap.parse_args()
    if args.threads:
        torch.set_num_threads(args.threads)
    device = torch.device(args.device)
    dtype = getattr(torch, args.dtype)
    cases = [(2, 100), (2, 224), (2, 448), (3, 37)]  # ~10k, 50k, 200k (2-D); 50k (3-D)
    print(f"device={device} dtype={dtype} threads={torch.get_num_threads()}")
    print(f"{'d':>2} {'N':>8} {'pairs':>10} {'pairs/N':>8} {'cand/N':>7} {'search ms':>10} {'pairs/s':>10}")
    for d, n_side in cases:
        dx = 1.0
        radius = 2.6 * dx
        x, box = lattice(d, n_side, dx, 0.1, dtype, device)
        p = find_pairs(x, radius, box)  # warm-up
        _, _, ncand = _cell_search(x, radius, box)
        times = []
        for _ in range(args.repeats):
            sync(device)
            t0 = time.perf_counter()
            p = find_pairs(x, radius, box)
            sync(device)
            times.append(time.perf_counter() - t0)
        ms = 1e3 * statistics.median(times)
        n = x.shape[0]
        print(f"{d:>2} {n:>8} {p.count:>10} {p.count / n:>8.2f} {ncand / n:>7.2f} {ms:>10.1f} {p.count / (ms / 1e3):>10.3g}")


if __name__ == "__main__":
    main()
