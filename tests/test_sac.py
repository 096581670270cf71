"""Ergodic SAC: the study cart-pole really inverts on its track; a 2-D double integrator covers a mixture."""

import numpy as np
import pytest

from ergimit.control.records import Walls, limits_array
from ergimit.control.sac import SACConfig, reconstruct
from ergimit.definitions import FeatureSpace, TaskDefinition, upright
from ergimit.evaluation import success_time
from ergimit.systems import CartPole, DoubleIntegrator, load_plant
from ergimit.trajectories import read_trajectory, write_trajectory


@pytest.fixture(scope="module")
def upright_run():
    plant = load_plant()
    assert (plant.length, plant.accel_limit, plant.speed_limit, plant.track_half_length) == (2.0, 20.0, 7.0, 5.0)
    return plant, reconstruct(upright(), plant, 30.0, seed=0)


def test_upright_inverts_for_20_s_and_stays_on_the_track(upright_run):
    plant, run = upright_run
    traj = run.trajectory
    assert np.allclose(traj.states[0], [np.pi, 0, 0, 0], atol=0.01)  # the seeded hanging start
    assert traj.t[-1] == pytest.approx(30.0)
    assert success_time(traj) >= 20.0
    assert np.abs(traj.column("x")).max() <= plant.track_half_length


def test_commands_meet_the_limits(upright_run):
    plant, run = upright_run
    u = run.trajectory.u[:-1, 0]
    assert np.abs(u).max() <= plant.accel_limit + 1e-9
    assert np.abs(run.trajectory.column("x_dot")).max() <= plant.speed_limit + 1e-9


def test_run_file_is_an_honest_rollout(upright_run, tmp_path):
    """Holding each row's u until the next row and integrating with RK4 gives the next row's state."""
    _, run = upright_run
    write_trajectory(tmp_path / "run.csv", run.trajectory)
    traj = read_trajectory(tmp_path / "run.csv")
    plant = CartPole()

    def f(x, u):
        th, thd, _, xd = x
        return np.array([thd, plant.gravity / plant.length * np.sin(th)
                         - plant.damping / (plant.mass * plant.length**2) * thd
                         - u / plant.length * np.cos(th), xd, u])

    worst = 0.0
    for i in range(len(traj.t) - 1):
        x, u, h = traj.states[i], traj.u[i, 0], traj.t[i + 1] - traj.t[i]
        k1 = f(x, u)
        k2 = f(x + h / 2 * k1, u)
        k3 = f(x + h / 2 * k2, u)
        k4 = f(x + h * k3, u)
        worst = max(worst, np.abs(x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4) - traj.states[i + 1]).max())
    assert worst < 1e-9


def test_same_seed_same_run():
    plant = load_plant()
    a = reconstruct(upright(), plant, 5.0, seed=3).trajectory
    b = reconstruct(upright(), plant, 5.0, seed=3).trajectory
    assert np.array_equal(a.states, b.states) and np.array_equal(a.u, b.u, equal_nan=True)


@pytest.mark.parametrize("t_past,eta", [(0.0, 0.0), (10.0, 0.0), (0.0, 0.3), (10.0, 0.3)])
def test_adjoint_gives_the_gradient_of_the_cost_with_memory(t_past, eta):
    """dJ/du_j from the adjoint (ergodic factor 2q/(t_i+T), running density term eta) matches finite
    differences of the rollout cost."""
    from ergimit.control.sac import make_task

    plant, d = load_plant(), upright()
    loop = plant.kernels()
    b = d.basis
    N, dt, q = 240, 1 / 120, 1e3  # fine steps: the Euler adjoint converges to the exact gradient
    spec = make_task(d, [0, 1], density_weight=eta)
    barrier = Walls(np.array([2]), np.array([-1.0]), np.array([1.0]), np.array([20.0]))
    lim = limits_array([(2, 3, -4.95, 4.95, 7.0, 20.0, 1.0)])
    R = np.array([0.01])
    rng = np.random.default_rng(0)
    c_past = b.c_k(np.linspace(0, 1, 50), np.column_stack([rng.uniform(-3, 3, 50), rng.uniform(-5, 5, 50)]))
    U = 2.0 * np.sin(3.0 * np.arange(N) * dt)[:, None]
    x0 = np.array([2.5, 1.0, 0.5, 0.3])

    def cost(U):
        X = np.empty((N + 1, 4)); X[0] = x0
        return loop.rollout_cost(plant.params, U, dt, lim, spec, barrier, c_past, t_past, q, R, 0, X,
                                 np.empty((N, 1)), np.zeros((N + 1, b.k.shape[0])), np.zeros(N + 1)), X

    J, X = cost(U)
    ckp = np.zeros((N + 1, b.k.shape[0]))
    X2 = np.empty((N + 1, 4)); X2[0] = x0
    loop.rollout_cost(plant.params, U, dt, lim, spec, barrier, c_past, t_past, q, R, 0, X2, np.empty((N, 1)), ckp,
                      np.zeros(N + 1))
    ck = (t_past * c_past + ckp[N]) / (t_past + N * dt)
    rho = np.empty((N + 1, 4))
    loop.adjoint(plant.params, X, U, dt, spec, ck, t_past, q, barrier, rho)
    for j in (24, 96, 192):
        dU = np.zeros_like(U); dU[j] = 1e-4
        fd = (cost(U + dU)[0] - cost(U - dU)[0]) / 2e-4
        h = plant.input_matrix(X[j])[:, 0]
        predicted = dt * (R[0] * U[j, 0] + h @ rho[j + 1])
        assert predicted == pytest.approx(fd, rel=0.03)


