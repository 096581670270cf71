"""The kernel representation: features against the kernel they stand for, the metric against a brute-force
double sum, the compiled features, gradients and curvature against finite differences, the controller's
adjoint and iLQR step with a kernel task, and the definition file."""

import json

import numpy as np
import pytest

from ergimit.control.records import Walls, limits_array
from ergimit.definitions import FeatureSpace, TaskDefinition, cartpole_features, learn
from ergimit.errors import InputError
from ergimit.kernel_ergodic import brute_force_metric, kernel_space, scott_bandwidth
from ergimit.systems import load_plant
from ergimit.trajectories import Trajectory

SPACE2 = FeatureSpace(("x", "y"), (0.0, 0.0), (1.0, 1.0), (False, False), 8)


def circle(cx, cy, r=0.1, T=20.0, n=401):
    t = np.linspace(0, T, n)
    xy = np.column_stack([cx + r * np.cos(t), cy + r * np.sin(t)])
    return Trajectory(t, xy, np.full((n, 0), np.nan), ("x", "y"), (), f"circle({cx},{cy})")


def swing(n=601, seed=0):
    """A cart-pole-like state record (theta wraps, theta_dot, x, x_dot) for the 2- and 4-feature spaces."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 10, n)
    X = np.column_stack([3.0 * np.sin(0.7 * t) + 0.1 * rng.normal(size=n), 4.0 * np.cos(0.9 * t),
                         2.0 * np.sin(0.3 * t), 0.6 * np.cos(0.3 * t)])
    return Trajectory(t, X, np.full((n, 1), np.nan), ("theta", "theta_dot", "x", "x_dot"), ("u",), f"swing{seed}")


@pytest.fixture(scope="module")
def cartpole4():
    plant = load_plant()
    from ergimit.definitions import state_features

    space = state_features(plant, ("theta", "theta_dot", "x", "x_dot"), 4)
    d = learn(space, [swing(seed=0)], [swing(seed=1)], representation="kernel", frequencies=64)
    return plant, d


def test_features_represent_their_sampled_kernel_exactly():
    b = kernel_space(cartpole_features(), swing().states[:, :2], 32, 3).basis
    rng = np.random.default_rng(0)
    x, y = rng.uniform(-3, 3, (20, 2)), rng.uniform(-3, 3, (20, 2))
    got = np.einsum("ij,ij->i", b.F_k(x), b.F_k(y))
    assert np.allclose(got, b.sampled_kernel(x - y), rtol=1e-10, atol=1e-12)


def test_metric_agrees_with_the_brute_force_kernel_double_sum():
    """Tolerance: |eps_rff - eps_exact| <= 0.05 eps_exact at m = 256 (Sobol-drawn lattice frequencies), and the
    features' own kernel (sampled_kernel) reproduces eps_rff to 1e-9 by the double sum."""
    demo_p, demo_n = circle(0.35, 0.4, 0.12, n=151), circle(0.7, 0.6, 0.08, n=101)
    d = learn(SPACE2, [demo_p], [demo_n], representation="kernel", frequencies=256, bandwidth=0.08)
    b = d.basis
    traj = circle(0.5, 0.5, 0.25, T=15.0, n=151)
    c = b.c_k(traj.t, traj.states)
    eps = float(np.sum((c - d.phi_k) ** 2))   # the squared distance of the embeddings (the metric / Lambda)

    def trap(t):
        w = np.zeros_like(t)
        w[:-1] += np.diff(t) / 2
        w[1:] += np.diff(t) / 2
        return w / (t[-1] - t[0])

    y = np.vstack([demo_p.states, demo_n.states])
    wy = np.concatenate([trap(demo_p.t) * 1.0 / 0.5, -0.5 * trap(demo_n.t) / 0.5])   # (P - gamma N)/(1 - gamma)
    exact = brute_force_metric(b, b.exact_kernel, traj.states, trap(traj.t), y, wy)
    sampled = brute_force_metric(b, b.sampled_kernel, traj.states, trap(traj.t), y, wy)
    assert sampled == pytest.approx(eps, rel=1e-9)
    assert abs(eps - exact) <= 0.05 * exact


