"""Saving a figure: PDF and PNG, atomically, with the parameters in the file metadata."""

from __future__ import annotations

import json

import matplotlib

matplotlib.use("Agg")  # files only: no display on clusters or CI
import matplotlib.pyplot as plt  # noqa: E402

from granwaves.io import atomic_path, provenance_attrs  # noqa: E402


def metadata_of(datasets, title: str) -> dict:
    """Text metadata: title, provenance and the datasets' global attributes [JSON]."""
    params = {name: {k: (v if isinstance(v, int | float | str) else str(v))
                     for k, v in ds.attrs.items()} for name, ds in datasets.items()}
    return {"Title": title, "Subject": json.dumps(params, sort_keys=True),
            "Creator": f"granwaves {provenance_attrs()['granwaves_version']} "
                       f"({provenance_attrs()['git_commit']})"}


def save(fig, pdf: str, png: str, dpi: int, metadata: dict) -> None:
    """Write `fig` to pdf and png (PNG text chunks and PDF info carry `metadata`)."""
    with atomic_path(pdf) as tmp:
        fig.savefig(tmp, format="pdf", metadata={k: metadata[k] for k in
                                                 ("Title", "Subject", "Creator")})
    with atomic_path(png) as tmp:
        fig.savefig(tmp, format="png", dpi=dpi, metadata=metadata)
    plt.close(fig)


def subplots(*args, **kwargs):
    return plt.subplots(*args, **kwargs)
