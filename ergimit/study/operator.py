"""A human operator on the study cart-pole: delayed, intermittent, noisy energy pumping, catch and balance.

The closed loop (`operator_attempt`) is one numba kernel: each 1/60 s the operator looks at the
pendulum as it was one reaction delay ago, decides (only at intermittent events) on a new cart
acceleration, and the plant takes one RK4 step (`cartpole_rk4`). The cart is the operator's own hand,
so its position and speed are known without delay (proprioception and efference copy); the operator
brakes before the track edge. Equations, parameter values and sources are in docs/participants.md.
"""

from __future__ import annotations

from dataclasses import astuple, dataclass, fields

import numpy as np
from numba import njit

from .. import fpmath as fp
from ..systems import CartPole, braking_bound, cartpole_rk4

RECORD_DECIMALS = 6  # states and commands are carried (and written) to 1e-6: the files are the loop
_SCALE = 10.0**RECORD_DECIMALS


@dataclass(frozen=True)
class Operator:
    """One participant at one point of practice: every number the closed loop uses (SI units).

    The operator acts on the pendulum seen (1 - anticipation) * delay ago and on the cart as it is.
    Balance law u = l (kp theta + kd theta_dot) + kx x + kv x_dot. Pumping law
    u = -pump_accel * clip(pump_gain (aim - e), -1, 1) * tanh(theta_dot cos(theta) / 0.5) - cx x - cv x_dot,
    e the pendulum energy scaled to -1 hanging, 0 upright, the aim drawn afresh each swing from
    N(aim_mean, aim_sd). A new command is issued only `refractory` after the last one and if it moved
    by more than `threshold`; it carries motor noise; then `safe_command` clips it.
    """

    delay: float           # s, perceptual-motor delay of the pendulum observation
    refractory: float      # s, minimum time between two corrections (intermittent control)
    threshold: float       # m/s^2, a correction is made only if the wanted command moved this much
    noise_cv: float        # signal-dependent motor noise: std = noise_cv * |u| ...
    noise_floor: float     # ... plus this constant std (m/s^2), both drawn once per correction
    pump_accel: float      # m/s^2, cart acceleration used to pump
    pump_gain: float       # how hard a given energy shortfall is pumped (saturates at 1)
    aim_mean: float        # energy aimed at per swing (0 = exactly upright; > 0 over-pumps)
    aim_sd: float          # swing-to-swing spread of the energy aim
    center_x: float        # 1/s^2, cart-centring gain while pumping (cx)
    center_v: float        # 1/s, cart-centring damping while pumping (cv)
    catch_theta: float     # rad, the operator switches to balancing inside |theta| < catch_theta ...
    catch_theta_dot: float  # rad/s, ... and |theta_dot| < catch_theta_dot (delayed view)
    fall_theta: float      # rad, beyond this the operator gives up balancing and pumps again
    kp: float              # 1/s^2, balance gain on theta
    kd: float              # 1/s, balance gain on theta_dot
    kx: float              # 1/s^2, balance gain on cart position (same sign as the optimal LQR)
    kv: float              # 1/s, balance gain on cart speed
    edge_margin: float     # m, the operator brakes to stop this far inside the track end
    brake_accel: float     # m/s^2, deceleration used to brake at the edge
    anticipation: float    # share of the delay bridged by the internal forward model (0 = none)

    def vector(self) -> np.ndarray:
        return np.array(astuple(self), dtype=float)


OPERATOR_FIELDS = tuple(f.name for f in fields(Operator))
(_DELAY, _REFRACTORY, _THRESHOLD, _NOISE_CV, _NOISE_FLOOR, _PUMP_ACCEL, _PUMP_GAIN, _AIM_MEAN, _AIM_SD,
 _CENTER_X, _CENTER_V, _CATCH_TH, _CATCH_THD, _FALL_TH, _KP, _KD, _KX, _KV, _EDGE_MARGIN,
 _BRAKE, _ANTICIPATION) = range(len(OPERATOR_FIELDS))
N_NOISE = 2  # standard normals per step: signal-dependent and constant motor noise


@njit(cache=True)
def quantize(v):
    """Round to the recorded precision (1e-6), so that the written file is exactly the simulated loop."""
    return np.rint(v * _SCALE) / _SCALE


@njit(cache=True)
def wrap(theta):
    """Angle in [-pi, pi), upright at 0 (the compiled twin of `trajectories.wrap_angle`)."""
    return (theta + np.pi) % (2.0 * np.pi) - np.pi


@njit(cache=True)
def record_step(states, i, u, plant, dt, u_arr):
    """states[i + 1] from states[i] and u by one RK4 step, rounded to the recorded precision."""
    u_arr[0] = u
    cartpole_rk4(states[i], u_arr, plant, dt, states[i + 1])
    for j in range(states.shape[1]):
        states[i + 1, j] = quantize(states[i + 1, j])


@njit(cache=True)
def energy(theta, theta_dot, w0sq):
    """Pendulum energy scaled to -1 hanging at rest and 0 upright at rest (w0sq = g / l)."""
    return (0.5 * theta_dot * theta_dot + w0sq * (fp.cos(theta) - 1.0)) / (2.0 * w0sq)


