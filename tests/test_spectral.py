"""The spectral representation: h_k oracles, orthonormality, metric, c_k and densities."""

import numpy as np
import pytest

from ergimit.spectral import Basis, ergodic_metric


def test_h_k_oracle_values():
    """h_k in closed form (docs/method.md §1) against values worked out by hand."""
    assert Basis((0,), (2 * np.pi,), 1).h_k[1] == pytest.approx(1.77245, abs=1e-5)
    b = Basis((0, 0), (2 * np.pi, 10), 3)
    ks = [tuple(k) for k in b.k]
    assert b.h_k[ks.index((0, 0))] == pytest.approx(7.92665, abs=1e-5)
    assert b.h_k[ks.index((1, 3))] == pytest.approx(3.96333, abs=1e-5)


@pytest.mark.parametrize("lo,hi,K", [((-1.0,), (2.0,), 7), ((-np.pi, -10), (np.pi, 10), 5),
                                      ((0, 0, 0), (1, 2, 3), 3), ((0, 0, 0, 0), (1, 1, 2, 1), 2)])
def test_basis_is_orthonormal_by_quadrature(lo, hi, K):
    b = Basis(lo, hi, K)
    grid, cell = b.quadrature_grid(points_per_dim=24 if b.n < 4 else 12)
    F = b.F_k(grid)
    gram = cell * F.T @ F
    assert np.abs(gram - np.eye(len(gram))).max() < 1e-6


def test_lambda_k_uses_sobolev_exponent():
    b = Basis((0, 0), (1, 1), 2)
    ks = [tuple(k) for k in b.k]
    assert b.Lambda_k[ks.index((1, 2))] == pytest.approx((1 + 5) ** -1.5)
    b3 = Basis((0, 0, 0), (1, 1, 1), 1)
    assert b3.Lambda_k[-1] == pytest.approx((1 + 3) ** -2.0)


def test_metric_zero_for_identical_and_positive_otherwise():
    b = Basis((0, 0), (1, 1), 4)
    rng = np.random.default_rng(0)
    c = rng.normal(size=len(b.h_k))
    assert ergodic_metric(c, c, b.Lambda_k) == 0.0
    assert ergodic_metric(c, c + 1e-3 * rng.normal(size=c.size), b.Lambda_k) > 0.0
    batch = np.stack([c, c + 0.1])
    assert ergodic_metric(batch, c, b.Lambda_k).shape == (2,)


def test_c_0_is_one_over_h_0_and_timestamps_matter():
    b = Basis((0,), (1,), 3)
    t = np.array([0.0, 0.1, 0.2, 1.0])             # uneven steps
    x = np.array([[0.1], [0.1], [0.9], [0.9]])
    c = b.c_k(t, x)
    assert c[0] == pytest.approx(1 / b.h_k[0])
    # 0.15 s near 0.1 (trapezoid), 0.85 s near 0.9: the density follows time, not sample count
    axes, dens = b.density_grid(c, 200)
    assert dens[np.argmin(abs(axes[0] - 0.9))] > dens[np.argmin(abs(axes[0] - 0.1))]


def test_long_uniform_random_walk_reconstructs_the_uniform_density():
    b = Basis((0, 0), (1, 1), 5)
    rng = np.random.default_rng(1)
    steps = rng.normal(scale=0.05, size=(400_000, 2))
    x = np.cumsum(steps, axis=0) % 2.0
    x = np.where(x > 1.0, 2.0 - x, x)                # reflecting walk on the unit square
    c = b.c_k(np.arange(len(x)) * 0.01, x)
    assert ergodic_metric(c, b.uniform_phi_k(), b.Lambda_k) < 1e-3
    _, dens = b.density_grid(c, 20)
    assert np.abs(dens - 1.0).max() < 0.25


def test_density_from_one_trajectory_puts_mass_where_it_spent_time():
    b = Basis((0, 0), (1, 1), 8)
    t = np.linspace(0, 10, 1001)
    x = np.column_stack([0.25 + 0.05 * np.cos(t), 0.7 + 0.05 * np.sin(t)])
    axes, dens = b.density_grid(b.c_k(t, x), 50)
    i, j = np.unravel_index(np.argmax(dens), dens.shape)
    assert abs(axes[0][i] - 0.25) < 0.08 and abs(axes[1][j] - 0.7) < 0.08


