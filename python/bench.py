"""Benchmark of the hmd bindings: per-target time of Chain3C.ik for 10^5 targets

- called once from Python on the whole batch, against the same loop timed inside Rust
  (the binding's overhead: conversions, allocation of the outputs),
- called once per target from Python (the per-call overhead),
- against a pure NumPy approach: a vectorized closed-form order-0 IK (dual numbers,
  Algorithm 1 at order 0, written here) at t - h, t, t + h and central differences for
  the joint velocity and acceleration; its accuracy is reported next to the HMD order-2
  solution's;

and of OpwArm.ik (all 8 branches) for the same number of targets of an OPW arm
(default the KUKA KR6 R700 sixx of examples/), called once on the whole batch.

Usage: python bench.py [--n 100000] [--order 3] [--repeats 5] [--opw ROBOT.toml]
"""

import argparse
import math
import pathlib
import platform
import time

import numpy as np

import hmd
from hmd import _hmd


# ---- a pure NumPy order-0 IK over dual numbers (re, du) --------------------------------

def dmul(a, b):
    return a[0] * b[0], a[0] * b[1] + a[1] * b[0]


def dadd(*xs):
    return sum(x[0] for x in xs), sum(x[1] for x in xs)


def dscale(s, v):
    """Dual scalar times dual vector (vectors have a last axis of 3)."""
    return s[0][..., None] * v[0], s[0][..., None] * v[1] + s[1][..., None] * v[0]


def ddot(a, b):
    return (a[0] * b[0]).sum(-1), (a[0] * b[1] + a[1] * b[0]).sum(-1)


def dcross(a, b):
    return np.cross(a[0], b[0]), np.cross(a[0], b[1]) + np.cross(a[1], b[0])


def datan2(y, x):
    r = x[0] * x[0] + y[0] * y[0]
    return np.arctan2(y[0], x[0]), (x[0] * y[1] - y[0] * x[1]) / r


def dsincos(a):
    s, c = np.sin(a[0]), np.cos(a[0])
    return (s, c * a[1]), (c, -s * a[1])


def numpy_ik0(lines, targets):
    """Both branches of the order-0 IK: angles and translations [..., 2, 3, 2]."""
    u1, u2, u3 = ((np.array(l.direction), np.array(l.moment)) for l in lines)
    a = ddot(dcross(u2, u1), dcross(u2, u3))  # (25)
    b = ddot(u1, dcross(u2, u3))  # (26)
    k = dmul(ddot(u1, u2), ddot(u2, u3))
    rr = dadd(dmul(a, a), dmul(b, b))
    R, D = targets[..., 0, 0], targets[..., 1, 0]
    w1 = (R @ u3[0], R @ u3[1] + D @ u3[0])  # (33) w1 = R u3
    Rt, Dt = np.swapaxes(R, -1, -2), np.swapaxes(D, -1, -2)
    w3 = (Rt @ u1[0], Rt @ u1[1] + Dt @ u1[0])  # (36) w3 = R^T u1
    c0 = ddot(u1, w1)
    c = (c0[0] - k[0], c0[1] - k[1])  # (27)
    cc = dmul(c, c)
    d2 = np.maximum(rr[0] - cc[0], 0.0)
    d = np.sqrt(d2)
    d = (d, (rr[1] - cc[1]) / (2 * d))  # (29)
    u2xu3, u1xu2 = dcross(u2, u3), dcross(u1, u2)
    u2xu2xu3, u2xu2xu1 = dcross(u2, u2xu3), dcross(u2, dcross(u2, u1))
    u1xw1, u3xw3 = dcross(u1, w1), dcross(u3, w3)
    out = np.empty(targets.shape[:-4] + (2, 3, 2))
    for i, s in enumerate((1.0, -1.0)):
        bc, ad, ac, bd = dmul(b, c), dmul(a, d), dmul(a, c), dmul(b, d)
        y = (bc[0] + s * ad[0], bc[1] + s * ad[1])
        x = (ac[0] - s * bd[0], ac[1] - s * bd[1])
        alpha2 = datan2(y, x)  # (28)
        sn, cs = dsincos(alpha2)
        vers = (1.0 - cs[0], -cs[1])
        one = np.ones_like(sn[0]), np.zeros_like(sn[0])
        bcast = lambda v: (np.broadcast_to(v[0], sn[0].shape + (3,)), np.broadcast_to(v[1], sn[0].shape + (3,)))
        v1 = dadd(dscale(one, bcast(u3)), dscale(sn, bcast(u2xu3)), dscale(vers, bcast(u2xu2xu3)))  # (31)
        v3 = dadd(dscale(one, bcast(u1)), dscale(sn, bcast(u1xu2)), dscale(vers, bcast(u2xu2xu1)))  # (35)
        y1 = ddot(v1, u1xw1)
        alpha1 = datan2((-y1[0], -y1[1]), ddot(dcross(bcast(u1), v1), u1xw1))  # (34)
        alpha3 = datan2(ddot(v3, u3xw3), ddot(dcross(bcast(u3), v3), u3xw3))  # (37)
        for j, q in enumerate((alpha1, alpha2, alpha3)):
            out[..., i, j, 0], out[..., i, j, 1] = q
    return out


def wrap(x):
    return (x + math.pi) % (2 * math.pi) - math.pi


