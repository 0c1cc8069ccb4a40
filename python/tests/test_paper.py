"""The paper's example: Fig. 2 (Taylor coefficients) and Table 1 (time derivatives),
values transcribed from the paper, and hmd.paper_example() against
shared/vectors/paper_example.json when that file is present."""

import json
import math

import numpy as np
import pytest

import hmd
from helpers import TAU, angle_diff, shared_dir

# Fig. 2, as printed (about 9 significant digits): [branch][joint] = (re, du), Taylor
# coefficients of eps^0..eps^3.
FIG2 = [
    [
        ([3.141592654, 6, -1, -3], [-1, -12, 4.828427125, 54]),
        ([-1.910633236, 0, 0, 4.242640687], [-3.138071187, 8.485281374, 24.04163056, -53.033008589]),
        ([1.910633236, 0, -1.414213562, 0], [-5.1045695, -8.485281374, 27.455844123, 32.526911935]),
    ],
    [
        ([0, 6, -1, 3], [1, 0, 38.828427125, -6]),
        ([0, 0, 0, -4.242640687], [0, -8.485281374, -24.04163056, 53.033008589]),
        ([0, 0, -1.414213562, 0], [0, -8.485281374, 27.455844123, 41.012193309]),
    ],
]

# Table 1, time derivatives (alpha, alpha', alpha'', alpha''', d, d', d'', d''') printed
# with 4 decimals, truncated (3.1415 for pi, 5.1045 for 5.10457); the three entries lost
# in print (Solution 1, joint 1) are -18, -1, -12 (ERRATA.md, 3).
TABLE1 = [
    [
        [3.1415, 6.0000, -2.0000, -18.0, -1.0, -12.0, 9.6568, 324.0000],
        [-1.9106, 0.0000, 0.0000, 25.4558, -3.1380, 8.4852, 48.0832, -318.1980],
        [1.9106, 0.0000, -2.8284, 0.0000, -5.1045, -8.4852, 54.9116, 195.1614],
    ],
    [
        [0.0000, 6.0000, -2.0000, 18.0000, 1.0000, 0.0000, 77.6568, -36.0000],
        [0.0000, 0.0000, 0.0000, -25.4558, 0.0000, -8.4852, -48.0832, 318.1980],
        [0.0000, 0.0000, -2.8284, 0.0000, 0.0000, -8.4852, 54.9116, 246.0731],
    ],
]


@pytest.fixture(scope="module")
def solved():
    lines, target = hmd.paper_example()
    chain = hmd.Chain3C(lines)
    joints, status = chain.ik(target)
    return chain, target, joints, status


def test_both_branches_valid(solved):
    _, _, joints, status = solved
    assert joints.shape == (2, 3, 2, 4) and joints.dtype == np.float64
    assert status.shape == (2,) and status.dtype == np.uint32
    assert list(status) == [hmd.VALID, hmd.VALID]
    assert hmd.valid(status).tolist() == [True, True]


def test_fig2_digits(solved):
    _, _, joints, _ = solved
    for b in range(2):
        for j in range(3):
            re, du = (np.array(x, dtype=float) for x in FIG2[b][j])
            got_re, got_du = joints[b, j, 0], joints[b, j, 1]
            # eps^0 of an angle modulo 2 pi (ERRATA.md, 2); ~9 printed digits.
            assert abs(angle_diff(got_re[0], re[0])) < 1e-8, (b, j)
            np.testing.assert_allclose(got_re[1:], re[1:], rtol=1e-8, atol=1e-8)
            np.testing.assert_allclose(got_du, du, rtol=1e-8, atol=1e-8)


def test_table1_derivatives(solved):
    _, _, joints, _ = solved
    fact = np.array([math.factorial(k) for k in range(4)], dtype=float)
    for b in range(2):
        for j in range(3):
            alpha = joints[b, j, 0] * fact
            d = joints[b, j, 1] * fact
            row = np.array(TABLE1[b][j])
            a0 = alpha[0] % TAU
            # The printed angles lie in (-pi, pi]; the table truncates to 4 decimals.
            a0 = a0 - TAU if a0 > math.pi + 1e-9 else a0
            got = np.concatenate([[a0], alpha[1:], d])
            assert np.all(np.abs(got - row) < 1e-4 + 1e-9), (b, j, got, row)


def test_fk_of_both_branches_is_the_target(solved):
    chain, target, joints, _ = solved
    for b in range(2):
        np.testing.assert_allclose(chain.fk(joints[b]), target, rtol=0, atol=1e-12)


def test_paper_example_matches_shared_vectors():
    shared = shared_dir()
    if shared is None:
        pytest.skip("shared/vectors/paper_example.json not found (set HMD_SHARED)")
    data = json.loads((shared / "vectors" / "paper_example.json").read_text())
    lines, target = hmd.paper_example()
    assert target.shape == (3, 3, 2, data["order"] + 1)
    for line, axis in zip(lines, data["axes"]):
        # The JSON prints 15 digits of 1/sqrt(2).
        np.testing.assert_allclose(line.direction, axis["direction"], atol=1e-14)
        np.testing.assert_allclose(line.moment, axis["moment"], atol=1e-14)
    want = np.array(
        [[[e["re"], e["du"]] for e in row] for row in data["target_row_major"]], dtype=float
    )
    np.testing.assert_array_equal(target, want)
    # The printed Fig. 2 in the JSON is the one transcribed above.
    printed = data["solutions_as_printed_in_fig2"]
    for b in range(2):
        for j in range(3):
            np.testing.assert_allclose(printed[b][j]["re"], FIG2[b][j][0], atol=1e-9)
            np.testing.assert_allclose(printed[b][j]["du"], FIG2[b][j][1], atol=1e-9)


def test_paper_example_lower_orders_are_truncations(solved):
    # Coefficients up to eps^n do not depend on the higher ones (truncated Taylor
    # arithmetic): solving at order n < 3 gives the first n + 1 coefficients.
    chain, target, joints, _ = solved
    for n in range(3):
        j, s = chain.ik(target, order=n)
        assert j.shape == (2, 3, 2, n + 1)
        np.testing.assert_allclose(j, joints[..., : n + 1], rtol=0, atol=1e-12)
        assert hmd.valid(s).all()
        j2, _ = chain.ik(np.ascontiguousarray(target[..., : n + 1]))
        np.testing.assert_array_equal(j, j2)