def test_scott_bandwidth_rule_and_its_limits():
    x = np.random.default_rng(0).normal(0.5, 0.1, (1000, 2))
    s = scott_bandwidth(x, (0, 0), (1, 1))
    assert s == pytest.approx(np.std(x, axis=0, ddof=1) * 1000 ** (-1 / 6))
    assert np.all(scott_bandwidth(np.full((50, 2), 0.5), (0, 0), (1, 1)) == 1 / 40)   # floored


def test_uniform_embedding_is_the_box_average():
    b = kernel_space(SPACE2, circle(0.5, 0.5).states, 16, 0, bandwidth=0.1).basis
    g = (np.arange(400) + 0.5) / 400
    grid = np.stack(np.meshgrid(g, g, indexing="ij"), -1).reshape(-1, 2)
    assert np.allclose(b.uniform_phi_k(), b.F_k(grid).mean(axis=0), atol=5e-5)   # midpoint rule: ~(omega h)^2 / 24


def test_numpy_gradients_match_finite_differences(cartpole4):
    _, d = cartpole4
    b = d.basis
    x = np.array([[0.4, -1.0, 0.8, 0.2]])
    e = 1e-6
    fd = np.stack([(b.F_k(x + e * np.eye(4)[i]) - b.F_k(x - e * np.eye(4)[i]))[0] / (2 * e) for i in range(4)], 1)
    assert np.allclose(b.grad_F_k(x)[0], fd, rtol=1e-5, atol=1e-7)


def test_compiled_features_gradient_and_curvature(cartpole4):
    """Compiled psi equals the numpy features; gradient and Hessian of sum_r w_r psi_r and the Gauss-Newton
    block match finite differences; grad_hess adds dt*grad, psd(dt*Hess) + gn J^T J."""
    from ergimit.control import kernel_metric as km
    from ergimit.control.sac import make_task

    plant, d = cartpole4
    b = d.basis
    task = make_task(d, [0, 1, 2, 3])
    J1 = km.table_size(task.freq)
    n, M = 4, 2 * b.m
    w = np.random.default_rng(2).normal(size=M)

    def psi(x):
        out = np.empty(M)
        km.features(x, task.feat_idx, task.lo, task.L, task.periodic, task.dw, task.freq, task.kscale,
                    np.empty((n, J1)), np.empty((n, J1)), out)
        return out

    for x in (np.array([0.3, 1.2, 0.7, 0.1]), np.array([-2.0 + 2 * np.pi, -4.0, -3.0, 1.0])):
        p = psi(x)
        ref = b.F_k(np.array([[(x[0] + np.pi) % (2 * np.pi) - np.pi, *x[1:]]]))[0]
        assert np.allclose(p, ref, rtol=1e-9, atol=1e-12)
        g = np.empty(n)
        H = np.empty((n, n))
        v = km.gradient(w, p, task.omega, g)
        km.hessian(w, p, task.omega, H)
        assert v == pytest.approx(float(w @ p), rel=1e-12)
        e, E = 1e-4, np.eye(n)
        f = lambda y: float(w @ psi(y))   # noqa: E731
        fd_g = np.array([(f(x + e * E[i]) - f(x - e * E[i])) / (2 * e) for i in range(n)])
        fd_H = np.array([[(f(x + e * (E[i] + E[j])) - f(x + e * (E[i] - E[j])) - f(x - e * (E[i] - E[j]))
                           + f(x - e * (E[i] + E[j]))) / (4 * e * e) for j in range(n)] for i in range(n)])
        assert np.allclose(g, fd_g, rtol=1e-6, atol=1e-6 * np.abs(fd_g).max())
        assert np.allclose(H, fd_H, rtol=1e-4, atol=1e-4 * np.abs(fd_H).max())
        # Gauss-Newton: J^T J from finite-difference Jacobians of psi
        Jfd = np.stack([(psi(x + e * E[i]) - psi(x - e * E[i])) / (2 * e) for i in range(n)], 1)
        GN = np.zeros((n, n))
        km.gauss_newton(task.omega, task.kscale, 1.0, task.feat_idx, GN)
        assert np.allclose(GN, Jfd.T @ Jfd, rtol=1e-6)
        lx, lxx = np.zeros(4), np.zeros((4, 4))
        km.grad_hess(x, task.feat_idx, task.lo, task.L, task.periodic, task.dw, task.freq, task.omega, task.kscale, w,
                     0.5, 2.0,
                     lx, lxx, np.empty((n, J1)), np.empty((n, J1)), np.empty(M), np.empty(n), np.empty((n, n)),
                     np.empty((n, n)))
        ev, V = np.linalg.eigh(0.5 * fd_H)
        assert np.allclose(lx, 0.5 * fd_g, rtol=1e-6, atol=1e-6 * np.abs(fd_g).max())
        assert np.allclose(lxx, V @ np.diag(np.maximum(ev, 0)) @ V.T + 2.0 * GN, rtol=1e-3,
                           atol=1e-4 * np.abs(lxx).max())


