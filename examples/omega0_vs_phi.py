"""One published quantity drawn from the datasets alone: omega_0 / gamma_dot (the
damped-oscillator fit of the PSD peak, over the measured bulk shear rate), pooled over each
condition's replicas, against the condition's bulk phi, for the phi scan of
results/datasets/spontaneous.nc (docs/results.md says what every variable means).

    .venv/bin/python examples/omega0_vs_phi.py [--datasets results/datasets] [-o FILE.png]

Prints the table it draws (phi_bulk, omega_0 / gamma_dot, its standard error) and writes the
figure (omega0_vs_phi.png by default).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import xarray as xr  # noqa: E402


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--datasets", default="results/datasets",
                        help="folder of the datasets (default results/datasets)")
    parser.add_argument("-o", "--output", default="omega0_vs_phi.png", help="figure to write")
    args = parser.parse_args(argv)

    with xr.open_dataset(Path(args.datasets) / "spontaneous.nc") as sp:
        scan = sp.isel(condition=(sp["condition_group"] == "phi_scan").values).load()
    order = scan["pooled_phi_bulk"].argsort().values
    phi = scan["pooled_phi_bulk"].values[order]
    omega0 = scan["pooled_omega0_over_shear_rate"].values[order]
    stderr = scan["pooled_omega0_over_shear_rate_stderr"].values[order]

    print(f"{'phi_bulk':>9} {'omega_0/gamma_dot':>18} {'stderr':>8}")
    for row in zip(phi, omega0, stderr, strict=True):
        print(f"{row[0]:9.4f} {row[1]:18.3f} {row[2]:8.3f}")

    fig, ax = plt.subplots(figsize=(4.5, 3.5), layout="constrained")
    ax.errorbar(phi, omega0, yerr=stderr, fmt="o", capsize=3)
    ax.set_xlabel(r"bulk $\phi$")
    ax.set_ylabel(r"$\omega_0 / \dot\gamma$")
    ax.set_title("spontaneous mode 1, phi scan (H = 40 d)")
    fig.savefig(args.output, dpi=120)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
