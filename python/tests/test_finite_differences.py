"""Joint rates against finite differences, with NumPy only: a smooth pose curve
g(t) = M(t) G0, M(t) = [[Rz(w t) Rx(v t), p(t)], [0, 1]] with analytic derivatives of
every order; the order-0 IK at t +- h (and t) gives the joints' first and second time
derivatives by central differences, compared with the order-1 and order-2 coefficients of
the IK of the hyper-state (Taylor coefficients: q' = c1, q'' = 2 c2). Also the hyper-state
from pose derivatives against Eq. 5 computed here: Re = R, Du = (rho x) R, as Taylor
products."""

import math

import numpy as np
import pytest

import hmd
from helpers import angle_diff

W, V = 0.7, -1.3  # rad/s about z and x
P = np.array([[0.2, -0.1, 0.3], [0.5, 0.4, -0.2], [-0.3, 0.6, 0.1]])  # p0, p', p''


def rot_derivative(axis, theta, rate, k):
    """d^k/dt^k of the rotation by theta(t) = rate t about axis 0 (x) or 2 (z)."""
    c, s = math.cos(theta + k * math.pi / 2), math.sin(theta + k * math.pi / 2)
    r = np.zeros((3, 3))
    i, j = (1, 2) if axis == 0 else (0, 1)
    r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
    if k == 0:
        r[axis, axis] = 1.0
    return rate**k * r


def pose_derivatives(t, order):
    """g, g', ..., g^(order) of the curve at t, [order + 1, 4, 4]."""
    lines, target = hmd.paper_example()
    g0 = hmd.pose_derivatives_from_hyper_state(target[..., :1])[0]
    out = np.zeros((order + 1, 4, 4))
    for n in range(order + 1):
        m = np.zeros((4, 4))
        for j in range(n + 1):  # Leibniz: (Rz Rx)^(n)
            m[:3, :3] += math.comb(n, j) * rot_derivative(2, W * t, W, j) @ rot_derivative(0, V * t, V, n - j)
        # p(t) = p0 + p' t + p'' t^2 / 2
        if n == 0:
            m[:3, 3] = P[0] + P[1] * t + P[2] * t * t / 2
            m[3, 3] = 1.0
        elif n == 1:
            m[:3, 3] = P[1] + P[2] * t
        elif n == 2:
            m[:3, 3] = P[2]
        out[n] = m @ g0
    return out


@pytest.fixture(scope="module")
def chain():
    lines, _ = hmd.paper_example()
    return hmd.Chain3C(lines)


def order0_joints(chain, t):
    target = hmd.hyper_state_from_pose_derivatives(pose_derivatives(t, 0))
    joints, status = chain.ik(target)
    assert hmd.valid(status).all()
    return joints[..., 0]  # [branch, joint, angle / translation]


def diff(a, b):
    d = a - b
    d[..., 0] = angle_diff(a[..., 0], b[..., 0])
    return d


@pytest.mark.parametrize("t0", [0.0, 0.3, -0.45])
def test_joint_rates_match_central_differences(chain, t0):
    target = hmd.hyper_state_from_pose_derivatives(pose_derivatives(t0, 2))
    joints, status = chain.ik(target)
    assert hmd.valid(status).all()
    rate, accel = joints[..., 1], 2.0 * joints[..., 2]
    scale = max(1.0, np.abs(rate).max(), np.abs(accel).max())
    # First derivative: (q(t + h) - q(t - h)) / 2h, error ~ h^2 q''' / 6.
    h = 1e-4
    fd1 = diff(order0_joints(chain, t0 + h), order0_joints(chain, t0 - h)) / (2 * h)
    np.testing.assert_allclose(rate, fd1, rtol=0, atol=1e-6 * scale)
    # Second derivative: (q(t + h) - 2 q(t) + q(t - h)) / h^2, error ~ h^2 q'''' / 12.
    h = 1e-3
    qp, q0, qm = (order0_joints(chain, t0 + s * h) for s in (1, 0, -1))
    fd2 = (diff(qp, q0) - diff(q0, qm)) / (h * h)
    np.testing.assert_allclose(accel, fd2, rtol=0, atol=1e-5 * scale)
    # The rates are not trivially zero.
    assert np.abs(rate).max() > 0.1 and np.abs(accel).max() > 0.1


@pytest.mark.parametrize("order", [0, 1, 2, 5])
def test_hyper_state_is_eq5_taylor_product(order):
    g = pose_derivatives(0.2, order)
    target = hmd.hyper_state_from_pose_derivatives(g)
    fact = np.array([math.factorial(k) for k in range(order + 1)], dtype=float)
    r = g[:, :3, :3] / fact[:, None, None]  # Taylor coefficients of R
    rho = g[:, :3, 3] / fact[:, None]
    skew = np.zeros((order + 1, 3, 3))
    skew[:, 0, 1], skew[:, 0, 2], skew[:, 1, 2] = -rho[:, 2], rho[:, 1], -rho[:, 0]
    skew -= skew.transpose(0, 2, 1)
    du = np.zeros_like(r)
    for k in range(order + 1):
        for j in range(k + 1):
            du[k] += skew[j] @ r[k - j]
    np.testing.assert_allclose(target[:, :, 0, :], r.transpose(1, 2, 0), atol=1e-14)
    np.testing.assert_allclose(target[:, :, 1, :], du.transpose(1, 2, 0), atol=1e-14)
    back = hmd.pose_derivatives_from_hyper_state(target)
    np.testing.assert_allclose(back, g, atol=1e-13)
