"""hmd.OpwArm: forward kinematics against a NumPy product of exponentials in Taylor
arithmetic (written here from the arm's documented geometry), and ik -> fk round trips
at orders 0-8 on the shipped example arms (read with hmd.load_robot).

A branch reported valid must be a solution: the NumPy forward kinematics of its joints
reproduces the target's pose series. The branch of the generating configuration (the
one whose angles are nearest the truth) must equal the truth to 1e-9 whenever it is
valid; the status rule is order-aware (hmd-runtime's OPW docs), so near singularities
it rejects branches, more at higher orders, and the test counts the accepted ones.
"""

import math

import numpy as np
import pytest

import hmd
from helpers import (
    EXAMPLES,
    angle_diff,
    joint_error,
    opw_arm_data,
    opw_model_angles,
    opw_pose_series,
    random_opw_joints,
    series_to_derivatives,
)

ARMS = ["kuka_kr6_r700_sixx", "abb_irb2400_10", "fanuc_r2000ib_200r", "staubli_tx40"]
TOL = 1e-9  # OPW_ACCURACY: relative to max(1, |value|)
N = 40


@pytest.fixture(scope="module", params=ARMS)
def arm(request):
    a = hmd.load_robot(EXAMPLES / f"{request.param}.toml")
    assert isinstance(a, hmd.OpwArm)
    return a


def relative_pose_error(g, ref):
    """Largest |g - ref| per target [n, K, 4, 4], relative to the reference's largest
    entry (at least 1)."""
    axes = (-3, -2, -1)
    return np.abs(g - ref).max(axis=axes) / np.maximum(np.abs(ref).max(axis=axes), 1.0)


@pytest.mark.parametrize("order", [0, 1, 3, 8])
def test_fk_matches_numpy_product_of_exponentials(arm, order):
    k = order + 1
    rng = np.random.default_rng(50 + order)
    q = random_opw_joints(rng, k, N)
    params, offsets, signs = opw_arm_data(arm)
    ref = series_to_derivatives(opw_pose_series(params, offsets, signs, q[:, :, 0, :]))
    got = hmd.pose_derivatives_from_hyper_state(arm.fk(q))
    assert got.shape == (N, k, 4, 4)
    assert relative_pose_error(got, ref).max() < 1e-13 * 10**order


def test_fk_of_the_kuka_home_pose():
    # KR6 R700 sixx in ROS-Industrial joint coordinates, all joints 0: the arm points
    # forward (joint 2 offset -pi/2); pose computed by hand from the file's parameters.
    arm = hmd.load_robot(EXAMPLES / "kuka_kr6_r700_sixx.toml")
    g = hmd.pose_derivatives_from_hyper_state(arm.fk(np.zeros((6, 2, 1))))[0]
    # Model angles q = sign * 0 - offset = (0, pi/2, 0, 0, 0, 0): joint 2 turns the
    # upright arm by pi/2 about y (z -> x, x -> -z): joint 3 at (a1 + c2, 0, c1), the
    # wrist centre (a2, 0, c3) further, i.e. (c3, 0, -a2), the flange c4 beyond along x.
    a1, a2, c1, c2, c3, c4 = 0.025, -0.035, 0.400, 0.315, 0.365, 0.080
    np.testing.assert_allclose(g[:3, 3], [a1 + c2 + c3 + c4, 0.0, c1 - a2], atol=1e-15)
    np.testing.assert_allclose(g[:3, :3], [[0, 0, 1], [0, 1, 0], [-1, 0, 0]], atol=1e-15)


@pytest.mark.parametrize("order", range(9))
def test_ik_fk_round_trip(arm, order):
    k = order + 1
    rng = np.random.default_rng(100 + order)
    truth = random_opw_joints(rng, k, N)
    target = arm.fk(truth)
    joints, status = arm.ik(target)
    assert joints.shape == (N, 8, 6, 2, k) and status.shape == (N, 8)
    assert joints.dtype == np.float64 and status.dtype == np.uint32
    # Revolute joints: the dual parts are exactly zero.
    assert np.all(joints[:, :, :, 1, :] == 0.0)
    valid = hmd.valid(status)
    params, offsets, signs = opw_arm_data(arm)
    ref = opw_pose_series(params, offsets, signs, truth[:, :, 0, :])
    for b in range(8):
        ok = valid[:, b]
        if not ok.any():
            continue
        got = opw_pose_series(params, offsets, signs, joints[ok, b, :, 0, :])
        res = relative_pose_error(got, ref[ok])
        assert np.all(res <= TOL), (b, res)
        angles = joints[ok, b, :, 0, 0]
        assert np.all(np.abs(angles) <= math.pi + 1e-15)
        # Wrist slots: model q5 in [0, pi] without flip (even slots), [-pi, 0] with flip.
        q5 = angle_diff(opw_model_angles(arm, angles)[:, 4], 0.0)
        assert np.all(q5 >= -1e-12) if b % 2 == 0 else np.all(q5 <= 1e-12), (b, q5)
    # The generating configuration's branch: nearest in angle (coefficient 0).
    dist = np.abs(angle_diff(joints[:, :, :, 0, 0], truth[:, None, :, 0, 0])).max(axis=2)
    carrier = np.argmin(np.where(np.isfinite(dist), dist, np.inf), axis=1)
    idx = np.arange(N)
    assert np.all(dist[idx, carrier] < 1e-6)  # the configuration is found at every order
    carried = valid[idx, carrier]
    err = joint_error(joints[idx, carrier], truth)
    assert np.all(err[carried] <= TOL), (err[carried], status[carried])
    # Observed 36-40 of 40 at order 0, 24-31 at orders 1-3, 6-28 at 4-8 (seeded).
    least = 36 if order == 0 else 15 if order <= 3 else 3
    assert carried.sum() >= least, f"order {order}: {carried.sum()} of {N} carriers valid"


