"""A small multilayer perceptron with hand-written backpropagation and Adam, compiled and bit-for-bit.

The policy network of behaviour cloning: z = (features - mean) / std, two tanh layers of H units (the
policy network of `imitation`'s bc: Stable-Baselines3's default MLP, 2 x 64 tanh), a linear output y; the command is u = u_mean + u_std * y. Training minimises, over minibatches drawn by a
seeded generator,

    L = mean_pos |y(x_i) - t_i|^2  +  lambda * mean_neg max(0, m - |y(x_j) - t_j|)^2,

t the standardised demonstrated command. The second term (bc-neg only) is a hinge: it costs nothing once
the output is at least the margin m (in units of the positives' command spread) away from what a negative
demonstration did in that state, and pushes it away while it is closer. Every sum runs in a fixed order,
tanh is `ergimit.fpmath.tanh`, and the kernels are compiled without fastmath, so the same data and seed
give the same weights to the last bit on every machine (docs/engine.md, "Bit-for-bit on every machine").
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .. import fpmath as fp


ADAM = (0.9, 0.999, 1e-8)   # beta1, beta2, epsilon (Kingma & Ba 2015)


def n_params(n_in: int, hidden: int, n_out: int) -> int:
    return hidden * n_in + hidden + hidden * hidden + hidden + n_out * hidden + n_out


@njit(cache=True)
def _views(theta, n_in, H, m):
    """W1 (H, n_in), b1 (H), W2 (H, H), b2 (H), W3 (m, H), b3 (m) as views of the flat vector theta."""
    a = 0
    W1 = theta[a: a + H * n_in].reshape((H, n_in))
    a += H * n_in
    b1 = theta[a: a + H]
    a += H
    W2 = theta[a: a + H * H].reshape((H, H))
    a += H * H
    b2 = theta[a: a + H]
    a += H
    W3 = theta[a: a + m * H].reshape((m, H))
    a += m * H
    b3 = theta[a: a + m]
    return W1, b1, W2, b2, W3, b3


@njit(cache=True)
def forward(theta, n_in, H, m, z, h1, h2, y):
    """y = W3 tanh(W2 tanh(W1 z + b1) + b2) + b3; h1, h2 receive the hidden activations."""
    W1, b1, W2, b2, W3, b3 = _views(theta, n_in, H, m)
    for j in range(H):
        acc = b1[j]
        for i in range(n_in):
            acc += W1[j, i] * z[i]
        h1[j] = fp.tanh(acc)
    for j in range(H):
        acc = b2[j]
        for i in range(H):
            acc += W2[j, i] * h1[i]
        h2[j] = fp.tanh(acc)
    for o in range(m):
        acc = b3[o]
        for i in range(H):
            acc += W3[o, i] * h2[i]
        y[o] = acc


@njit(cache=True)
def forward_fast(theta, W2T, n_in, H, m, z, h1, h2, y):
    """`forward` with the H x H layer summed through W2T = W2 transposed, one input unit at a time: every
    pre-activation still starts at its bias and adds W2[j, i] h1[i] for i = 0, 1, ... in order (the same
    operations, the same bits), but the inner loop runs along contiguous memory, which the compiler can
    vectorise without reassociating anything. Training's forward pass."""
    W1, b1, W2, b2, W3, b3 = _views(theta, n_in, H, m)
    for j in range(H):
        acc = b1[j]
        for i in range(n_in):
            acc += W1[j, i] * z[i]
        h1[j] = fp.tanh(acc)
    for j in range(H):
        h2[j] = b2[j]
    for i in range(H):
        hi = h1[i]
        for j in range(H):
            h2[j] += W2T[i, j] * hi
    for j in range(H):
        h2[j] = fp.tanh(h2[j])
    for o in range(m):
        acc = b3[o]
        for i in range(H):
            acc += W3[o, i] * h2[i]
        y[o] = acc


@njit(cache=True)
def _transpose_w2(theta, n_in, H, m, W2T):
    W2 = _views(theta, n_in, H, m)[2]
    for j in range(H):
        for i in range(H):
            W2T[i, j] = W2[j, i]


@njit(cache=True)
def _backward(theta, grad, n_in, H, m, z, h1, h2, gy, d1, d2):
    """Add dL/dtheta of one sample to grad, given gy = dL/dy (d1 summed over j in order, along rows of W2)."""
    W1, b1, W2, b2, W3, b3 = _views(theta, n_in, H, m)
    gW1, gb1, gW2, gb2, gW3, gb3 = _views(grad, n_in, H, m)
    for o in range(m):
        gb3[o] += gy[o]
        for i in range(H):
            gW3[o, i] += gy[o] * h2[i]
    for j in range(H):
        acc = 0.0
        for o in range(m):
            acc += gy[o] * W3[o, j]
        d2[j] = acc * (1.0 - h2[j] * h2[j])
    for j in range(H):
        gb2[j] += d2[j]
        for i in range(H):
            gW2[j, i] += d2[j] * h1[i]
    for i in range(H):
        d1[i] = 0.0
    for j in range(H):
        dj = d2[j]
        for i in range(H):
            d1[i] += dj * W2[j, i]
    for i in range(H):
        d1[i] = d1[i] * (1.0 - h1[i] * h1[i])
    for j in range(H):
        gb1[j] += d1[j]
        for i in range(n_in):
            gW1[j, i] += d1[j] * z[i]


