"""Discovery metadata (ACDD 1.3) of every dataset: what a data archive or a catalogue reads
to find the dataset, say what it holds, who made it and under which licence.

The values are the project's (the package's name, version and licence); each dataset adds its
own title and summary, from its spec (contract.catalogue.build_dataset writes them). No variable
has a CF standard_name: the table has none for the quantities of a non-dimensionalised
granular flow (the compliance test of the published datasets allows only that absence).
"""

from __future__ import annotations

from importlib.metadata import version

from granwaves.contract.records import FileSpec
from granwaves.contract.records import attribute as _attr

CONVENTIONS = "CF-1.10, ACDD-1.3"
#: The datasets' `references` (CF): where the project, its data and its method are described.
REFERENCES = ("granwaves: docs/results.md (the published datasets: how to open, redraw and "
              "reproduce them), docs/workflow.md, docs/model.md; after M. Trulsson, "
              "M. Bouzid, P. Claudin and B. Andreotti, \"Dynamical compressibility of dense "
              "granular shear flows\"")
PROJECT = "granwaves: dynamical compressibility of dense granular shear flows, reproduced"
KEYWORDS = ("granular materials, dense granular flow, shear flow, discrete element method, "
            "compressibility, sound waves, dispersion relation, rheology, mu(I) rheology, "
            "continuum model, numerical simulation")
LICENSE = "MIT"
CREATOR = "the granwaves contributors"

DISCOVERY = (
    _attr("title", "", "a short title of the dataset", "the project and the file's spec"),
    _attr("summary", "", "what the dataset holds", "the file's spec (docs/run-file.md)"),
    _attr("keywords", "", "comma-separated keywords", KEYWORDS),
    _attr("license", "", "licence of the data", f"the project's ({LICENSE})"),
    _attr("creator_name", "", "who made the data", CREATOR),
    _attr("creator_type", "", "the kind of creator", "group"),
    _attr("project", "", "the project the data belongs to", PROJECT),
    _attr("product_version", "", "version of the package that made the file",
          "importlib.metadata.version(\"granwaves\")"),
    _attr("date_created", "", "creation time (UTC, ISO 8601)", "the same as `created`"),
    _attr("processing_level", "", "how far the data is processed",
          "derived from simulations: DEM runs reduced over runs and conditions, or the "
          "continuum model at the fitted rheology"),
    _attr("id", "", "identifier of the dataset", "granwaves/<file name>"),
    _attr("naming_authority", "", "who names the datasets", "granwaves"),
)


def product_version() -> str:
    """The installed package's version (pyproject.toml's)."""
    return version("granwaves")


def discovery_attrs(spec: FileSpec, created: str) -> dict[str, str]:
    """The ACDD attributes of a dataset of `spec`, created at `created` (ISO 8601)."""
    return {"title": f"granwaves {spec.title}: {spec.intro.partition('. ')[0].rstrip('.')}",
            "summary": f"{spec.intro} Simulated data: 2D discrete-element simulations of a "
                       "dense granular Couette flow and the continuum model of the paper "
                       "\"Dynamical compressibility of dense granular shear flows\" (Trulsson, "
                       "Bouzid, Claudin, Andreotti), in code units rho = d = 1.",
            "keywords": KEYWORDS, "license": LICENSE, "creator_name": CREATOR,
            "creator_type": "group", "project": PROJECT, "product_version": product_version(),
            "date_created": created,
            "processing_level": "derived from simulations (runs reduced to datasets)",
            "id": f"granwaves/{spec.title}", "naming_authority": "granwaves"}
