"""Plot W, dW/dr and d2W/dr2 of every torchsph kernel against r/h (cf. Fig. 1 of Xu et al. 2023).

Usage: python scripts/plot_kernels.py [--out docs/kernels.png] [--dim 2]
The second derivative is obtained by autograd of ``dw_dr``; h = 1.
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import torch  # noqa: E402

from torchsph.kernels import KERNELS, get_kernel  # noqa: E402


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="docs/kernels.png", help="output PNG path")
    parser.add_argument("--dim", type=int, default=2, choices=(1, 2, 3), help="normalisation dimension")
    args = parser.parse_args(argv)

    h = 1.0
    r = torch.linspace(0.0, 3.2, 1601, dtype=torch.float64, requires_grad=True)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4), sharex=True)
    for name in KERNELS:
        kern = get_kernel(name, args.dim)
        dw = kern.dw_dr(r, h)
        (d2w,) = torch.autograd.grad(dw.sum(), r)
        for ax, y in zip(axes, (kern.w(r, h), dw, d2w)):
            ax.plot(r.detach(), y.detach(), label=name)
    for ax, title in zip(axes, ("$W$", "$dW/dr$", "$d^2W/dr^2$")):
        ax.set_title(f"{title}  ({args.dim}-D, h = 1)")
        ax.set_xlabel("$r/h$")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.grid(alpha=0.3)
    axes[0].legend()
    fig.tight_layout()
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