def best_of(f, repeats):
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100_000)
    ap.add_argument("--order", type=int, default=3)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--single", type=int, default=20_000, help="targets for the one-call-per-target timing")
    ap.add_argument("--opw", default=str(pathlib.Path(__file__).resolve().parent.parent / "examples" / "kuka_kr6_r700_sixx.toml"),
                    help="OPW robot TOML for the OpwArm.ik timing")
    args = ap.parse_args()
    n, k = args.n, args.order + 1
    rng = np.random.default_rng(1)
    lines, _ = hmd.paper_example()
    chain = hmd.Chain3C(lines)

    # Joint trajectories (Taylor coefficients), their targets by forward kinematics.
    q = rng.uniform(-1, 1, size=(n, 3, 2, max(k, 3)))
    q[..., 0, 0] *= math.pi
    targets = np.ascontiguousarray(chain.fk(q[..., :k]))
    print(f"hmd bindings benchmark: {n} targets, order {args.order}, best of {args.repeats}; "
          f"Python {platform.python_version()}, NumPy {np.__version__}, {platform.machine()}")

    us = 1e6 / n
    # The Python call and the Rust loop alternate, so that load changes hit both alike.
    t_py = t_py_nc = t_rs = t_rs_nc = math.inf
    for _ in range(args.repeats):
        t_py = min(t_py, best_of(lambda: chain.ik(targets), 1) * us)
        t_rs = min(t_rs, _hmd._ik_loop_seconds(chain, targets, 1, True) * 1e6)
        t_py_nc = min(t_py_nc, best_of(lambda: chain.ik(targets, check=False), 1) * us)
        t_rs_nc = min(t_rs_nc, _hmd._ik_loop_seconds(chain, targets, 1, False) * 1e6)
    m = min(args.single, n)
    one = [targets[i] for i in range(m)]
    t_single = best_of(lambda: [chain.ik(t) for t in one], max(1, args.repeats // 2)) * 1e6 / m
    print(f"  chain.ik(batch), from Python         {t_py:8.3f} us/target  (check=False: {t_py_nc:.3f})")
    print(f"  the same loop timed inside Rust      {t_rs:8.3f} us/target  (check=False: {t_rs_nc:.3f})")
    print(f"  binding overhead on the batch        {t_py - t_rs:8.3f} us/target  ({100 * (t_py / t_rs - 1):.1f} %)")
    print(f"  chain.ik(one target), {m} calls  {t_single:8.3f} us/target  (overhead {t_single - t_rs:.3f} us/call)")

    # Pure NumPy: order-0 IK at t - h, t, t + h (poses from the joint polynomials).
    h = 1e-4
    qt = [q[..., 0] + q[..., 1] * s + q[..., 2] * s * s for s in (-h, 0.0, h)]
    poses0 = np.stack([chain.fk(x[..., None]) for x in qt])  # [3, n, 3, 3, 2, 1]
    ref0 = chain.ik(poses0[1])[0][..., 0]
    np_ref0 = numpy_ik0(lines, poses0[1])
    dq = np_ref0 - ref0
    dq[..., 0] = wrap(dq[..., 0])
    ok = np.isfinite(ref0).all(axis=(-1, -2))
    print(f"  (NumPy order-0 IK vs hmd order 0: max difference {np.abs(dq[ok]).max():.1e})")

    def numpy_fd():
        s = numpy_ik0(lines, poses0)
        vel = wrap(s[2] - s[0]) / (2 * h)
        vel[..., 1] = (s[2][..., 1] - s[0][..., 1]) / (2 * h)
        acc = (wrap(s[2] - s[1]) - wrap(s[1] - s[0])) / (h * h)
        acc[..., 1] = (s[2][..., 1] - 2 * s[1][..., 1] + s[0][..., 1]) / (h * h)
        return s[1], vel, acc

    t_np = best_of(numpy_fd, args.repeats) * us
    targets2 = np.ascontiguousarray(chain.fk(q[..., :3]))
    t_py2 = best_of(lambda: chain.ik(targets2), args.repeats) * us
    _, vel, acc = numpy_fd()
    j2, s2 = chain.ik(targets2)
    # Accuracy against the true rates q' = c1, q'' = 2 c2, on the branch that recovers q.
    truth_v, truth_a = q[..., 1], 2 * q[..., 2]

    def err(v, a):
        e = np.maximum(np.abs(v - truth_v[:, None]).max(axis=(-1, -2)), np.abs(a - truth_a[:, None]).max(axis=(-1, -2)))
        e = np.where(np.isfinite(e), e, np.inf).min(axis=1)
        return np.median(e), np.quantile(e, 0.99)

    e_fd = err(vel, acc)
    e_hmd = err(j2[..., 1], 2 * j2[..., 2])
    print(f"  NumPy: order-0 IK at t-h, t, t+h + central differences (velocity, acceleration)")
    print(f"                                       {t_np:8.3f} us/target  (h = {h:g}; error median {e_fd[0]:.1e}, 99% {e_fd[1]:.1e})")
    print(f"  chain.ik, order 2 (same rates, exact)  {t_py2:6.3f} us/target  (error median {e_hmd[0]:.1e}, 99% {e_hmd[1]:.1e})")
    print(f"  hmd order 2 is {t_np / t_py2:.1f}x faster than the NumPy finite differences")

    # An OPW arm, all 8 branches: joint jets (du = 0), their targets by forward kinematics.
    arm = hmd.load_robot(args.opw)
    qo = rng.uniform(-1, 1, size=(n, 6, 2, k))
    qo[:, :, 1] = 0.0
    qo[:, :, 0, 0] *= math.pi
    to = np.ascontiguousarray(arm.fk(qo))
    t_opw = best_of(lambda: arm.ik(to), args.repeats) * us
    t_opw_nc = best_of(lambda: arm.ik(to, check=False), args.repeats) * us
    print(f"  OpwArm.ik(batch), 8 branches ({pathlib.Path(args.opw).stem})")
    print(f"                                       {t_opw:8.3f} us/target  (check=False: {t_opw_nc:.3f})")


if __name__ == "__main__":
    main()
