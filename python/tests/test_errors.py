"""Bad input: ValueError with the Rust API's messages (and where), never a crash; NaN
targets as status flags; dtype conversion and non-contiguous arrays."""

import numpy as np
import pytest

import hmd


@pytest.fixture(scope="module")
def paper():
    lines, target = hmd.paper_example()
    return hmd.Chain3C(lines), target


# ---- Line ----------------------------------------------------------------------------

@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(direction=[np.nan, 0, 0]), "direction is not finite"),
        (dict(direction=[1, 0, 0], moment=[0, np.inf, 0]), "moment is not finite"),
        (dict(direction=[1, 0, 0], point=[0, np.nan, 0]), "point is not finite"),
        (dict(direction=[0, 0, 0]), "direction has zero length"),
        (dict(direction=[1, 0, 0], moment=[1, 0, 0]), "moment is not orthogonal to direction"),
        (dict(direction=[1, 0, 0], moment=[0, 1, 0], point=[0, 0, 1]), "not both"),
        (dict(direction=[1, 0]), r"direction must have 3 components \(shape \(3,\)\), got shape \(2,\)"),
        (dict(direction=[[1, 0, 0]]), r"got shape \(1, 3\)"),
        (dict(direction="abc"), "direction must be an array of real numbers"),
        (dict(direction=[1j, 0, 0]), "got dtype complex128"),
        (dict(direction=[1, 0, 0], moment=[0, 0]), "moment must have 3 components"),
    ],
)
def test_line_errors(kwargs, message):
    with pytest.raises(ValueError, match=message):
        hmd.Line(**kwargs)


def test_line_constructions_agree():
    p = np.array([0.3, -1.0, 2.0])
    u = np.array([0.0, 2.0, 0.0])  # not unit: normalized
    a = hmd.Line(u, point=p)
    b = hmd.Line(u / 2, moment=np.cross(p, u / 2))
    assert a == b
    np.testing.assert_allclose(a.direction, [0, 1, 0])
    # The closest point to the origin is p without its component along the line.
    np.testing.assert_allclose(a.closest_point(), [0.3, 0.0, 2.0], atol=1e-15)
    assert hmd.Line([0, 0, 1]).moment == (0.0, 0.0, 0.0)
    assert "Line(direction=(0.0, 1.0, 0.0)" in repr(a)


# ---- Chain3C -------------------------------------------------------------------------

def test_chain_errors():
    x, y = hmd.Line([1, 0, 0]), hmd.Line([0, 1, 0])
    with pytest.raises(ValueError, match=r"joint 2 is parallel to joint 1"):
        hmd.Chain3C([x, hmd.Line([2, 0, 0], point=[0, 1, 0]), y])
    with pytest.raises(ValueError, match=r"joint 3 is parallel to joint 2"):
        hmd.Chain3C([x, y, hmd.Line([0, -1, 0], point=[1, 0, 0])])
    with pytest.raises(ValueError, match="exactly 3 lines .* got 2"):
        hmd.Chain3C([x, y])
    with pytest.raises(ValueError, match="sequence of 3 hmd.Line"):
        hmd.Chain3C([x, y, "z"])
    c = hmd.Chain3C([x, y, x])  # u1 parallel to u3 is allowed
    assert c.lines == [x, y, x]


# ---- ik: shapes, orders, dtypes ------------------------------------------------------

@pytest.mark.parametrize(
    "shape, message",
    [
        ((3, 3, 4), r"targets must have shape \(\.\.\., 3, 3, 2, K\).*got \(3, 3, 4\)"),
        ((3, 3, 3, 4), r"got \(3, 3, 3, 4\)"),
        ((2, 3, 2, 4), r"got \(2, 3, 2, 4\)"),
        ((5, 3, 3, 1, 4), r"got \(5, 3, 3, 1, 4\)"),
        ((3, 3, 2, 0), r"no coefficients \(K = 0\)"),
        ((3, 3, 2, 12), r"order 11 is not supported: orders 0 to 10"),
        ((), r"got \(\)"),
    ],
)
def test_ik_shape_errors(paper, shape, message):
    chain, _ = paper
    with pytest.raises(ValueError, match=message):
        chain.ik(np.zeros(shape))


