"""Benchmark: fastcable's batched elastic catenary against MoorPy's catenary.

Builds ``--n`` random FAST-like cables (span 15-22 m, height 5-12 m,
EA = 8.04e6 N, w = 5.05 N/m, l0 = chord * (1 + 1e-4 .. 5e-2), log-uniform;
seeded), times ``fc.catenary_forces`` on the whole batch (median of
``--repeats`` runs) and MoorPy's ``catenary`` (a Python loop, one call per
cable) on the first ``--moorpy-n`` cases, checks that both agree there, and
prints per-cable times and their ratio.

    python benches/bench_catenary.py                       # n = 1e6, MoorPy on 2000
    python benches/bench_catenary.py --also-single-thread  # + fastcable with RAYON_NUM_THREADS=1

fastcable runs its batches on rayon's thread pool: RAYON_NUM_THREADS sets its
size (default: one thread per CPU).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import statistics
import subprocess
import sys
import time

os.environ.setdefault("PYTHONBREAKPOINT", "0")  # MoorPy calls breakpoint() on some error paths
os.environ.setdefault("MPLBACKEND", "Agg")  # MoorPy imports matplotlib.pyplot

import fastcable as fc
import numpy as np

EA_FAST = 8.04e6  # N
W_FAST = 5.05  # N/m


def fast_cases(n: int, seed: int) -> tuple[np.ndarray, ...]:
    """n FAST-like cables: (span, height, l0, ea, w), each of shape (n,)."""
    rng = np.random.default_rng(seed)
    span = rng.uniform(15.0, 22.0, n)
    height = rng.uniform(5.0, 12.0, n)
    eps = 10 ** rng.uniform(-4.0, np.log10(5e-2), n)
    l0 = np.hypot(span, height) * (1.0 + eps)
    return span, height, l0, np.full(n, EA_FAST), np.full(n, W_FAST)


def time_fastcable(cases: tuple[np.ndarray, ...], repeats: int) -> tuple[float, list[float]]:
    """Median wall time (s) of one batched fc.catenary_forces call, and all the runs."""
    fc.catenary_forces(*(a[:1000] for a in cases))  # warm up the thread pool
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fc.catenary_forces(*cases)
        runs.append(time.perf_counter() - t0)
    return statistics.median(runs), runs


def moorpy_forces(cases, tol: float, repeats: int):
    """MoorPy's (H, V_A) for every case and its per-call time (s): the loop total over
    the count, median over ``repeats`` loops."""
    from moorpy.Catenary import catenary

    span, height, l0, ea, w = (a.tolist() for a in cases)  # Python floats, as a user would pass
    n = len(span)
    out = np.full((n, 2), np.nan)
    failed = 0
    totals = []
    for r in range(repeats):
        with contextlib.redirect_stdout(io.StringIO()):  # MoorPy prints on failures
            t0 = time.perf_counter()
            for i in range(n):
                try:
                    f_ah, f_av, _, _, info = catenary(
                        span[i], height[i], l0[i], ea[i], w[i], CB=-1e6, Tol=tol, MaxIter=200
                    )
                except Exception:
                    if r == 0:
                        failed += 1
                    continue
                if r == 0 and info["ProfileType"] == 1:
                    out[i] = f_ah, f_av
            totals.append(time.perf_counter() - t0)
    return out, statistics.median(totals) / n, failed


def agreement(cases, ours, ref, tol: float) -> dict[str, float]:
    """How MoorPy's forces compare with ours (see tests/test_cable.py for the tolerance)."""
    span, height, l0, ea, w = cases
    ok = ~np.isnan(ref[:, 0])
    H, V_A = ours[0][ok], ours[1][ok]
    s_mp, h_mp = fc.catenary_shape(ref[ok, 0], ref[ok, 1], l0[ok], ea[ok], w[ok])
    closure = np.hypot(s_mp - span[ok], h_mp - height[ok])
    # stiffness ||K||: the inverse of the compliance d(L, h)/d(H, V_A), central differences
    T = np.maximum(np.hypot(H, V_A), np.hypot(H, V_A + w[ok] * l0[ok]))
    dH, dV = 1e-5 * H, 1e-5 * T
    args = (l0[ok], ea[ok], w[ok])
    sp, hp = fc.catenary_shape(H + dH, V_A, *args)
    sm, hm = fc.catenary_shape(H - dH, V_A, *args)
    c0 = np.stack([(sp - sm) / (2 * dH), (hp - hm) / (2 * dH)], -1)
    sp, hp = fc.catenary_shape(H, V_A + dV, *args)
    sm, hm = fc.catenary_shape(H, V_A - dV, *args)
    c1 = np.stack([(sp - sm) / (2 * dV), (hp - hm) / (2 * dV)], -1)
    k = np.linalg.norm(np.linalg.inv(np.stack([c0, c1], -1)), ord=2, axis=(-2, -1))
    err = np.hypot(H - ref[ok, 0], V_A - ref[ok, 1])
    f = np.hypot(H, V_A)
    atol = 2 * k * 10 * tol + 1e-12 * f
    return {
        "compared": int(ok.sum()),
        "max_rel_diff": float(np.max(err / f)),
        "max_closure": float(closure.max()),
        "max_err_over_tol": float(np.max(err / atol)),
        "agree": bool(closure.max() <= 10 * tol and np.all(err <= atol)),
    }


