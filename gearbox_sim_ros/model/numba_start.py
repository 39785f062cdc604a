"""numba's first compile or cache load, without importing all of scipy.linalg.

On the first compile or cache load of any function, numba installs its lowering
registries (``numba.core.cpu.CPUContext.load_additional_registries``). One of
them, ``numba.np.arraymath``, checks at import that a BLAS is there by importing
``scipy.linalg.cython_blas``, and that import runs the whole ``scipy.linalg``
package first: ~0.15 s with scipy 1.17, most of it its array-API layer walking
numpy's namespace (which imports ``numpy.testing`` and ``numpy.f2py``). Nothing
the node or ``simulate`` runs needs ``scipy.linalg``, and the kernels call no
BLAS, so that was ~15 % of the node's cached start (issue 14 item 3; measured
in ``benchmarks/startup.py``).

:func:`load_numba_registries` loads the one extension module the check needs,
``cython_blas``, under its own name, imports ``numba.np.arraymath`` (the check
passes, ~30 ms instead of ~175 ms), and takes the module out of ``sys.modules``
again, so that a later ``import scipy.linalg`` runs as always (it gets the same
extension module back, with its package attribute). numba itself is unchanged:
a function that does call BLAS still has numba import ``scipy.linalg`` when it
is compiled.
"""

from __future__ import annotations

import importlib.machinery
import importlib.util
import sys

BLAS_MODULE = "scipy.linalg.cython_blas"


def _blas_extension_spec() -> importlib.machinery.ModuleSpec | None:
    scipy = importlib.util.find_spec("scipy")  # finds the package without importing it
    if scipy is None or not scipy.submodule_search_locations:
        return None
    linalg = [f"{path}/linalg" for path in scipy.submodule_search_locations]
    found = importlib.machinery.PathFinder.find_spec("cython_blas", linalg)
    if found is None or found.origin is None:
        return None
    return importlib.util.spec_from_file_location(BLAS_MODULE, found.origin)


def load_numba_registries() -> None:
    """Import ``numba.np.arraymath`` without ``scipy.linalg``'s package init.

    A no-op once numba has imported it (any compile or cache load has). Where
    scipy's BLAS extension cannot be found this way, numba's own import runs.
    """
    if "numba.np.arraymath" in sys.modules or BLAS_MODULE in sys.modules:
        return
    spec = _blas_extension_spec()
    module = None
    if spec is not None and spec.loader is not None:
        module = importlib.util.module_from_spec(spec)
        sys.modules[BLAS_MODULE] = module
        try:
            spec.loader.exec_module(module)
        except Exception:  # noqa: BLE001 - only a shortcut: numba's own import then runs
            del sys.modules[BLAS_MODULE]
            module = None
    try:
        import numba.np.arraymath  # noqa: F401 - its BLAS check finds the module above
    finally:
        if module is not None and sys.modules.get(BLAS_MODULE) is module:
            if "scipy.linalg" not in sys.modules:
                del sys.modules[BLAS_MODULE]
