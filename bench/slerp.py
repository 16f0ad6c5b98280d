"""1,000,000 slerps: kinematics.rotations.slerp against scipy.spatial.transform.Slerp.

The same work for both: N + 1 random key rotations at times 0, 1, ..., N and one query inside
each interval (time i + u_i), i.e. N slerps between consecutive keys. scipy's ``Slerp`` is built
from the key sequence (it precomputes the relative rotation vectors) and then evaluated; ours is
one vectorised call on the key pairs. Both results are checked to be the same rotations.

Run: ``python bench/slerp.py [--n 1000000] [--repeat 3]``. The last stdout line is one JSON
object; ``speedup_ratio_vs_scipy`` is scipy's build+evaluate time over ours (best of repeats).
"""

from __future__ import annotations

import argparse
import json
import platform
import time

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from kinematics.rotations import from_scipy, quat_angle, slerp


def best_of_interleaved(fns, repeat):
    """Best time of each function, running them in turn in every repeat.

    Interleaving keeps a change in machine load (2 shared cores) from favouring one side.
    """
    best = [np.inf] * len(fns)
    outs = [None] * len(fns)
    for _ in range(repeat):
        for i, fn in enumerate(fns):
            t0 = time.perf_counter()
            outs[i] = fn()
            best[i] = min(best[i], time.perf_counter() - t0)
    return best, outs


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1_000_000, help="number of slerps")
    ap.add_argument("--repeat", type=int, default=3, help="repeats (best time is kept)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)

    rng = np.random.default_rng(args.seed)
    n = args.n
    keys = rng.normal(size=(n + 1, 4))
    keys /= np.linalg.norm(keys, axis=-1, keepdims=True)
    u = rng.uniform(0.0, 1.0, size=n)
    key_times = np.arange(n + 1, dtype=np.float64)
    query = key_times[:-1] + u
    keys_scipy = Rotation.from_quat(keys[:, [1, 2, 3, 0]])  # conversion not timed for either side

    interp = Slerp(key_times, keys_scipy)
    (t_ours, t_scipy, t_scipy_eval), (ours, ref, _) = best_of_interleaved(
        [
            lambda: slerp(keys[:-1], keys[1:], u),
            lambda: Slerp(key_times, keys_scipy)(query),  # build + evaluate
            lambda: interp(query),  # evaluate only
        ],
        args.repeat,
    )

    err = float(np.max(quat_angle(ours, from_scipy(ref))))
    print(f"slerps: {n:,}  (best of {args.repeat})")
    print(f"ours  kinematics.rotations.slerp : {t_ours * 1e3:9.1f} ms  ({t_ours / n * 1e9:6.1f} ns/slerp)")
    print(f"scipy Slerp build + evaluate     : {t_scipy * 1e3:9.1f} ms")
    print(f"scipy Slerp evaluate only        : {t_scipy_eval * 1e3:9.1f} ms")
    print(f"max angular difference           : {err:.3g} rad")
    result = {
        "benchmark": "slerp",
        "n_slerps": n,
        "ours_s": round(t_ours, 6),
        "scipy_build_eval_s": round(t_scipy, 6),
        "scipy_eval_s": round(t_scipy_eval, 6),
        "speedup_ratio_vs_scipy": round(t_scipy / t_ours, 3),
        "speedup_ratio_vs_scipy_eval_only": round(t_scipy_eval / t_ours, 3),
        "max_angle_difference_rad": err,
        "python": platform.python_version(),
        "numpy": np.__version__,
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