def two_peak_mixture():
    space = FeatureSpace(("x", "y"), (0.0, 0.0), (1.0, 1.0), (False, False), 10)
    mus, w, s = np.array([[0.3, 0.3], [0.7, 0.7]]), np.array([0.35, 0.65]), 0.08

    def density(p):
        return sum(wi * np.exp(-np.sum((p - m) ** 2, 1) / (2 * s * s)) / (2 * np.pi * s * s) for wi, m in zip(w, mus))

    return TaskDefinition(space, space.basis.phi_k_from_density(density)), mus, w, s


def test_double_integrator_covers_a_two_peak_mixture_in_proportion():
    definition, mus, w, s = two_peak_mixture()
    plant = DoubleIntegrator(dims=2, accel_limit=2.0, speed_limit=0.5)
    cfg = SACConfig(q=1e3, R=0.01, horizon=1.0, dt=0.05, substeps=1, barrier_weight=100, explore=0.1)
    run = reconstruct(definition, plant, 60.0, seed=0, config=cfg, x0=np.array([0.5, 0.1, 0.0, 0.0]))
    xy = run.trajectory.states[:, :2]
    near = np.array([np.mean(np.sum((xy - m) ** 2, 1) < (2.5 * s) ** 2) for m in mus])
    share = near / near.sum()
    assert np.all(np.abs(share - w) <= 0.2 * w)
    eps = run.epsilon
    checkpoints = eps[[len(eps) // 6, len(eps) // 3, len(eps) // 2, len(eps) - 1]]
    assert np.all(np.diff(checkpoints) < 0)
    assert np.all((xy >= 0.0) & (xy <= 1.0))


def test_definition_from_three_expert_demos_inverts_on_the_track():
    """posonly from the optimal controller's three swing-up-and-balance demos reconstructs the skill."""
    from ergimit.definitions import cartpole_features, learn
    from ergimit.study.expert import expert_attempts
    from ergimit.trajectories import Trajectory

    plant = load_plant()
    demos = [Trajectory(np.arange(len(X)) / plant.sample_rate, X, u[:, None], source=f"expert attempt {a}")
             for _, a, X, u in expert_attempts(plant, seed=0) if a <= 3]
    assert all(success_time(d) > 25.0 for d in demos)
    definition = learn(cartpole_features(), demos)
    run = reconstruct(definition, plant, 30.0, seed=0).trajectory
    assert success_time(run) >= 20.0
    assert longest_stay(run) >= 18.0
    assert np.abs(run.column("x")).max() <= plant.track_half_length
    assert np.mean(np.abs(run.column("x")) <= 4.0) >= 0.95


# --- catch and hold (sac+ilqr, the cart-pole default) and seeds that are replicates -------------------------


def longest_stay(traj) -> float:
    """Longest unbroken time inside the success set (s)."""
    from ergimit.evaluation import inside_success

    inside = inside_success(traj.column("theta"), traj.column("theta_dot"))[:-1]
    best = run = 0.0
    for dt, ok in zip(np.diff(traj.t), inside):
        run = run + dt if ok else 0.0
        best = max(best, run)
    return best


def test_upright_holds_without_chatter_and_away_from_the_track_end():
    """Every seed 0-4: >= 25 s inside of 30 s, one unbroken stay >= 24 s, the cart within 4 m >= 95 % of the run."""
    plant = load_plant()
    for seed in range(5):
        traj = reconstruct(upright(), plant, 30.0, seed=seed).trajectory
        assert success_time(traj) >= 25.0, seed
        assert longest_stay(traj) >= 24.0, seed
        assert np.mean(np.abs(traj.column("x")) <= 4.0) >= 0.95, seed


def test_seeds_are_replicates_not_copies(tmp_path):
    """The seed draws the hanging start theta = pi + U(-0.01, 0.01).

    Distinct seeds give distinct runs; the same seed gives the same bytes."""
    plant = load_plant()
    runs = {s: reconstruct(upright(), plant, 5.0, seed=s).trajectory for s in (0, 1, 2)}
    starts = [runs[s].states[0, 0] - np.pi for s in runs]
    assert len(set(starts)) == 3 and all(0 < abs(d) <= 0.01 for d in starts)
    assert np.allclose([r.states[0, 1:] for r in runs.values()], 0.0)
    for a, b in ((0, 1), (0, 2), (1, 2)):
        assert np.abs(runs[a].states - runs[b].states).max() > 1e-3
    write_trajectory(tmp_path / "a.csv", runs[1])
    write_trajectory(tmp_path / "b.csv", reconstruct(upright(), plant, 5.0, seed=1).trajectory)
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()


def test_an_explicit_start_is_used_as_given():
    plant = load_plant()
    x0 = np.array([np.pi, 0.0, 0.0, 0.0])
    for seed in (0, 1):
        assert np.array_equal(reconstruct(upright(), plant, 0.2, seed=seed, x0=x0).trajectory.states[0], x0)


def _spec(definition, density_weight=0.0):
    from ergimit.control.sac import make_task

    return make_task(definition, [0, 1], density_weight)


def test_ilqr_ergodic_gradient_and_curvature_match_finite_differences():
    """dt sum_k w_k grad F_k and the positive semidefinite part of dt sum_k w_k Hess F_k, against the basis."""
    from ergimit.control import ilqr

    d = upright()
    b = d.basis
    w = np.random.default_rng(1).normal(size=b.k.shape[0])
    n, K1, M = 2, b.K + 1, b.k.shape[0]

    def value(x):
        return float(b.F_k(np.array([[(x[0] + np.pi) % (2 * np.pi) - np.pi, x[1]]]))[0] @ w)

    for x in (np.array([0.3, 1.2, 0.7, 0.0]), np.array([-2.0, -4.0, 0.0, 1.0])):
        lx, lxx = np.zeros(4), np.zeros((4, 4))
        spec = _spec(d)
        ilqr._ergodic_grad_hess(x, spec.feat_idx, spec.lo, spec.L, spec.periodic, spec.inv_hd, w, 0.5, lx, lxx, np.empty(n), np.empty(n), np.empty((n, K1)),
                                np.empty((n, K1)), np.empty((n, K1)), np.empty(M), np.empty(n), np.empty((n, n)),
                                np.empty((n, n)))
        e, E = 1e-4, np.eye(4)
        grad = [(value(x + e * E[i]) - value(x - e * E[i])) / (2 * e) for i in range(2)]
        hess = np.array([[(value(x + e * E[i] + e * E[j]) - value(x + e * E[i] - e * E[j])
                           - value(x - e * E[i] + e * E[j]) + value(x - e * E[i] - e * E[j])) / (4 * e * e)
                          for j in range(2)] for i in range(2)])
        ev, V = np.linalg.eigh(hess)
        assert lx[:2] == pytest.approx(0.5 * np.array(grad), rel=1e-4)
        assert np.allclose(lxx[:2, :2], 0.5 * V @ np.diag(np.maximum(ev, 0)) @ V.T, rtol=1e-3, atol=1e-6)
        assert np.all(lx[2:] == 0) and np.all(lxx[2:] == 0) and np.all(lxx[:, 2:] == 0)


@pytest.mark.parametrize("eta", [0.0, 0.5])
def test_ilqr_step_lowers_the_horizon_cost_or_keeps_the_plan(eta):
    """One iLQR step from a poor plan near the upright returns a plan whose rollout costs less (never more),
    its cost being the one SAC's rollout computes (running density term included)."""
    from ergimit.control.sac import SACConfig, controller_record

    plant, d = load_plant(), upright()
    loop = plant.kernels()
    spec = _spec(d, eta)
    lim = limits_array([(2, 3, -4.95, 4.95, 7.0, 20.0, 1.0)])
    barrier = Walls(np.array([2]), np.array([-1.5]), np.array([1.5]), np.array([5.0]))
    ctl = controller_record(SACConfig(R=0.01, ilqr_mu=1e-3), 1)
    R, N, dt = np.array([0.01]), 60, 1 / 30
    c_past = d.basis.c_k(np.linspace(0, 5, 50), np.zeros((50, 2)))
    for x0 in (np.array([0.2, 0.3, 3.0, 0.5]), np.array([-0.1, -0.5, 0.0, -1.0])):
        U = np.zeros((N, 1))
        M = d.basis.k.shape[0]
        J0, J, ok = loop.ilqr_refine(plant.params, x0, U, dt, lim, spec, barrier, c_past, 5.0, 1e5, ctl,
                                     np.empty((N + 1, 4)), np.empty((N, 1)), np.empty((N + 1, M)), np.empty(N + 1),
                                     0.0, False)
        X = np.empty((N + 1, 4)); X[0] = x0
        again = loop.rollout_cost(plant.params, U, dt, lim, spec, barrier, c_past, 5.0, 1e5, R, 0, X,
                                  np.empty((N, 1)), np.zeros((N + 1, d.basis.k.shape[0])), np.zeros(N + 1))
        assert ok and J < J0
        assert again == pytest.approx(J, rel=1e-9)