def test_ik_order_errors(paper):
    chain, target = paper
    with pytest.raises(ValueError, match="order 11 is not supported: orders 0 to 10"):
        chain.ik(target, order=11)
    with pytest.raises(ValueError, match="order -1 is not supported"):
        chain.ik(target, order=-1)
    with pytest.raises(ValueError, match="order 5 needs 6 coefficients in the last axis of targets, got 4"):
        chain.ik(target, order=5)
    with pytest.raises(TypeError):
        chain.ik(target, order=1.5)


@pytest.mark.parametrize("dtype", ["complex128", "bool", "object", "U3"])
def test_ik_dtype_errors(paper, dtype):
    chain, target = paper
    with pytest.raises(ValueError, match="targets must be an array of real numbers"):
        chain.ik(target.astype(dtype))


@pytest.mark.parametrize("dtype", ["float32", "int64", "int32", "int8", ">f8", "float16"])
def test_ik_converts_real_dtypes(paper, dtype):
    # The paper's target has small integer coefficients: exact in every dtype listed.
    chain, target = paper
    ref = chain.ik(target)
    got = chain.ik(target.astype(dtype))
    np.testing.assert_array_equal(got[0], ref[0])
    np.testing.assert_array_equal(got[1], ref[1])


def test_ik_accepts_nested_lists(paper):
    chain, target = paper
    got = chain.ik(target.tolist())
    np.testing.assert_array_equal(got[0], chain.ik(target)[0])


def test_ik_ragged_list_is_a_value_error(paper):
    chain, _ = paper
    with pytest.raises(ValueError, match="targets must be an array of real numbers"):
        chain.ik([[1.0, 2.0], [3.0]])


def test_non_contiguous_inputs(paper):
    chain, target = paper
    ref_j, ref_s = chain.ik(target)
    # A strided view (every other coefficient of a wider array), a Fortran-order copy,
    # a view with reversed batch axis, and a read-only array.
    wide = np.zeros(target.shape[:-1] + (8,))
    wide[..., ::2] = target
    strided = wide[..., ::2]
    assert not strided.flags.c_contiguous
    fortran = np.asfortranarray(target)
    batch = np.stack([target, target * np.nan, target])[::-1]
    assert batch.strides[0] < 0 and not batch.flags.c_contiguous
    readonly = target.copy()
    readonly.flags.writeable = False
    for t in (strided, fortran, readonly):
        j, s = chain.ik(t)
        np.testing.assert_array_equal(j, ref_j)
        np.testing.assert_array_equal(s, ref_s)
    j, s = chain.ik(batch)
    np.testing.assert_array_equal(j[0], ref_j)
    np.testing.assert_array_equal(j[2], ref_j)
    assert not hmd.valid(s[1]).any()
    # The input is never modified.
    np.testing.assert_array_equal(strided, target)


def test_empty_batch(paper):
    chain, _ = paper
    j, s = chain.ik(np.zeros((0, 5, 3, 3, 2, 3)))
    assert j.shape == (0, 5, 2, 3, 2, 3) and s.shape == (0, 5, 2)
    assert chain.fk(np.zeros((0, 3, 2, 2))).shape == (0, 3, 3, 2, 2)


# ---- ik: bad targets -----------------------------------------------------------------

@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_targets_are_status_flags(paper, bad):
    chain, target = paper
    batch = np.stack([target, target, target])
    batch[1, 2, 0, 1, 3] = bad
    joints, status = chain.ik(batch)
    assert hmd.valid(status[[0, 2]]).all()
    assert not hmd.valid(status[1]).any()
    assert np.all(status[1] & hmd.FINITE == 0)
    ref, _ = chain.ik(target)
    np.testing.assert_array_equal(joints[0], ref)
    np.testing.assert_array_equal(joints[2], ref)


def test_non_orthogonal_target_is_an_error_that_names_it(paper):
    chain, target = paper
    batch = np.stack([np.stack([target] * 3)] * 2)  # shape (2, 3, 3, 3, 2, 4)
    batch[1, 2, 0, 1, 0, 2] += 1e-3
    with pytest.raises(ValueError, match=r"targets\[1, 2\]: target is not orthogonal: \(R R\^T - I\)"):
        chain.ik(batch)
    # check=False solves it anyway (the caller's responsibility).
    joints, status = chain.ik(batch, check=False)
    assert joints.shape == (2, 3, 2, 3, 2, 4)


