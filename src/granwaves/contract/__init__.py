"""The contract between the stages, declared once: what each file holds and the rules every
reader applies. One spec per file the stages exchange (the run file, the analysis file, the
six datasets), with each variable's name, dimensions, units and long name and each global
attribute; the one builder every writer goes through, the checker and the renderer of
docs/run-file.md, apart from the specs; and the replica policy.

- records.py: Entry, Section, FileSpec, the estimator records;
- units.py: one unit expression per quantity, and how a file writes it (UDUNITS);
- estimators.py: the omega* estimators and the spectrum estimates;
- run_file.py, analysis_file.py, spontaneous.py, forced.py, rheology.py, continuum.py,
  signals.py, dispersion.py: the specs (common.py: what the datasets share; discovery.py:
  their ACDD metadata); catalogue.py: every spec by file;
- build.py: the builder; check.py: the checker; render.py: docs/run-file.md;
- replicas.py: whether a run is stationary and which replicas a condition pools.

Pure Python: importing a spec imports neither numba nor xarray (the builder imports xarray
when called).
"""