@njit(cache=True)
def train(theta, Z, T, Zn, Tn, H, batches, neg_batches, lr, neg_weight, margin, losses):
    """Adam on the loss of the module docstring, in place on theta.

    Z (N, n_in), T (N, m): standardised inputs and targets of the positives; Zn, Tn: of the negatives
    (0 rows: plain behaviour cloning). batches (steps, B) and neg_batches (steps, Bn): the sample indices
    of each step, drawn by the caller's seeded generator. losses (steps,) receives each minibatch's loss.
    """
    n_in = Z.shape[1]
    m = T.shape[1]
    P = theta.shape[0]
    grad = np.zeros(P)
    mom = np.zeros(P)
    vel = np.zeros(P)
    h1 = np.empty(H)
    h2 = np.empty(H)
    d1 = np.empty(H)
    d2 = np.empty(H)
    y = np.empty(m)
    gy = np.empty(m)
    beta1, beta2, eps = 0.9, 0.999, 1e-8
    p1 = 1.0
    p2 = 1.0
    steps, B = batches.shape
    Bn = neg_batches.shape[1]
    W2T = np.empty((H, H))
    for step in range(steps):
        _transpose_w2(theta, n_in, H, m, W2T)
        for r in range(P):
            grad[r] = 0.0
        loss = 0.0
        for b in range(B):
            i = batches[step, b]
            forward_fast(theta, W2T, n_in, H, m, Z[i], h1, h2, y)
            for o in range(m):
                e = y[o] - T[i, o]
                loss += e * e / B
                gy[o] = 2.0 * e / B
            _backward(theta, grad, n_in, H, m, Z[i], h1, h2, gy, d1, d2)
        for b in range(Bn):
            i = neg_batches[step, b]
            forward_fast(theta, W2T, n_in, H, m, Zn[i], h1, h2, y)
            dist2 = 0.0
            for o in range(m):
                e = y[o] - Tn[i, o]
                dist2 += e * e
            dist = np.sqrt(dist2)
            if dist >= margin:
                continue
            gap = margin - dist
            loss += neg_weight * gap * gap / Bn
            for o in range(m):
                # d/dy of (m - |e|)^2 = -2 (m - |e|) e / |e|; at e = 0 push along +1 (a fixed, documented choice)
                direction = (y[o] - Tn[i, o]) / dist if dist > 0.0 else 1.0 / np.sqrt(m)
                gy[o] = -2.0 * neg_weight * gap * direction / Bn
            _backward(theta, grad, n_in, H, m, Zn[i], h1, h2, gy, d1, d2)
        losses[step] = loss
        p1 *= beta1
        p2 *= beta2
        for r in range(P):
            g = grad[r]
            mom[r] = beta1 * mom[r] + (1.0 - beta1) * g
            vel[r] = beta2 * vel[r] + (1.0 - beta2) * g * g
            theta[r] -= lr * (mom[r] / (1.0 - p1)) / (np.sqrt(vel[r] / (1.0 - p2)) + eps)


@njit(cache=True)
def mean_squared_error(theta, Z, T, H):
    """Mean over rows and outputs of |y(z) - t|^2 (summed in row order)."""
    n_in = Z.shape[1]
    m = T.shape[1]
    h1 = np.empty(H)
    h2 = np.empty(H)
    y = np.empty(m)
    W2T = np.empty((H, H))
    _transpose_w2(theta, n_in, H, m, W2T)
    acc = 0.0
    for i in range(Z.shape[0]):
        forward_fast(theta, W2T, n_in, H, m, Z[i], h1, h2, y)
        for o in range(m):
            e = y[o] - T[i, o]
            acc += e * e
    return acc / (Z.shape[0] * m)


def glorot_init(rng: np.random.Generator, n_in: int, hidden: int, n_out: int) -> np.ndarray:
    """Flat initial weights: each matrix uniform in +-sqrt(6 / (fan_in + fan_out)) (Glorot & Bengio 2010),
    biases zero. Uniform draws use the generator's bits and arithmetic only (no libm), so they are the
    same on every machine."""
    parts = []
    for fan_in, fan_out in ((n_in, hidden), (hidden, hidden), (hidden, n_out)):
        limit = np.sqrt(6.0 / (fan_in + fan_out))
        parts += [rng.uniform(-limit, limit, size=fan_out * fan_in), np.zeros(fan_out)]
    return np.concatenate(parts)
