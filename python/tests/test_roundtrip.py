"""Round trips on random chains, orders 0 to 10: forward kinematics of random joint
trajectories, then the inverse recovers the joints on one valid branch, and both valid
branches reproduce the target.

Conditioning (as in hmd-runtime/tests/roundtrip.rs): near the singular set (d -> 0,
Eq. 29) and the degenerate set (R u3 -> +-u1, Eq. 22) the inverse map is
ill-conditioned, more so at higher orders. With m = min(d / sqrt(a^2 + b^2), |u1 x R u3|)
computed here with NumPy, the joints are checked at 1e-9 where m >= 0.035 K and against
the widened tolerance 10 * 1e-9 * (0.035 K / m)^(2K) elsewhere (counted, a minority).
"""

import numpy as np
import pytest

import hmd
from helpers import conditioning, joint_error, random_chain, random_joints

TOL = 1e-9
CASES = 40


@pytest.mark.parametrize("order", range(11))
def test_fk_then_ik_recovers_the_joints(order):
    k = order + 1
    rng = np.random.default_rng(1000 + order)
    widened = 0
    for _ in range(CASES // 4):
        chain = random_chain(rng)
        truth = random_joints(rng, k, n=4)  # a batch of 4 trajectories per chain
        target = chain.fk(truth)
        assert target.shape == (4, 3, 3, 2, k)
        joints, status = chain.ik(target)
        assert joints.shape == (4, 2, 3, 2, k) and status.shape == (4, 2)
        d, nondeg = conditioning(chain, target[:, :, :, 0, 0])
        m = np.minimum(d, nondeg)
        # Chain3C.conditioning agrees with this independent computation.
        np.testing.assert_allclose(chain.conditioning(target), np.stack([d, nondeg], -1), rtol=0, atol=1e-12)
        # Every branch is valid away from the singular / degenerate sets themselves.
        assert np.all(hmd.valid(status) | (m[:, None] < 1e-4)), (status, m)
        tol = np.where(m >= 0.035 * k, TOL, 10 * TOL * (0.035 * k / m) ** (2 * k))
        widened += int(np.sum(m < 0.035 * k))
        tscale = np.maximum(np.abs(target).max(axis=(1, 2, 3, 4)), 1.0)
        for b in range(2):
            ok = hmd.valid(status[:, b])
            fk = chain.fk(joints[:, b])
            res = np.abs(fk - target).max(axis=(1, 2, 3, 4)) / tscale
            assert np.all(res[ok] <= tol[ok]), (b, res, tol)
        err = np.where(hmd.valid(status), np.stack(
            [joint_error(joints[:, b], truth) for b in range(2)], axis=1), np.inf)
        best = err.min(axis=1)
        assert np.all(best <= tol), (best, tol, m)
    assert widened <= CASES // 2, f"{widened} of {CASES} cases ill-conditioned"
