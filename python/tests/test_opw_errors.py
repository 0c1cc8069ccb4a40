"""hmd.OpwArm on bad input: ValueError with hmd-runtime's messages, the same shape,
dtype, order and NaN handling as Chain3C, never a crash."""

import numpy as np
import pytest

import hmd
from helpers import random_opw_joints

KUKA = dict(a1=0.025, a2=-0.035, b=0.0, c1=0.400, c2=0.315, c3=0.365, c4=0.080)


@pytest.fixture(scope="module")
def kuka():
    arm = hmd.OpwArm(
        **KUKA,
        offsets=[0.0, -np.pi / 2, 0.0, 0.0, 0.0, 0.0],
        sign_corrections=[-1, 1, 1, -1, 1, -1],
    )
    target = arm.fk(random_opw_joints(np.random.default_rng(1), 4, 3))
    return arm, target


def with_(**changes):
    return {**KUKA, **changes}


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (with_(a1=np.nan), r"^OPW parameter a1 is not finite$"),
        (with_(c4=np.inf), r"^OPW parameter c4 is not finite$"),
        (with_(c2=0.0), r"^OPW parameter c2 = 0 must be positive \(at least .*\): it is the length from joint 2 to joint 3$"),
        (with_(c2=-0.3), r"c2 = -0.3 must be positive"),
        (with_(a2=0.0, c3=0.0), r"^OPW parameters a2 = 0, c3 = 0: the distance sqrt\(a2\^2 \+ c3\^2\) from joint 3 to the wrist centre must be positive"),
        (dict(KUKA, offsets=[0, 0, np.nan, 0, 0, 0]), r"^OPW parameter offset of joint 3 is not finite$"),
        (dict(KUKA, offsets=[0, 0, 0, 0, 0]), r"offsets must have 6 values, one per joint \(shape \(6,\)\), got shape \(5,\)"),
        (dict(KUKA, offsets="abc"), r"offsets must be an array of real numbers"),
        (dict(KUKA, sign_corrections=[1, 1, 2, 1, 1, 1]), r"^OPW sign correction of joint 3 is 2, must be \+1 or -1$"),
        (dict(KUKA, sign_corrections=[1, 1, 1, 1, 1, 0]), r"^OPW sign correction of joint 6 is 0, must be \+1 or -1$"),
        (dict(KUKA, sign_corrections=[1, 0.5, 1, 1, 1, 1]), r"^OPW sign correction of joint 2 is 0.5, must be \+1 or -1$"),
        (dict(KUKA, sign_corrections=[1, 1, 1, 1, 1, 300]), r"^OPW sign correction of joint 6 is 300.0, must be \+1 or -1$"),
        (dict(KUKA, sign_corrections=[1] * 7), r"sign_corrections must have 6 values"),
    ],
)
def test_constructor_errors(kwargs, message):
    with pytest.raises(ValueError, match=message):
        hmd.OpwArm(**kwargs)


def test_constructor_types_and_defaults():
    with pytest.raises(TypeError):
        hmd.OpwArm(**with_(a1="x"))
    with pytest.raises(TypeError):
        hmd.OpwArm(0.1, 0.0, 0.0, 0.4)  # c2, c3, c4 missing
    arm = hmd.OpwArm(0.025, -0.035, 0, 0.4, 0.315, 0.365, 0.08)  # positional, ints ok
    assert arm == hmd.OpwArm(**KUKA)
    assert arm.offsets == [0.0] * 6 and arm.sign_corrections == [1] * 6
    assert (arm.a1, arm.a2, arm.b, arm.c1, arm.c2, arm.c3, arm.c4) == tuple(KUKA.values())
    # Offsets are wrapped into (-pi, pi]; float sign corrections +-1.0 are accepted.
    w = hmd.OpwArm(**KUKA, offsets=[3 * np.pi / 2, -np.pi, np.pi, 0, 0, 7.0], sign_corrections=[1.0, -1.0, 1, 1, 1, 1])
    np.testing.assert_allclose(w.offsets, [-np.pi / 2, np.pi, np.pi, 0, 0, 7.0 - 2 * np.pi], atol=1e-15)
    assert w.sign_corrections == [1, -1, 1, 1, 1, 1]
    assert arm != w


def test_joint_lines():
    arm = hmd.OpwArm(**KUKA)
    lines = arm.joint_lines()
    assert len(lines) == 6
    np.testing.assert_allclose([l.direction for l in lines], [[0, 0, 1], [0, 1, 0], [0, 1, 0], [0, 0, 1], [0, 1, 0], [0, 0, 1]])
    # Joint 2 passes through (a1, 0, c1), joint 5 through the wrist centre.
    np.testing.assert_allclose(lines[1].moment, np.cross([0.025, 0, 0.4], [0, 1, 0]), atol=1e-16)
    np.testing.assert_allclose(lines[4].moment, np.cross([-0.01, 0, 1.08], [0, 1, 0]), atol=1e-15)