def thread_info() -> str:
    cpus = os.cpu_count()
    try:
        avail = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        avail = cpus
    rayon = os.environ.get("RAYON_NUM_THREADS")
    used = rayon if rayon else f"{avail} (rayon default: one per available CPU)"
    return f"os.cpu_count() = {cpus}, available = {avail}, RAYON_NUM_THREADS = {rayon!r} -> {used}"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--n", type=int, default=1_000_000, help="cables in the fastcable batch")
    p.add_argument("--moorpy-n", type=int, default=2000, help="first cases also run through MoorPy")
    p.add_argument("--repeats", type=int, default=5, help="fastcable runs (median)")
    p.add_argument("--moorpy-repeats", type=int, default=3, help="MoorPy loops (median)")
    p.add_argument("--moorpy-tol", type=float, default=1e-10, help="MoorPy's Tol (m)")
    p.add_argument("--seed", type=int, default=2024)
    p.add_argument(
        "--also-single-thread",
        action="store_true",
        help="also time fastcable with RAYON_NUM_THREADS=1 (in a subprocess)",
    )
    p.add_argument("--fastcable-only", action="store_true", help=argparse.SUPPRESS)
    a = p.parse_args(argv)

    cases = fast_cases(a.n, a.seed)
    t_fc, runs = time_fastcable(cases, a.repeats)
    if a.fastcable_only:  # the single-thread child: report and stop
        print(json.dumps({"median_s": t_fc, "runs_s": runs, "n": a.n}))
        return 0

    print(f"fastcable {fc.__version__}; threads: {thread_info()}")
    print(
        f"cases: {a.n} FAST-like cables (span 15-22 m, height 5-12 m, EA {EA_FAST:g} N, "
        f"w {W_FAST} N/m, l0 = chord (1 + 1e-4..5e-2)), seed {a.seed}"
    )
    print(
        f"fastcable.catenary_forces, whole batch: median {t_fc * 1e3:.1f} ms of "
        f"{a.repeats} runs ({', '.join(f'{r * 1e3:.1f}' for r in runs)} ms)"
    )
    rows = [("fastcable (batch, rayon)", t_fc / a.n)]

    if a.also_single_thread:
        env = dict(os.environ, RAYON_NUM_THREADS="1")
        cmd = [sys.executable, os.path.abspath(__file__), "--fastcable-only"]
        cmd += ["--n", str(a.n), "--repeats", str(a.repeats), "--seed", str(a.seed)]
        res = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
        single = json.loads(res.stdout.strip().splitlines()[-1])
        print(f"fastcable with RAYON_NUM_THREADS=1: median {single['median_s'] * 1e3:.1f} ms")
        rows.append(("fastcable (batch, 1 thread)", single["median_s"] / a.n))

    m = min(a.moorpy_n, a.n)
    sub = tuple(x[:m] for x in cases)
    ref, t_mp, failed = moorpy_forces(sub, a.moorpy_tol, a.moorpy_repeats)
    ours = fc.catenary_forces(*sub)
    agr = agreement(sub, ours, ref, a.moorpy_tol)
    print(
        f"MoorPy catenary (CB=-1e6, Tol={a.moorpy_tol:g} m), Python loop over {m} cases: "
        f"{t_mp * m:.2f} s per loop (median of {a.moorpy_repeats}); "
        f"{failed} raised, {m - failed - agr['compared']} not ProfileType 1"
    )
    print(
        f"agreement on {agr['compared']} cases: max |dF|/|F| = {agr['max_rel_diff']:.2e}, "
        f"MoorPy closure through fc.catenary_shape <= {agr['max_closure']:.2e} m, "
        f"max err / tolerance = {agr['max_err_over_tol']:.3f} -> "
        f"{'AGREE' if agr['agree'] else 'DISAGREE'}"
    )
    rows.append(("MoorPy (Python loop)", t_mp))

    print()
    print(f"{'solver':<30}{'per cable':>14}{'MoorPy / this':>16}")
    for name, t in rows:
        print(f"{name:<30}{t * 1e9:>11.1f} ns{t_mp / t:>15.0f}x")
    return 0 if agr["agree"] else 1


if __name__ == "__main__":
    sys.exit(main())