def test_conditioning_shape_and_bounds(arm):
    rng = np.random.default_rng(3)
    target = arm.fk(random_opw_joints(rng, 2, 10))
    c = arm.conditioning(target)
    assert c.shape == (10, 8, 2)
    assert np.all((c >= 0) & (c <= 1 + 1e-12))
    # The wrist measure is |sin q5| of the slot's own angles.
    joints, status = arm.ik(target)
    q5 = opw_model_angles(arm, joints[..., 0, 0])[..., 4]
    ok = hmd.valid(status)
    np.testing.assert_allclose(c[..., 1][ok], np.abs(np.sin(q5))[ok], atol=1e-12)


def test_order_truncates(arm):
    # Truncated Taylor arithmetic: solving at a lower order from the first order + 1
    # coefficients gives the lower coefficients of the full solve.
    rng = np.random.default_rng(4)
    target = arm.fk(random_opw_joints(rng, 5, 8))
    j4, s4 = arm.ik(target)
    j2, s2 = arm.ik(target, order=2)
    assert j2.shape == (8, 8, 6, 2, 3)
    np.testing.assert_array_equal(j2, arm.ik(target[..., :3])[0])
    both = hmd.valid(s4) & hmd.valid(s2)
    np.testing.assert_allclose(j2[both], j4[both][..., :3], rtol=0, atol=1e-12)


def test_batch_equals_one_by_one():
    arm = hmd.load_robot(EXAMPLES / "abb_irb2400_10.toml")
    rng = np.random.default_rng(5)
    targets = arm.fk(random_opw_joints(rng, 4, 6).reshape(2, 3, 6, 2, 4))
    targets[1, 0, 2, 1, 1, 3] = np.nan  # a bad entry does not disturb the others
    joints, status = arm.ik(targets)
    assert joints.shape == (2, 3, 8, 6, 2, 4) and status.shape == (2, 3, 8)
    for i in np.ndindex(2, 3):
        j1, s1 = arm.ik(targets[i])
        assert j1.shape == (8, 6, 2, 4) and s1.shape == (8,)
        np.testing.assert_array_equal(joints[i], j1)
        np.testing.assert_array_equal(status[i], s1)
    assert not np.any(status[1, 0] & hmd.FINITE)
    others = np.delete(status.reshape(6, 8), 3, axis=0)
    assert np.all((others & hmd.FINITE).any(axis=1)) and hmd.valid(others).sum() >= 20
    fk = arm.fk(joints[:, :, 0])
    assert fk.shape == (2, 3, 3, 3, 2, 4)
    for i in np.ndindex(2, 3):
        np.testing.assert_array_equal(fk[i], arm.fk(joints[i][0]))


def test_ik_against_finite_differences():
    # NumPy only: the flange pose along q(t) = q0 + q1 t, solved at order 0 at t = +-h,
    # gives joint rates by central differences; one order-1 ik gives them at once.
    arm = hmd.load_robot(EXAMPLES / "staubli_tx40.toml")
    rng = np.random.default_rng(6)
    params, offsets, signs = opw_arm_data(arm)
    q = random_opw_joints(rng, 2, 20)[:, :, 0, :]
    h = 1e-5

    def pose_target(t):
        g = opw_pose_series(params, offsets, signs, (q[..., 0] + t * q[..., 1])[..., None])
        return hmd.hyper_state_from_pose_derivatives(g)

    jp, sp = arm.ik(pose_target(h))
    jm, sm = arm.ik(pose_target(-h))
    g1 = series_to_derivatives(opw_pose_series(params, offsets, signs, q))
    j1, s1 = arm.ik(hmd.hyper_state_from_pose_derivatives(g1))
    ok = hmd.valid(sp) & hmd.valid(sm) & hmd.valid(s1)
    assert ok.sum() > 50
    fd = angle_diff(jp[..., 0, 0], jm[..., 0, 0]) / (2 * h)
    rate = j1[..., 0, 1]
    np.testing.assert_allclose(rate[ok], fd[ok], rtol=0, atol=1e-5 * np.abs(rate[ok]).max())


def test_gil_is_released_during_ik():
    import threading
    import time

    arm = hmd.load_robot(EXAMPLES / "kuka_kr6_r700_sixx.toml")
    rng = np.random.default_rng(9)
    targets = np.concatenate([arm.fk(random_opw_joints(rng, 9, 1000))] * 20)  # 2e4 order-8 targets
    window = {}

    def work():
        window["start"] = time.perf_counter()
        arm.ik(targets, check=False)
        window["end"] = time.perf_counter()

    worker = threading.Thread(target=work)
    ticks = []
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
    worker.join()
    start, end = window["start"], window["end"]
    assert end - start > 0.03, "the call is too short to test"
    lo, hi = start + 0.25 * (end - start), end - 0.25 * (end - start)
    inside = sum(lo < t < hi for t in ticks)
    assert inside > 100, f"main thread ran {inside} times during {end - start:.3f} s of ik"