def test_metric_hessian_in_one_sample_is_curvature_plus_gauss_newton(cartpole4):
    """d^2/dx_j^2 of q ||c - phi||^2, c = (t_p c_p + dt psi(x_j) + rest) / T: the two terms grad_hess adds."""
    from ergimit.control import kernel_metric as km
    from ergimit.control.sac import make_task

    _, d = cartpole4
    b = d.basis
    task = make_task(d, [0, 1, 2, 3])
    q, dt, T = 3.0, 0.05, 2.0
    rest = 0.3 * d.phi_k + 0.1
    x0 = np.array([0.2, 0.5, -0.4, 0.1])

    def eps(x):
        c = rest + dt * b.F_k(x[None])[0] / T
        return q * float(np.sum(b.Lambda_k * (c - d.phi_k) ** 2))

    e, E, n = 1e-4, np.eye(4), 4
    fd_H = np.array([[(eps(x0 + e * (E[i] + E[j])) - eps(x0 + e * (E[i] - E[j])) - eps(x0 - e * (E[i] - E[j]))
                       + eps(x0 - e * (E[i] + E[j]))) / (4 * e * e) for j in range(n)] for i in range(n)])
    c = rest + dt * b.F_k(x0[None])[0] / T
    w = 2 * q * b.Lambda_k * (c - d.phi_k) / T
    H, GN = np.empty((n, n)), np.zeros((n, n))
    km.hessian(w, b.F_k(x0[None])[0], task.omega, H)
    km.gauss_newton(task.omega, task.kscale, 2 * q * b.Lambda_k[0] * dt * dt / T ** 2, task.feat_idx, GN)
    assert np.allclose(dt * H + GN, fd_H, rtol=1e-3, atol=1e-3 * np.abs(fd_H).max())


