"""The paper's three figures, drawn from the cached datasets only (docs/workflow.md).

Each module has `draw(datasets, pdf, png, dpi, phi)`: `datasets` maps a dataset name
(spontaneous, forced, rheology, continuum, signals) to an xarray Dataset. `common` holds the
saving (PDF + PNG with the parameters in the file metadata) shared by all three.
"""
