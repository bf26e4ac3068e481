# Job environment for `--sdm conda` (clusters): the package from this checkout.
channels:
  - conda-forge
dependencies:
  - python >=3.11
  - pip
  - pip:
      - -e ../..