def test_improper_target_is_an_error(paper):
    chain, target = paper
    t = target.copy()
    t[0] *= -1  # det Re(R) = -1, still orthogonal
    with pytest.raises(ValueError, match=r"^targets: target rotation is improper"):
        chain.ik(t)


def test_unreachable_target_is_a_status(paper):
    chain, _ = paper
    # A pose the chain cannot reach: rotations about z (at the origin) until one
    # violates c^2 <= a^2 + b^2 (Eq. 21); its branches are flagged, not raised.
    found = False
    for th in np.linspace(0, np.pi, 181):
        t = np.zeros((3, 3, 2, 1))
        c, s = np.cos(th), np.sin(th)
        t[:, :, 0, 0] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
        j, st = chain.ik(t)
        if not (st & hmd.REACHABLE).any():
            found = True
            assert not hmd.valid(st).any()
            break
    assert found, "no unreachable rotation about z for the paper's chain"


def test_conditioning_errors_and_nan(paper):
    chain, target = paper
    batch = np.stack([target, target])
    batch[1, 0, 0, 1, 2] = np.nan
    c = chain.conditioning(batch)
    assert c.shape == (2, 2) and np.isnan(c[1]).all() and np.all((c[0] > 0) & (c[0] <= 1))
    bad = batch[:1].copy()
    bad[0, 0, 0, 0, 0] = 2.0
    with pytest.raises(ValueError, match=r"^targets\[0\]: target is not orthogonal"):
        chain.conditioning(bad)
    with pytest.raises(ValueError, match="targets must have shape"):
        chain.conditioning(np.zeros((3, 3, 4)))


# ---- fk, conversions, valid ----------------------------------------------------------

def test_fk_errors(paper):
    chain, _ = paper
    with pytest.raises(ValueError, match=r"joints must have shape \(\.\.\., 3, 2, K\).*got \(2, 2, 4\)"):
        chain.fk(np.zeros((2, 2, 4)))
    with pytest.raises(ValueError, match="order 11 is not supported"):
        chain.fk(np.zeros((3, 2, 12)))
    out = chain.fk(np.full((3, 2, 2), np.nan))  # NaN in, NaN out, no exception
    assert np.isnan(out).all()


def test_pose_conversion_errors():
    g = np.zeros((2, 4, 4))
    g[0] = np.eye(4)
    ok = hmd.hyper_state_from_pose_derivatives(g)
    assert ok.shape == (3, 3, 2, 2)
    bad = np.stack([g, g])
    bad[1, 1, 3, 3] = 1.0
    with pytest.raises(ValueError, match=r"poses\[1\]: pose derivative 1: the last row must be \[0 0 0 0\]"):
        hmd.hyper_state_from_pose_derivatives(bad)
    bad = g.copy()
    bad[0, 0, 0] = 2.0
    with pytest.raises(ValueError, match=r"^poses: target is not orthogonal"):
        hmd.hyper_state_from_pose_derivatives(bad)
    bad = g.copy()
    bad[1, 0, 1] = np.nan
    with pytest.raises(ValueError, match=r"target entry \[0\]\[1\] has a coefficient that is not finite"):
        hmd.hyper_state_from_pose_derivatives(bad)
    with pytest.raises(ValueError, match=r"poses must have shape \(\.\.\., K, 4, 4\).*got \(2, 4, 3\)"):
        hmd.hyper_state_from_pose_derivatives(np.zeros((2, 4, 3)))
    with pytest.raises(ValueError, match="order 11 is not supported"):
        hmd.hyper_state_from_pose_derivatives(np.zeros((12, 4, 4)))
    t = ok.copy()
    t[0, 0, 0, 0] = 3.0
    with pytest.raises(ValueError, match=r"^target: target is not orthogonal"):
        hmd.pose_derivatives_from_hyper_state(t)


def test_valid_mask():
    s = np.array([[15, 7], [14, 0]], dtype=np.uint32)
    np.testing.assert_array_equal(hmd.valid(s), [[True, False], [False, False]])
    assert hmd.VALID == hmd.REACHABLE | hmd.REGULAR | hmd.NONDEGENERATE | hmd.FINITE == 15
    with pytest.raises(ValueError, match="status must be an integer array"):
        hmd.valid(np.array([15.0]))
