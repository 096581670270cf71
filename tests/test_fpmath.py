"""The pinned elementary functions and small linear algebra (ergimit.fpmath): accurate against 40-digit
references, and the same bits whatever the C library's variants, the compile target and the state of numba's cache."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import mpmath
import numpy as np
import pytest

from ergimit import fpmath as fp

ROOT = Path(__file__).resolve().parents[1]
mpmath.mp.dps = 40


def _ulps(got, ref):
    ref = np.asarray(ref, float)
    return np.max(np.abs(np.asarray(got) - ref) / np.spacing(np.maximum(np.abs(ref), np.finfo(float).tiny)))


@pytest.mark.parametrize("name, fn, ref, lo, hi", [
    ("cos", fp.cos_array, mpmath.cos, -50.0, 50.0),
    ("sin", fp.sin_array, mpmath.sin, -50.0, 50.0),
    ("exp", fp.exp_array, mpmath.exp, -700.0, 700.0),
])
def test_elementary_functions_are_within_one_ulp(name, fn, ref, lo, hi):
    rng = np.random.default_rng(1)
    x = np.concatenate([rng.uniform(lo, hi, 2000), rng.uniform(-1e-3, 1e-3, 200), [0.0, np.pi / 4, np.pi / 2, np.pi]])
    exact = [float(ref(mpmath.mpf(float(v)))) for v in x]
    assert _ulps(fn(x), exact) <= 1.0


def test_log_tanh_and_power_are_accurate():
    rng = np.random.default_rng(2)
    x = np.exp(rng.uniform(-700.0, 700.0, 1000))
    assert _ulps(fp.log_array(x), [float(mpmath.log(mpmath.mpf(float(v)))) for v in x]) <= 1.0
    t = rng.uniform(-4.0, 4.0, 1000)
    assert _ulps([fp.tanh(v) for v in t], [float(mpmath.tanh(mpmath.mpf(float(v)))) for v in t]) <= 2.0
    b = rng.uniform(0.01, 3.0, 500)
    assert all(fp.power(v, 2.0) == v * v for v in b)
    assert all(fp.power(v, 1.0) == v for v in b)
    assert _ulps([fp.power(v, 0.5) for v in b], np.sqrt(b)) <= 2.0


def test_special_values():
    assert np.isnan(fp.cos(np.nan)) and np.isnan(fp.sin(np.inf))
    assert fp.exp(1000.0) == np.inf and fp.exp(-1000.0) == 0.0 and np.isnan(fp.exp(np.nan))
    assert fp.log(0.0) == -np.inf and np.isnan(fp.log(-1.0)) and fp.log(1.0) == 0.0
    assert fp.tanh(50.0) == 1.0 and fp.tanh(-50.0) == -1.0 and fp.tanh(0.0) == 0.0


def test_small_linear_algebra_matches_lapack_to_rounding():
    rng = np.random.default_rng(3)
    a = rng.standard_normal((5, 5)) + 5 * np.eye(5)
    b = rng.standard_normal(5)
    np.testing.assert_allclose(fp.solve(a, b), np.linalg.solve(a, b), rtol=1e-12)
    np.testing.assert_allclose(fp.matmul(a, a.T.copy()), a @ a.T, rtol=1e-13)
    jac = rng.standard_normal((6, 7))
    e = rng.standard_normal(6)
    np.testing.assert_allclose(fp.min_norm_step(jac, e), np.linalg.lstsq(jac, e, rcond=None)[0], rtol=1e-8, atol=1e-10)


def test_expert_lqr_gain_matches_the_riccati_solution():
    from scipy.linalg import expm, solve_discrete_are

    from ergimit.study.expert import LQR_Q, LQR_R, lqr_gains
    from ergimit.systems import load_plant

    plant = load_plant()
    a, b, inv_l = plant.params
    cont = np.zeros((5, 5))
    cont[0, 1], cont[1, 0], cont[1, 1], cont[1, 4], cont[2, 3], cont[3, 4] = 1.0, a, -b, -inv_l, 1.0, 1.0
    disc = expm(cont / plant.sample_rate)
    ad, bd = disc[:4, :4], disc[:4, 4:]
    p = solve_discrete_are(ad, bd, np.diag(LQR_Q), np.array([[LQR_R]]))
    reference = np.linalg.solve(LQR_R + bd.T @ p @ bd, bd.T @ p @ ad).ravel()
    np.testing.assert_allclose(lqr_gains(plant), reference, rtol=1e-9)


_RUN = """
import hashlib, sys
import numpy as np
from ergimit.control.sac import reconstruct
from ergimit.definitions import upright
from ergimit.spectral import Basis
from ergimit.systems import load_plant
traj = reconstruct(upright(), load_plant(), 4.0, seed=1).trajectory
b = Basis((-1.0, -2.0), (1.0, 2.0), 6)
rows = np.random.default_rng(0).uniform(-1, 1, (50, 2)) * [1, 2]
c = b.c_k(np.linspace(0, 1, 50), rows)
print(hashlib.sha256(traj.states.tobytes() + c.tobytes() + b.Lambda_k.tobytes()).hexdigest())
"""


# glibc's non-FMA variants of its maths functions and NumPy without its AVX2 loops: what an older CPU gets
_NO_FMA = {"GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA", "NPY_DISABLE_CPU_FEATURES": "X86_V3"}


def _fingerprint(env_extra: dict, cache: Path | None) -> str:
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    env.update(env_extra, PYTHONPATH=str(ROOT))
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = str(cache)
    out = subprocess.run([sys.executable, "-c", _RUN], cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    return out.stdout.strip().splitlines()[-1]


@pytest.mark.slow
def test_same_bits_without_fma_libm_or_avx2_loops_cold_and_warm(tmp_path):
    """A reconstruction and a learned c_k: as the package runs by default, and compiled for the generic
    x86-64 target from an empty cache with glibc's and NumPy's non-FMA, non-AVX2 code, and again from the
    cache that filled; all three byte-identical. (The SLURM step of CI runs the whole small study compiled
    for this CPU from an empty cache against a run from the warm generic cache.)"""
    generic = tmp_path / "generic"
    prints = {
        "the package's default (its own cache)": _fingerprint({}, None),
        "generic, cold, no FMA libm": _fingerprint({"NUMBA_CPU_NAME": "generic", **_NO_FMA}, generic),
        "generic, warm": _fingerprint({"NUMBA_CPU_NAME": "generic"}, generic),
    }
    assert len(set(prints.values())) == 1, prints


def test_the_published_checksums_name_the_tables_of_both_runs():
    """Both published files parse, and list the tables the runs write (the default one with the replicate)."""
    from ergimit.study.checksums import published

    for name in ("default", "small"):
        sums = published(name)
        for table in ("metrics.csv", "stats/comparisons.csv", "stats/noninferiority.csv", "stats/baselines.csv",
                      "replicate/metrics.csv", "arm/metrics.csv", "selection/expert/selection.csv"):
            assert table in sums, (name, table)
    assert sum(rel.startswith("selection/S") for rel in published("default")) == 24
