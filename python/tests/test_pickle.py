"""Pickling and copying of Line, Chain3C and OpwArm: the round trip restores the stored
values bit for bit, so ik gives identical results; equality and repr."""

import copy
import pickle

import numpy as np
import pytest

import hmd
from helpers import EXAMPLES, random_chain, random_joints, random_opw_joints

PROTOCOLS = range(pickle.HIGHEST_PROTOCOL + 1)


def same_ik(a, b, targets):
    ja, sa = a.ik(targets)
    jb, sb = b.ik(targets)
    np.testing.assert_array_equal(ja, jb)
    np.testing.assert_array_equal(sa, sb)


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_line_round_trip_is_exact(protocol):
    rng = np.random.default_rng(protocol)
    for _ in range(50):
        # Directions normalized from non-unit input: re-normalizing them could move
        # the last bit, the pickle must not.
        line = hmd.Line(rng.normal(size=3) * 3.7, point=rng.uniform(-2, 2, 3))
        back = pickle.loads(pickle.dumps(line, protocol=protocol))
        assert type(back) is hmd.Line and back == line
        assert back.direction == line.direction and back.moment == line.moment


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_chain_round_trip_gives_identical_ik(protocol):
    rng = np.random.default_rng(10 + protocol)
    chain = random_chain(rng)
    back = pickle.loads(pickle.dumps(chain, protocol=protocol))
    assert type(back) is hmd.Chain3C and back == chain and back is not chain
    assert back.lines == chain.lines
    same_ik(chain, back, chain.fk(random_joints(rng, 4, n=20)))


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_opw_arm_round_trip_gives_identical_ik(protocol):
    rng = np.random.default_rng(20 + protocol)
    # Offsets that the constructor wraps (7.0, -4.0; -0.1 too, through -0.1 + 2 pi,
    # which moves it by 4e-16): the pickle restores what is stored, bit for bit.
    arm = hmd.OpwArm(
        a1=0.15, a2=-0.11, b=0.02, c1=0.486, c2=0.7, c3=0.8, c4=0.1,
        offsets=[-0.1, -2.5, 7.0, -4.0, 0.0, 3.0],
        sign_corrections=[1, -1, 1, -1, -1, 1],
    )
    back = pickle.loads(pickle.dumps(arm, protocol=protocol))
    assert type(back) is hmd.OpwArm and back == arm
    assert back.offsets == arm.offsets and back.sign_corrections == arm.sign_corrections
    same_ik(arm, back, arm.fk(random_opw_joints(rng, 4, 20)))


def test_loaded_robots_pickle_and_copy():
    rng = np.random.default_rng(30)
    for name in ("kuka_kr6_r700_sixx", "paper_arm", "skew_arm", "staubli_tx40"):
        robot = hmd.load_robot(EXAMPLES / f"{name}.toml")
        if isinstance(robot, hmd.OpwArm):
            targets = robot.fk(random_opw_joints(rng, 3, 10))
        else:
            targets = robot.fk(random_joints(rng, 3, n=10))
        for other in (pickle.loads(pickle.dumps(robot)), copy.copy(robot), copy.deepcopy(robot)):
            assert other == robot
            same_ik(robot, other, targets)


def test_pickled_state_is_validated():
    # A tampered pickle cannot build an invalid object: the state goes through the
    # same checks as the constructor.
    good = pickle.dumps(hmd.OpwArm(0.0, 0.0, 0.0, 0.5, 0.4, 0.3, 0.1), protocol=0)
    bad = good.replace(b"0.4", b"-0.4")
    assert bad != good
    with pytest.raises(ValueError, match="c2 = -0.4 must be positive"):
        pickle.loads(bad)
    with pytest.raises(ValueError, match="direction has zero length"):
        hmd._hmd._line_from_state((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))


def test_equality_and_repr():
    kuka = hmd.load_robot(EXAMPLES / "kuka_kr6_r700_sixx.toml")
    r = repr(kuka)
    assert r.startswith("OpwArm(a1=0.025, a2=-0.035, b=0.0, c1=0.4, c2=0.315, c3=0.365, c4=0.08, ")
    assert "sign_corrections=(-1, 1, 1, -1, 1, -1)" in r
    # repr is valid Python that rebuilds the arm (these offsets need no wrapping).
    assert eval(r, {"OpwArm": hmd.OpwArm}) == kuka
    assert kuka != hmd.load_robot(EXAMPLES / "abb_irb2400_10.toml")
    assert kuka != "kuka" and not (kuka == 1)
    chain = hmd.load_robot(EXAMPLES / "paper_arm.toml")
    assert repr(chain).startswith("Chain3C([Line(direction=(1.0, 0.0, 0.0)")
    assert hmd.Chain3C(chain.lines) == chain
    assert hmd.Chain3C(chain.lines[::-1]) != chain
    with pytest.raises(TypeError):
        hash(kuka)
