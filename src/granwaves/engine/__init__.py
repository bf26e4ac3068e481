"""The DEM engine: the paper's 2D Couette cell (docs/model.md, "Model"; docs/engine.md),
stepped by numba kernels.

numba's on-disk cache (`cache=True`) checks only the source file of each cached function, so
a kernel that compiles in functions from other files (the step loop calls the contact,
neighbour and measurement kernels) would go on running stale code after those files change.
The cache therefore lives in a folder named by a hash of every source the engine imports
(the import closure of engine.run, read by granwaves.import_graph: kernels and the module
constants they compile in): an edit to any of them starts a fresh cache. The base folder is
$NUMBA_CACHE_DIR, else the user cache.
"""

import hashlib
import os
from pathlib import Path

import numba

from granwaves.import_graph import closure, modules

#: The module that runs the engine: what it imports is what the kernels can compile in.
ENGINE_ENTRY = "granwaves.engine.run"


def _kernel_cache_dir() -> Path:
    files = modules()
    digest = hashlib.sha256()
    for module in sorted(closure([ENGINE_ENTRY])):
        digest.update(module.encode() + files[module].read_bytes())
    base = os.environ.get("NUMBA_CACHE_DIR") or Path(
        os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "granwaves" / "numba"
    return Path(base) / digest.hexdigest()[:16]


numba.config.CACHE_DIR = str(_kernel_cache_dir())
