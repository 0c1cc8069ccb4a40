"""Test helpers written with NumPy only (independent of the code under test)."""

import math
import os
import pathlib

import numpy as np

import hmd

TAU = 2.0 * math.pi


def angle_diff(a, b):
    """a - b wrapped to [-pi, pi]."""
    return (np.asarray(a) - np.asarray(b) + math.pi) % TAU - math.pi


def shared_dir():
    """The project's shared/ folder when present (HMD_SHARED, beside the repository, or
    /work/shared), else None."""
    here = pathlib.Path(__file__).resolve()
    candidates = [os.environ.get("HMD_SHARED")] + [
        str(p / "shared") for p in here.parents
    ] + ["/work/shared"]
    for c in candidates:
        if c and (pathlib.Path(c) / "vectors" / "paper_example.json").is_file():
            return pathlib.Path(c)
    return None


def random_unit(rng):
    while True:
        v = rng.normal(size=3)
        n = np.linalg.norm(v)
        if n > 1e-3:
            return v / n


def random_chain(rng, min_sine=0.2):
    """Random unit directions (consecutive sines at least min_sine), points in [-1, 1]^3."""
    while True:
        u = [random_unit(rng) for _ in range(3)]
        if (
            np.linalg.norm(np.cross(u[1], u[0])) < min_sine
            or np.linalg.norm(np.cross(u[1], u[2])) < min_sine
        ):
            continue
        lines = [hmd.Line(u[i], point=rng.uniform(-1, 1, 3)) for i in range(3)]
        return hmd.Chain3C(lines)


def random_joints(rng, k, n=None):
    """Joint hyper-states [n, 3, 2, k] of an analytic trajectory with radius of
    convergence 2: angle in [-pi, pi], d in [-1, 1], order-j coefficients in
    [-2^(1-j), 2^(1-j)]."""
    shape = (() if n is None else (n,)) + (3, 2, k)
    q = rng.uniform(-1.0, 1.0, size=shape)
    q[..., 0, 0] *= math.pi
    for j in range(2, k):
        q[..., j] *= 0.5 ** (j - 1)
    return q


def conditioning(chain, r):
    """(d / sqrt(a^2 + b^2), |u1 x R u3|) on real parts (Eq. 25-29, 22) for a real
    rotation r [..., 3, 3], computed here with NumPy."""
    u1, u2, u3 = (np.array(l.direction) for l in chain.lines)
    a = np.dot(np.cross(u2, u1), np.cross(u2, u3))
    b = np.dot(u1, np.cross(u2, u3))
    ru3 = r @ u3
    c = ru3 @ u1 - np.dot(u1, u2) * np.dot(u2, u3)
    rr = a * a + b * b
    d = np.sqrt(np.maximum(rr - c * c, 0.0) / rr)
    return d, np.linalg.norm(np.cross(u1, ru3), axis=-1)


def joint_error(got, truth):
    """Largest difference of joints [..., 3, 2, K] (angles modulo 2 pi) relative to the
    truth's largest coefficient (at least 1)."""
    e = np.abs(got - truth)
    e[..., 0, 0] = np.abs(angle_diff(got[..., 0, 0], truth[..., 0, 0]))
    axes = tuple(range(-3, 0))
    scale = np.maximum(np.abs(truth).max(axis=axes), 1.0)
    err = e.max(axis=axes) / scale
    return np.where(np.isfinite(err), err, np.inf)


# ---- OPW arms and robot files (NumPy only) ---------------------------------------------

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples"


def example_tomls():
    """Every examples/*.toml of the repository, sorted."""
    return sorted(EXAMPLES.glob("*.toml"))


def read_toml(path):
    """The TOML file as a dict (tomllib from 3.11, else tomli; skips the test without)."""
    try:
        import tomllib
    except ImportError:  # Python < 3.11
        import pytest

        tomllib = pytest.importorskip("tomli")
    with open(path, "rb") as f:
        return tomllib.load(f)


def series_mul(a, b):
    """Cauchy product of truncated Taylor series of matrices [..., K, n, n] (coefficient
    axis before the matrix axes): c_k = sum_i a_i b_(k-i)."""
    k = a.shape[-3]
    c = np.zeros(np.broadcast_shapes(a.shape, b.shape))
    for i in range(k):
        for j in range(k - i):
            c[..., i + j, :, :] += a[..., i, :, :] @ b[..., j, :, :]
    return c