@pytest.mark.parametrize(
    "shape, message",
    [
        ((3, 3, 4), r"targets must have shape \(\.\.\., 3, 3, 2, K\).*got \(3, 3, 4\)"),
        ((4, 4, 2, 3), r"got \(4, 4, 2, 3\)"),
        ((3, 3, 2, 0), r"no coefficients \(K = 0\)"),
        ((3, 3, 2, 12), r"order 11 is not supported: orders 0 to 10"),
        ((), r"got \(\)"),
    ],
)
def test_ik_shape_errors(kuka, shape, message):
    arm, _ = kuka
    with pytest.raises(ValueError, match=message):
        arm.ik(np.zeros(shape))


def test_ik_order_and_dtype_errors(kuka):
    arm, target = kuka
    with pytest.raises(ValueError, match="order 11 is not supported: orders 0 to 10"):
        arm.ik(target, order=11)
    with pytest.raises(ValueError, match="order -1 is not supported"):
        arm.ik(target, order=-1)
    with pytest.raises(ValueError, match="order 4 needs 5 coefficients in the last axis of targets, got 4"):
        arm.ik(target, order=4)
    with pytest.raises(TypeError):
        arm.ik(target, order=1.5)
    for dtype in ("complex128", "bool", "object"):
        with pytest.raises(ValueError, match="targets must be an array of real numbers"):
            arm.ik(target.astype(dtype))
    ref = arm.ik(target)
    for t in (target.astype(">f8"), target.tolist(), np.asfortranarray(target), np.stack([target, target])[::-1][0]):
        got = arm.ik(t)
        np.testing.assert_array_equal(got[0], ref[0])
        np.testing.assert_array_equal(got[1], ref[1])


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_non_finite_targets_are_status_flags(kuka, bad):
    arm, target = kuka
    batch = target.copy()
    batch[1, 0, 2, 1, 0] = bad
    joints, status = arm.ik(batch)
    assert np.all(status[1] & hmd.FINITE == 0) and not hmd.valid(status[1]).any()
    for i in (0, 2):
        np.testing.assert_array_equal(joints[i], arm.ik(target[i])[0])
    c = arm.conditioning(batch)
    assert np.isnan(c[1]).all() and not np.isnan(c[[0, 2]]).any()


def test_bad_targets_are_errors_that_name_them(kuka):
    arm, target = kuka
    batch = np.stack([target, target])  # (2, 3, 3, 3, 2, 4)
    batch[1, 2, 0, 1, 0, 2] += 1e-3
    with pytest.raises(ValueError, match=r"^targets\[1, 2\]: target is not orthogonal: \(R R\^T - I\)"):
        arm.ik(batch)
    joints, status = arm.ik(batch, check=False)
    assert joints.shape == (2, 3, 8, 6, 2, 4) and status.shape == (2, 3, 8)
    t = target[0].copy()
    t[0] *= -1
    with pytest.raises(ValueError, match=r"^targets: target rotation is improper"):
        arm.ik(t)
    bad = target[:1].copy()
    bad[0, 0, 0, 0, 0] = 2.0
    with pytest.raises(ValueError, match=r"^targets\[0\]: target is not orthogonal"):
        arm.conditioning(bad)


def test_unreachable_target_is_a_status(kuka):
    arm, _ = kuka
    # The flange 5 m away: no branch reaches it; flagged, not raised.
    t = np.zeros((3, 3, 2, 1))
    t[:, :, 0, 0] = np.eye(3)
    p = np.array([5.0, 0.0, 0.4])
    px = np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
    t[:, :, 1, 0] = px  # D = (rho x) R with R = I
    _, status = arm.ik(t)
    assert not np.any(status & hmd.REACHABLE) and not hmd.valid(status).any()


def test_fk_errors_and_empty_batches(kuka):
    arm, _ = kuka
    with pytest.raises(ValueError, match=r"joints must have shape \(\.\.\., 6, 2, K\).*got \(3, 2, 4\)"):
        arm.fk(np.zeros((3, 2, 4)))
    with pytest.raises(ValueError, match="order 11 is not supported"):
        arm.fk(np.zeros((6, 2, 12)))
    with pytest.raises(ValueError, match="joints must be an array of real numbers"):
        arm.fk(np.zeros((6, 2, 2), dtype=complex))
    assert np.isnan(arm.fk(np.full((6, 2, 2), np.nan))).all()
    j, s = arm.ik(np.zeros((0, 4, 3, 3, 2, 2)))
    assert j.shape == (0, 4, 8, 6, 2, 2) and s.shape == (0, 4, 8)
    assert arm.fk(np.zeros((0, 6, 2, 3))).shape == (0, 3, 3, 2, 3)
