"""Compiled kernels (numba): forward kinematics, point Jacobians, linear and dual-quaternion skinning,
the IK's two-bone step.

Importing this package does not import numba; :func:`fk_module` and :func:`skinning_module` do,
the first time a kernel is needed (``import kinematics`` stays light). Each kernel is one generic
function over plain arrays (the tree is data, see :func:`kinematics.fk.pack_plan`), compiled once
per machine and cached on disk by numba (``cache=True``: next to the source when that folder is
writable, else in numba's per-user cache, ``NUMBA_CACHE_DIR`` to choose). A first compile takes
several seconds; when it takes more than :data:`NOTICE_AFTER` seconds one line says so on stderr.

Every kernel keeps a plain numpy twin that the tests use as the oracle: :class:`kinematics.fk.FKPlan`
for the kinematics, ``figures.skin``'s numpy paths for skinning,
:func:`kinematics.ik.analytic.two_bone_core` for the IK's two-bone step.
"""

from __future__ import annotations

import importlib
import os
import sys
import threading
import time

__all__ = ["fk_module", "skinning_module", "ik_module", "split_range", "n_threads", "NOTICE_AFTER", "compile_log"]

#: seconds a first call may take before the one-line "compiling" notice is printed
NOTICE_AFTER = 1.0

#: (module, what, seconds) for every first call that compiled or loaded kernels in this process
compile_log: list[tuple[str, str, float]] = []

_lock = threading.Lock()
_loaded: dict[str, object] = {}


def _notice() -> None:
    print("kinetoscope: compiling the numba kernels for this machine (once; later runs load them "
          "from the cache)...", file=sys.stderr, flush=True)


def _load(name: str, warm) -> object:
    """Import ``kinematics.kernels.<name>`` and run ``warm(module)``, which compiles (or loads from
    the cache) every kernel in it. If numba compiles and the whole takes longer than
    NOTICE_AFTER seconds, one line says so on stderr (loading from the cache prints nothing)."""
    mod = _loaded.get(name)
    if mod is not None:
        return mod
    with _lock:
        mod = _loaded.get(name)
        if mod is not None:
            return mod
        from numba.core import event

        compiling = threading.Event()

        class _Seen(event.Listener):  # numba fires "numba:compile" only on a real compile
            def on_start(self, ev):
                compiling.set()

            def on_end(self, ev):
                pass

        said = []

        def tick():
            if compiling.is_set():
                said.append(True)
                _notice()
            elif not done.is_set():
                timer2 = threading.Timer(0.25, tick)
                timer2.daemon = True
                timer2.start()

        done = threading.Event()
        timer = threading.Timer(NOTICE_AFTER, tick)
        timer.daemon = True
        t0 = time.perf_counter()
        with event.install_listener("numba:compile", _Seen()):
            timer.start()
            try:
                mod = importlib.import_module(f"{__name__}.{name}")
                warm(mod)
            finally:
                done.set()
                timer.cancel()
        what = "compiled" if compiling.is_set() else "loaded from the cache"
        compile_log.append((name, what, time.perf_counter() - t0))
        _loaded[name] = mod
        return mod


def _warm_fk(mod) -> None:
    import numpy as np

    from ..fk import compile_plan, pack_plan

    # the kernels have explicit signatures (compiled or loaded on import); one call each on a
    # two-joint tree with every op kind and a rest rotation checks they run
    rest = np.array([np.eye(3), [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]])
    specs = [[(0, False, (0.0, 0.0, 1.0))], [(1, False, (0.6, 0.8, 0.0)), (2, True, (1.0, 0.0, 0.0))]]
    P = pack_plan(compile_plan([-1, 0], np.array([[0.0, 0, 0], [0.1, 0, 0]]), rest, specs, 3))
    q = np.zeros(3)
    mod.fk(q, P, np.empty((2, 4, 4, 1)))
    mod.fk(np.zeros(3 * mod.SOA_MIN), P, np.empty((2, 4, 4, mod.SOA_MIN)))
    mod.jacobians(q, P, np.zeros((1, 4)), np.empty((1, 1, 6, 3)))
    mod.fk_axes(q, P, np.empty((2, 4, 4, 1)), np.empty((1, 3, 6)))


def fk_module():
    """The compiled FK / Jacobian module (:mod:`kinematics.kernels._fk`), compiled or loaded once."""
    return _load("_fk", _warm_fk)


def _warm_skin(mod) -> None:
    pass  # explicit signatures: compiled (or loaded) when the module is imported


def skinning_module():
    """The compiled skinning module (:mod:`kinematics.kernels._skin`), compiled or loaded once."""
    return _load("_skin", _warm_skin)


def _warm_ik(mod) -> None:
    import numpy as np

    # compile (or load) two_bone_seed for the argument types the IK passes: strided views of
    # fk_one's (n, 4, 4) frames, C arrays for the rest
    H = np.tile(np.eye(4), (3, 1, 1))
    LI = np.zeros(mod._LI_HEAD, dtype=np.int64)
    LI[1], LI[2], LI[7], LI[8], LI[9] = 1, 2, 0, 1, 2
    LF = np.zeros(mod._LF_HEAD)
    mod.two_bone_seed(H[:, :3, :3], H[:, :3, 3], np.zeros(4), LI, LF, np.zeros(3), np.zeros(3), 1.0,
                      np.empty(4))


def ik_module():
    """The compiled IK module (:mod:`kinematics.kernels._ik`: the analytic start's two-bone
    step), compiled or loaded once."""
    return _load("_ik", _warm_ik)


# -- splitting one call between threads (the kernels release the GIL) --------------------------

_pool = None
_pool_lock = threading.Lock()


def n_threads() -> int:
    """Threads a split call uses: the cores this process may run on (at most 8), or the
    ``KINETOSCOPE_THREADS`` environment variable (1 turns splitting off)."""
    env = os.environ.get("KINETOSCOPE_THREADS", "").strip()
    if env.isdigit() and int(env) >= 1:
        return int(env)
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # not Linux
        cores = os.cpu_count() or 1
    return max(1, min(8, cores))


def split_range(fn, n: int, work: float, min_work: float = 2.0e5) -> None:
    """Run ``fn(a, b)`` over ``[0, n)`` cut into one contiguous range per thread.

    ``fn`` must release the GIL (a ``nogil`` kernel) and write disjoint outputs per range, so
    the result does not depend on the split. Below ``min_work`` (same units as ``work``, e.g.
    vertex-frames) or with one thread, one call on the whole range: starting threads costs tens
    of microseconds. The first range runs on the calling thread.
    """
    k = min(n_threads(), n)
    if k <= 1 or work < min_work:
        fn(0, n)
        return
    global _pool
    if _pool is None:
        with _pool_lock:
            if _pool is None:
                from concurrent.futures import ThreadPoolExecutor

                _pool = ThreadPoolExecutor(max_workers=7, thread_name_prefix="kinetoscope-kernel")
    cuts = [n * i // k for i in range(k + 1)]
    futures = [_pool.submit(fn, cuts[i], cuts[i + 1]) for i in range(1, k)]
    try:
        fn(cuts[0], cuts[1])
    finally:
        for fu in futures:
            fu.result()  # re-raises a worker's exception