@pytest.mark.parametrize("eta", [0.0, 0.3])
def test_adjoint_gives_the_gradient_of_the_kernel_cost(cartpole4, eta):
    """dJ/du_j from SAC's adjoint with a kernel task matches finite differences of the rollout cost."""
    from ergimit.control.sac import make_task

    plant, d = cartpole4
    loop = plant.kernels()
    M = 2 * d.basis.m
    N, dt, q, t_past = 240, 1 / 120, 1e3, 4.0
    spec = make_task(d, [0, 1, 2, 3], density_weight=eta)
    barrier = Walls(np.array([2]), np.array([-1.0]), np.array([1.0]), np.array([20.0]))
    lim = limits_array([(2, 3, -4.95, 4.95, 7.0, 20.0, 1.0)])
    R = np.array([0.01])
    c_past = d.basis.c_k(swing(seed=3).t, swing(seed=3).states)
    U = 2.0 * np.sin(3.0 * np.arange(N) * dt)[:, None]
    x0 = np.array([2.5, 1.0, 0.5, 0.3])

    def cost(U):
        X = np.empty((N + 1, 4)); X[0] = x0
        ckp = np.zeros((N + 1, M))
        J = loop.rollout_cost(plant.params, U, dt, lim, spec, barrier, c_past, t_past, q, R, 0, X, np.empty((N, 1)),
                              ckp, np.zeros(N + 1))
        return J, X, ckp

    J, X, ckp = cost(U)
    ck = (t_past * c_past + ckp[N]) / (t_past + N * dt)
    rho = np.empty((N + 1, 4))
    loop.adjoint(plant.params, X, U, dt, spec, ck, t_past, q, barrier, rho)
    for j in (24, 96, 192):
        dU = np.zeros_like(U); dU[j] = 1e-4
        fd = (cost(U + dU)[0] - cost(U - dU)[0]) / 2e-4
        h = plant.input_matrix(X[j])[:, 0]
        assert dt * (R[0] * U[j, 0] + h @ rho[j + 1]) == pytest.approx(fd, rel=0.03)


def test_ilqr_step_with_a_kernel_task_lowers_the_cost(cartpole4):
    from ergimit.control.sac import SACConfig, controller_record, make_task

    plant, d = cartpole4
    loop = plant.kernels()
    spec = make_task(d, [0, 1, 2, 3])
    lim = limits_array([(2, 3, -4.95, 4.95, 7.0, 20.0, 1.0)])
    barrier = Walls(np.array([2]), np.array([-1.5]), np.array([1.5]), np.array([5.0]))
    ctl = controller_record(SACConfig(R=0.01, ilqr_mu=1e-3), 1)
    R, N, dt, M = np.array([0.01]), 60, 1 / 30, 2 * d.basis.m
    c_past = d.basis.c_k(np.linspace(0, 5, 50), np.zeros((50, 4)))
    for x0 in (np.array([0.2, 0.3, 3.0, 0.5]), np.array([-0.1, -0.5, 0.0, -1.0])):
        U = np.zeros((N, 1))
        J0, J, ok = loop.ilqr_refine(plant.params, x0, U, dt, lim, spec, barrier, c_past, 5.0, 1e5, ctl,
                                     np.empty((N + 1, 4)), np.empty((N, 1)), np.empty((N + 1, M)), np.empty(N + 1),
                                     0.0, False)
        X = np.empty((N + 1, 4)); X[0] = x0
        again = loop.rollout_cost(plant.params, U, dt, lim, spec, barrier, c_past, 5.0, 1e5, R, 0, X,
                                  np.empty((N, 1)), np.zeros((N + 1, M)), np.zeros(N + 1))
        assert ok and J < J0
        assert again == pytest.approx(J, rel=1e-9)


def test_closed_loop_memory_is_the_trajectory_metric(cartpole4):
    """The run's epsilon after its last step is the kernel metric of the trajectory (rectangle rule on the
    plant rows, so within 2 % of the trapezoidal evaluation)."""
    from ergimit.control.sac import reconstruct
    from ergimit.evaluation import ergodic_metric_of

    plant, d = cartpole4
    run = reconstruct(d, plant, 3.0, seed=0)
    assert run.epsilon[-1] == pytest.approx(ergodic_metric_of(run.trajectory, d), rel=0.02)


def test_kernel_definition_file_round_trips_and_spectral_files_are_unchanged(tmp_path, cartpole4):
    _, d = cartpole4
    d.save(tmp_path / "k.json")
    back = TaskDefinition.load(tmp_path / "k.json")
    assert back.representation == "kernel"
    assert np.array_equal(back.phi_k, d.phi_k) and np.array_equal(back.basis.freq, d.basis.freq)
    assert np.array_equal(back.basis.sigma, d.basis.sigma) and back.basis.scale == d.basis.scale
    spec = json.loads((tmp_path / "k.json").read_text())
    assert spec["representation"] == "kernel" and len(spec["kernel"]["lattice"]) == 64
    s = learn(SPACE2, [circle(0.5, 0.5)])
    assert list(s.to_dict()) == ["format", "features", "phi_k", "provenance"]   # the spectral file as before


