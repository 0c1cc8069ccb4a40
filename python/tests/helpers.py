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