def series_sin_cos(theta):
    """Taylor coefficients of sin and cos of the series theta [..., K]:
    k s_k = sum_j j theta_j c_(k-j), k c_k = -sum_j j theta_j s_(k-j)."""
    k = theta.shape[-1]
    s, c = np.zeros(theta.shape), np.zeros(theta.shape)
    s[..., 0], c[..., 0] = np.sin(theta[..., 0]), np.cos(theta[..., 0])
    for n in range(1, k):
        s[..., n] = sum(j * theta[..., j] * c[..., n - j] for j in range(1, n + 1)) / n
        c[..., n] = -sum(j * theta[..., j] * s[..., n - j] for j in range(1, n + 1)) / n
    return s, c


def rotation_about_line(w, p, theta):
    """Homogeneous transform series [..., K, 4, 4] of the rotation by theta (series
    [..., K]) about the line through p along the unit vector w: [[R, p - R p], [0, 1]],
    with Rodrigues' R = I + sin(theta) W + (1 - cos(theta)) W^2."""
    w = np.asarray(w, float)
    p = np.asarray(p, float)
    wx = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    s, c = series_sin_cos(theta)
    r = s[..., None, None] * wx - c[..., None, None] * (wx @ wx)
    r[..., 0, :, :] += np.eye(3) + wx @ wx
    t = np.zeros(theta.shape + (4, 4))
    t[..., :3, :3] = r
    t[..., :3, 3] = -r @ p
    t[..., 0, :3, 3] += p
    t[..., 0, 3, 3] = 1.0
    return t


def opw_pose_series(params, offsets, signs, joint_angles):
    """The flange pose's Taylor series [..., K, 4, 4] of an OPW arm for joint angle
    series [..., 6, K], from the arm's documented geometry (hmd-runtime's OpwArm docs):
    model angles q = sign * joint - offset; at q = 0 joint 1 is the z axis, joints 2 and
    3 are parallel to y through (a1, 0, c1) and (a1, 0, c1 + c2), joints 4, 5, 6 are z,
    y, z through the wrist centre (a1 + a2, b, c1 + c2 + c3), and the flange is c4 above
    it with the base orientation."""
    a1, a2, b, c1, c2, c3, c4 = (params[x] for x in ("a1", "a2", "b", "c1", "c2", "c3", "c4"))
    z, y = [0, 0, 1], [0, 1, 0]
    wc = [a1 + a2, b, c1 + c2 + c3]
    axes = [(z, [0, 0, 0]), (y, [a1, 0, c1]), (y, [a1, 0, c1 + c2]), (z, wc), (y, wc), (z, wc)]
    joint_angles = np.asarray(joint_angles, float)
    g0 = np.zeros(joint_angles.shape[-1:] + (4, 4))
    g0[0] = np.eye(4)
    g0[0, :3, 3] = [a1 + a2, b, c1 + c2 + c3 + c4]
    g = g0
    for i in reversed(range(6)):
        w, p = axes[i]
        q = signs[i] * joint_angles[..., i, :]
        q[..., 0] -= offsets[i]
        g = series_mul(rotation_about_line(w, p, q), g)
    return g


def series_to_derivatives(g):
    """Time derivatives g, g', g'', ... from Taylor coefficients [..., K, 4, 4] (times k!)."""
    k = g.shape[-3]
    fact = np.array([math.factorial(n) for n in range(k)], float)
    return g * fact[:, None, None]


def opw_arm_data(arm):
    """(params dict, offsets, signs) of an hmd.OpwArm, read from its properties."""
    params = {x: getattr(arm, x) for x in ("a1", "a2", "b", "c1", "c2", "c3", "c4")}
    return params, list(arm.offsets), list(arm.sign_corrections)


def opw_model_angles(arm, joints):
    """Model angles q = sign * joint - offset of joint angles [..., 6] (real parts)."""
    return np.asarray(arm.sign_corrections) * joints - np.asarray(arm.offsets)


def random_opw_joints(rng, k, n):
    """Joint jets [n, 6, 2, k] of revolute joints (du = 0): angle in (-pi, pi), order-j
    coefficients in [-2^(1-j), 2^(1-j)] (radius of convergence 2)."""
    q = np.zeros((n, 6, 2, k))
    q[:, :, 0, :] = rng.uniform(-1.0, 1.0, size=(n, 6, k))
    q[:, :, 0, 0] *= math.pi * 0.999
    for j in range(2, k):
        q[:, :, 0, j] *= 0.5 ** (j - 1)
    return q