def test_phi_k_from_density_round_trips():
    b = Basis((-1, -1), (1, 1), 6)
    dens = lambda p: np.exp(-np.sum(p**2, 1) / 0.2)
    phi = b.phi_k_from_density(dens)
    grid, cell = b.quadrature_grid(64)
    mass = cell * dens(grid).sum()
    assert phi[0] * b.h_k[0] == pytest.approx(mass, rel=1e-9)


def test_points_outside_the_box_count_at_its_boundary():
    b = Basis((0,), (1,), 3)
    assert np.allclose(b.F_k([[1.7]]), b.F_k([[1.0]]))
    assert np.allclose(b.grad_F_k([[1.7]]), 0.0)


def test_grad_F_k_matches_finite_differences():
    b = Basis((-np.pi, -10), (np.pi, 10), 4)
    x = np.array([[0.3, 2.0], [-2.0, -7.0]])
    g = b.grad_F_k(x)
    h = 1e-6
    for d in range(2):
        e = np.zeros(2)
        e[d] = h
        fd = (b.F_k(x + e) - b.F_k(x - e)) / (2 * h)
        assert np.allclose(g[:, :, d], fd, atol=1e-6)


@pytest.mark.parametrize("lo,hi,periodic", [((-np.pi, -10), (np.pi, 10), (True, False)),
                                            ((0.0, -1.0, 2.0), (1.0, 1.0, 3.0), (False, False, False))])
def test_compiled_basis_kernels_match_the_numpy_basis(lo, hi, periodic):
    """The compiled tables, value, gradient and Hessian (2-D fast path and the general path) against Basis."""
    from ergimit.control import basis as kb
    from ergimit.control.sac import per_dimension_inv_h

    b = Basis(lo, hi, 3)
    n, K1, M = b.n, b.K + 1, b.k.shape[0]
    rng = np.random.default_rng(3)
    w = rng.normal(size=M)
    arrays = (np.arange(n, dtype=np.int64), np.asarray(lo, float), b.L.copy(), np.array(periodic),
              per_dimension_inv_h(b))
    lo_a, hi_a = np.asarray(lo, float), np.asarray(hi, float)
    for _ in range(3):
        x = lo_a + (hi_a - lo_a) * rng.uniform(0.1, 0.9, size=n)
        z, dz, cos_t, dsin_t, d2_t = np.empty(n), np.empty(n), np.empty((n, K1)), np.empty((n, K1)), np.empty((n, K1))
        kb.tables(x, *arrays, z, dz, cos_t, dsin_t)
        kb.second_derivative_table(cos_t, dz, d2_t)
        work, acc, g, g2, H = np.empty(M), np.zeros(M), np.empty(n), np.empty(n), np.empty((n, n))
        kb.accumulate_F(cos_t, 2.0, work, acc)
        assert np.allclose(acc, 2.0 * b.F_k(x[None])[0], rtol=1e-12, atol=1e-14)
        cos_only, acc2 = np.empty((n, K1)), np.zeros(M)
        kb.cos_table(x, *arrays, cos_only)
        kb.add_F(cos_only, 2.0, acc2)
        assert np.allclose(cos_only, cos_t, rtol=1e-14) and np.allclose(acc2, acc, rtol=1e-12, atol=1e-14)
        v = kb.gradient(w, cos_t, dsin_t, work, g)
        assert v == pytest.approx(float(b.F_k(x[None])[0] @ w), rel=1e-12)
        assert kb.value(w, cos_t, dsin_t, work) == pytest.approx(v, rel=1e-12)
        assert np.allclose(g, np.einsum("kd,k->d", b.grad_F_k(x[None])[0], w), rtol=1e-10)
        kb.gradient_and_hessian(w, cos_t, dsin_t, d2_t, work, g2, H)
        assert np.allclose(g2, g, rtol=1e-12)
        e = 1e-5
        fd = np.array([[(b.F_k((x + e * np.eye(n)[i] + e * np.eye(n)[j])[None])[0]
                         - b.F_k((x + e * np.eye(n)[i] - e * np.eye(n)[j])[None])[0]
                         - b.F_k((x - e * np.eye(n)[i] + e * np.eye(n)[j])[None])[0]
                         + b.F_k((x - e * np.eye(n)[i] - e * np.eye(n)[j])[None])[0]) @ w / (4 * e * e)
                        for j in range(n)] for i in range(n)])
        assert np.allclose(H, fd, rtol=1e-4, atol=1e-4 * np.abs(fd).max())
