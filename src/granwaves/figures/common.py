"""Saving a figure: PDF and PNG, atomically, with the parameters in the file metadata; the
font sizes every figure uses (legible at the size the figures are shown); physics labels."""

from __future__ import annotations

import json

import matplotlib

matplotlib.use("Agg")  # files only: no display on clusters or CI
import matplotlib.pyplot as plt  # noqa: E402

import granwaves  # noqa: E402
from granwaves.io import atomic_path  # noqa: E402

# Font sizes [pt] for figures some 11-13 in wide shown at about half size: nothing below 8.
FONT = {"font.size": 11, "axes.titlesize": 11, "axes.labelsize": 11, "legend.fontsize": 9,
        "xtick.labelsize": 10, "ytick.labelsize": 10}
INSET_FONT = 8
matplotlib.rcParams.update(FONT)

#: How a swept key reads in a legend (value formatted with :g), for keys with a symbol.
KEY_LABELS = {"restitution": "e = {}", "kt_ratio": "k_t/k_n = {}",
              "forcing_amplitude": "F = {} P/d", "forcing_direction": "force along {}",
              "friction": r"$\mu_p$ = {}", "gap_height": "H = {} d", "n_grains": "N = {}"}


def value_label(key: str, value) -> str:
    """'e = 0.1'-style text for a swept key's value (never a path token)."""
    text = f"{value:g}" if isinstance(value, int | float) else str(value)
    return KEY_LABELS.get(key, key.replace("_", " ") + " = {}").format(text)


def metadata_of(datasets, title: str) -> dict:
    """Text metadata: title, the package version and the datasets' global attributes [JSON]
    (their commit and creation time: the figure's provenance). Neither the commit nor the
    time of drawing: the same datasets and version redraw the same bytes."""
    params = {name: {k: (v if isinstance(v, int | float | str) else str(v))
                     for k, v in ds.attrs.items()} for name, ds in datasets.items()}
    return {"Title": title, "Subject": json.dumps(params, sort_keys=True),
            "Creator": f"granwaves {granwaves.__version__}"}


def save(fig, pdf: str, png: str, dpi: int, metadata: dict) -> None:
    """Write `fig` to pdf and png (PNG text chunks and PDF info carry `metadata`; the PDF no
    creation date, so that redrawing gives the same file)."""
    with atomic_path(pdf) as tmp:
        fig.savefig(tmp, format="pdf", metadata={**{k: metadata[k] for k in
                                                    ("Title", "Subject", "Creator")},
                                                 "CreationDate": None})
    with atomic_path(png) as tmp:
        fig.savefig(tmp, format="png", dpi=dpi, metadata=metadata)
    plt.close(fig)


def subplots(*args, **kwargs):
    return plt.subplots(*args, **kwargs)
