"""Round trips on random chains, orders 0 to 10: forward kinematics of random joint
trajectories, then the inverse; a branch reported valid is accurate.

The status is order-aware (hmd-runtime's status rule): near the singular set (d -> 0,
Eq. 29) and the degenerate set (R u3 -> +-u1, Eq. 22) the higher coefficients lose
accuracy, and a branch is valid only when its estimated error is below 1e-9. So the
test asserts, for every valid branch, that its forward kinematics reproduces the target
and, for the branch that carries the generating trajectory, that it equals the truth to
1e-9 (relative to the largest coefficient); it counts the rejected ones (the rule's
false rejects grow with the order, see the README's status table).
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
    accepted = 0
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
        valid = hmd.valid(status)
        tscale = np.maximum(np.abs(target).max(axis=(1, 2, 3, 4)), 1.0)
        for b in range(2):
            ok = valid[:, b]
            fk = chain.fk(joints[:, b])
            res = np.abs(fk - target).max(axis=(1, 2, 3, 4)) / tscale
            assert np.all(res[ok] <= 10 * TOL), (b, res, ok)
        err = np.stack([joint_error(joints[:, b], truth) for b in range(2)], axis=1)
        carrier = np.argmin(err, axis=1)
        carried = valid[np.arange(4), carrier]
        assert np.all(err[np.arange(4), carrier][carried] <= TOL), (err, status, m)
        accepted += int(np.sum(carried))
    # The rule's rejections grow with the order (README's status table: about 1 % of
    # random branches at order 0, 25 % at order 3, 90 % at order 10).
    least = CASES * 3 // 4 if order == 0 else CASES // 2 if order <= 3 else 1
    assert accepted >= least, f"order {order}: {accepted} of {CASES} carriers valid"