@pytest.mark.parametrize("edit,message", [
    (lambda s: s["kernel"].pop("lattice"), "missing field 'lattice'"),
    (lambda s: s["kernel"].__setitem__("bandwidth", [0.1]), "one positive number per feature"),
    (lambda s: s["kernel"]["lattice"][0].__setitem__(0, 0.5), "whole numbers"),
    (lambda s: s.__setitem__("phi_k", s["phi_k"][:-1]), "need"),
    (lambda s: s.__setitem__("representation", "wavelet"), "not one of spectral, kernel"),
])
def test_bad_kernel_files_are_refused_in_one_sentence(tmp_path, edit, message):
    d = learn(SPACE2, [circle(0.5, 0.5)], representation="kernel", frequencies=8)
    spec = d.to_dict()
    edit(spec)
    (tmp_path / "bad.json").write_text(json.dumps(spec))
    with pytest.raises(InputError, match=message):
        TaskDefinition.load(tmp_path / "bad.json")


def test_learn_command_writes_a_kernel_definition(tmp_path):
    from ergimit.cli import main
    from ergimit.trajectories import write_trajectory

    write_trajectory(tmp_path / "p.csv", swing(seed=0))
    write_trajectory(tmp_path / "n.csv", swing(seed=1))
    out = tmp_path / "k.json"
    assert main(["learn", str(tmp_path / "p.csv"), "--negative", str(tmp_path / "n.csv"), "--representation",
                 "kernel", "--frequencies", "16", "--frequency-seed", "4", "--bandwidth", "0.3,1.5",
                 "--out", str(out)]) == 0
    d = TaskDefinition.load(out, expect=cartpole_features())
    assert d.representation == "kernel" and d.basis.m == 16 and list(d.basis.sigma) == [0.3, 1.5]
    assert d.provenance["method"] == "posneg"
    assert main(["learn", str(tmp_path / "p.csv"), "--bandwidth", "0.3", "--out", str(tmp_path / "s.json")]) == 2
    assert not (tmp_path / "s.json").exists()


def test_learned_safety_set_reads_the_kernel_density():
    """The learned avoid set's barrier value with a kernel task is vol * the smoothed density, its gradient
    the finite differences of it (cbf._learned_value dispatches on the task's kind)."""
    from ergimit.control import cbf
    from ergimit.control.sac import make_task
    from ergimit.systems import DoubleIntegrator

    d = learn(SPACE2, [circle(0.35, 0.4, 0.12)], [circle(0.7, 0.6, 0.08)], representation="kernel", frequencies=32,
              bandwidth=0.08)
    plant = DoubleIntegrator(dims=2, accel_limit=0.5, speed_limit=0.1)
    neg = learn(SPACE2, [circle(0.7, 0.6, 0.08)], representation="kernel", bandwidth=0.08, frequencies=32).phi_k
    task = make_task(d, [0, 1], 0.5, cbf.SafetySet(learned=cbf.learned_avoid_set(d, neg)), plant)
    vol = d.basis.volume
    n, M = 2, 2 * d.basis.m

    def value(x):
        g = np.empty(n)
        v = cbf._learned_value(x, task, task.avoid[0], np.empty((n, 1)), np.empty((n, 1)), np.empty(n), np.empty(n),
                               np.empty(M), g)
        return v, g

    x = np.array([0.66, 0.57, 0.0, 0.0])
    v, g = value(x)
    assert v == pytest.approx(vol * d.basis.density(d.phi_k, x[None, :2])[0], rel=1e-9)
    e = 1e-6
    fd = [(value(x + e * np.eye(4)[i])[0] - value(x - e * np.eye(4)[i])[0]) / (2 * e) for i in range(2)]
    assert np.allclose(g, fd, rtol=1e-5)
