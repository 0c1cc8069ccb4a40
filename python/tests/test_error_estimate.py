"""ik_with_error: the error estimate per branch, for both status rules (3C chains) and
for OPW arms; checked against ik itself and against forward kinematics of the result
(residuals computed with the package's fk, the joints from independent random draws)."""

import numpy as np

import hmd
from helpers import EXAMPLES, random_chain, random_joints, random_opw_joints

TOL = 1e-9


def relative_residual(chain, joints, targets):
    """max |fk(joints) - target| / max(1, |target|) per branch: [..., 2]."""
    out = []
    for b in range(2):
        fk = chain.fk(joints[..., b, :, :, :])
        scale = np.maximum(1.0, np.abs(targets).max(axis=(-4, -3, -2, -1)))
        out.append(np.abs(fk - targets).max(axis=(-4, -3, -2, -1)) / scale)
    return np.stack(out, axis=-1)


def test_conditioning_rule_is_iks():
    rng = np.random.default_rng(11)
    chain = random_chain(rng)
    targets = chain.fk(random_joints(rng, 4, n=60).reshape(6, 10, 3, 2, 4))
    joints, status = chain.ik(targets)
    j2, s2, error = chain.ik_with_error(targets)
    np.testing.assert_array_equal(j2, joints)
    np.testing.assert_array_equal(s2, status)
    assert error.shape == (6, 10, 2) and error.dtype == np.float64
    valid = hmd.valid(status)
    assert valid.any() and (~valid).any()
    assert np.all(error[valid] <= TOL)
    # A branch over the tolerance is never valid.
    assert not np.any(valid & ~(error <= TOL))


def test_running_bound_accepts_more_and_stays_accurate():
    rng = np.random.default_rng(12)
    chain = random_chain(rng)
    order = 6
    targets = chain.fk(random_joints(rng, order + 1, n=200))
    joints, status = chain.ik(targets)
    jt, st, et = chain.ik_with_error(targets, tracked=True)
    np.testing.assert_array_equal(jt, joints)  # the same joints, bit for bit
    plain, tracked = hmd.valid(status), hmd.valid(st)
    # Two different rules: neither accepts a superset of the other, but the running
    # bound accepts many more, and the few branches only the conditioning rule accepts
    # sit close to the tolerance under both rules.
    assert tracked.sum() > 1.2 * plain.sum(), (tracked.sum(), plain.sum())
    only_plain = plain & ~tracked
    assert only_plain.sum() <= 0.05 * plain.sum(), only_plain.sum()
    _, _, ec = chain.ik_with_error(targets)
    assert np.all(ec[only_plain] > TOL / 100) and np.all(et[only_plain] < 100 * TOL)
    assert np.all(et[tracked] <= TOL)
    # Valid branches reproduce their target (an independent check of the joints).
    res = relative_residual(chain, jt, targets)
    assert np.all(res[tracked] <= 1e-8), res[tracked].max()
    # Where both are finite the running bound is the smaller on most targets at order 6.
    both = np.isfinite(ec) & np.isfinite(et)
    assert (et[both] < ec[both]).mean() > 0.6


def test_opw_error_estimate():
    arm = hmd.load_robot(EXAMPLES / "kuka_kr6_r700_sixx.toml")
    rng = np.random.default_rng(13)
    targets = arm.fk(random_opw_joints(rng, 4, 30))
    joints, status = arm.ik(targets)
    j2, s2, error = arm.ik_with_error(targets)
    np.testing.assert_array_equal(j2, joints)
    np.testing.assert_array_equal(s2, status)
    assert error.shape == (30, 8)
    valid = hmd.valid(status)
    assert valid.any()
    assert np.all(error[valid] <= TOL)
    unreachable = (status & hmd.REACHABLE) == 0
    assert np.all(np.isinf(error[unreachable]))


def test_opw_running_bound_near_the_wrist_singularity():
    """Targets with q5 at 10^-u, u in [0.5, 4]: the conditioning rule rejects most at
    order 3, the running bound (tracked=True) accepts many more, and those it accepts
    reproduce their target (validity is accuracy for the given target: its rounding,
    amplified near the singularity, may move the exact solution off the generating
    joints, so they are not the reference here)."""
    arm = hmd.load_robot(EXAMPLES / "kuka_kr6_r700_sixx.toml")
    rng = np.random.default_rng(14)
    n, k = 200, 4
    q = random_opw_joints(rng, k, n)
    q[:, 4, 0, 0] = 10.0 ** -rng.uniform(0.5, 4.0, size=n)
    targets = arm.fk(q)
    j_rule, s_rule, e_rule = arm.ik_with_error(targets)
    j_run, s_run, e_run = arm.ik_with_error(targets, tracked=True)
    np.testing.assert_array_equal(j_run, j_rule)  # the same joints, bit for bit
    rule, run = hmd.valid(s_rule), hmd.valid(s_run)
    assert run.sum() > 1.4 * rule.sum(), (run.sum(), rule.sum())
    assert np.all(e_run[run] <= TOL) and not np.any(run & ~(e_run <= TOL))
    # What the rule accepts, the running bound accepts here too.
    assert not np.any(rule & ~run)
    # The accepted slots reproduce their targets.
    for slot in range(8):
        fk = arm.fk(j_run[:, slot])
        scale = np.maximum(1.0, np.abs(targets).max(axis=(-4, -3, -2, -1)))
        res = np.abs(fk - targets).max(axis=(-4, -3, -2, -1)) / scale
        assert np.all(res[run[:, slot]] <= 1e-8), res[run[:, slot]].max()