@njit(cache=True)
def safe_command(u, x, v, limits, edge_margin, brake_accel):
    """Clip u so that after the step the cart can still stop (braking at a_b) before the track end,
    then to the plant's limits exactly as `CartPole.limit_command` does (the limits always win).

    limits = [accel_limit, speed_limit, track_half_length, dt]. The first clip keeps the cart's
    stopping point x + v|v| / (2 a_b) inside `track - edge_margin` (the operator slows down near the
    edge, as a hand does near a wall); braking at a_b <= accel_limit keeps it there. The braking room
    is the same formula as the controller's and the recorder's (`systems.braking_bound`, alpha = 1).
    """
    accel, speed, track, dt = limits[0], limits[1], limits[2], limits[3]
    room = track - edge_margin
    u = min(u, braking_bound(x, v, room, brake_accel, dt, 1.0))
    u = max(u, -braking_bound(-x, -v, room, brake_accel, dt, 1.0))
    lo = max(-accel, (-speed - v) / dt)
    hi = min(accel, (speed - v) / dt)
    return min(max(u, lo), hi)


@njit(cache=True)
def operator_attempt(x0, plant, limits, op, noise, aims, states, commands, balancing_out):
    """Run one attempt: states (N, 4) from x0 and commands (N,), u[i] held from row i to row i+1.

    plant = CartPole.params, limits as in `safe_command`, op = Operator.vector(); noise (N, 2) and
    aims (M,) are standard normals drawn by the caller (so the kernel is deterministic);
    balancing_out (N,) is set where the operator is in the catch-and-balance mode.
    """
    n = states.shape[0]
    dt = limits[3]
    w0sq = plant[0]
    length = 1.0 / plant[2]
    delay = int(np.rint(op[_DELAY] / dt))
    # An exact forward model driven by the commands already sent predicts the state
    # anticipation * delay ahead exactly: the operator acts on the state `lag` samples old.
    lag = delay - int(np.rint(op[_ANTICIPATION] * delay))
    refractory = int(np.rint(op[_REFRACTORY] / dt))
    u_arr = np.zeros(1)
    balancing = False
    n_aim = 0
    aim = op[_AIM_MEAN] + op[_AIM_SD] * aims[0]
    last_thd = 0.0
    held = op[_PUMP_ACCEL] * (1.0 if noise[0, 0] >= 0.0 else -1.0)  # the opening push
    since = 0
    states[0] = quantize(x0)
    for i in range(n):
        seen = states[max(i - lag, 0)]
        th = wrap(seen[0])
        thd = seen[1]
        xc = states[i, 2]
        vc = states[i, 3]
        if balancing and abs(th) > op[_FALL_TH]:
            balancing = False
        elif not balancing and abs(th) < op[_CATCH_TH] and abs(thd) < op[_CATCH_THD]:
            balancing = True
        if balancing:
            wanted = length * (op[_KP] * th + op[_KD] * thd) + op[_KX] * xc + op[_KV] * vc
        else:
            if thd * last_thd < 0.0:  # a turning point: the next swing gets a fresh energy aim
                n_aim = (n_aim + 1) % aims.shape[0]
                aim = op[_AIM_MEAN] + op[_AIM_SD] * aims[n_aim]
            drive = min(max(op[_PUMP_GAIN] * (aim - energy(th, thd, w0sq)), -1.0), 1.0)
            wanted = (-op[_PUMP_ACCEL] * drive * fp.tanh(thd * fp.cos(th) / 0.5)
                      - op[_CENTER_X] * xc - op[_CENTER_V] * vc)
        balancing_out[i] = balancing
        last_thd = thd
        since += 1
        if i > 0 and since >= refractory and abs(wanted - held) > op[_THRESHOLD]:
            held = wanted * (1.0 + op[_NOISE_CV] * noise[i, 0]) + op[_NOISE_FLOOR] * noise[i, 1]
            since = 0
        u = quantize(safe_command(held, xc, vc, limits, op[_EDGE_MARGIN], op[_BRAKE]))
        commands[i] = u
        if i + 1 < n:
            record_step(states, i, u, plant, dt, u_arr)


def plant_limits(plant: CartPole) -> np.ndarray:
    """[accel_limit, speed_limit, track_half_length, dt] of a plant, as the kernels take them."""
    return np.array([plant.accel_limit, plant.speed_limit, plant.track_half_length, 1.0 / plant.sample_rate])


def run_operator(plant: CartPole, operator: Operator, n_steps: int, rng: np.random.Generator,
                 x0=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One attempt of `n_steps` rows from hanging at rest (or x0): states (N, 4), commands (N,), balancing (N,)."""
    x0 = plant.hanging if x0 is None else np.asarray(x0, float)
    noise = rng.standard_normal((n_steps, N_NOISE))
    aims = rng.standard_normal(64)
    states = np.empty((n_steps, 4))
    commands = np.empty(n_steps)
    balancing = np.empty(n_steps, dtype=np.bool_)
    operator_attempt(x0, plant.params, plant_limits(plant), operator.vector(), noise, aims, states, commands,
                     balancing)
    return states, commands, balancing

