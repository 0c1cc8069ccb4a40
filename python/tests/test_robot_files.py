"""hmd.load_robot: every robot TOML of examples/ (DESIGN.md's format, parsed by the
root package's hmd::files, the parser of the hmd command), compared with the file's
values read here with tomllib; errors name the file, line and column."""

import math
import re

import numpy as np
import pytest

import hmd
from helpers import EXAMPLES, example_tomls, read_toml

ROBOTS = [p for p in example_tomls() if "opw" in read_toml(p) or "joint" in read_toml(p)]
OTHERS = [p for p in example_tomls() if p not in ROBOTS]


def test_examples_are_found():
    names = {p.stem for p in ROBOTS}
    assert {"kuka_kr6_r700_sixx", "abb_irb2400_10", "fanuc_r2000ib_200r", "staubli_tx40", "paper_arm", "skew_arm"} <= names


@pytest.mark.parametrize("path", ROBOTS, ids=lambda p: p.name)
def test_load_robot_matches_the_file(path):
    data = read_toml(path)
    robot = hmd.load_robot(path)
    assert hmd.load_robot(str(path)) == robot  # str and os.PathLike
    if "opw" in data:
        assert isinstance(robot, hmd.OpwArm)
        o = data["opw"]
        scale = {"mm": 1e-3, "m": 1.0}[o["unit"]]
        for key in ("a1", "a2", "b", "c1", "c2", "c3", "c4"):
            assert getattr(robot, key) == pytest.approx(o[key] * scale, rel=1e-15, abs=0)
        offsets = o.get("offsets", [0.0] * 6)
        wrapped = [math.remainder(x, 2 * math.pi) for x in offsets]
        np.testing.assert_allclose(robot.offsets, wrapped, rtol=0, atol=1e-15)
        assert robot.sign_corrections == [int(s) for s in o.get("sign_corrections", [1] * 6)]
    else:
        assert isinstance(robot, hmd.Chain3C)
        assert len(data["joint"]) == 3
        for line, j in zip(robot.lines, data["joint"]):
            u = np.asarray(j["direction"], float)
            u /= np.linalg.norm(u)
            m = np.asarray(j["moment"], float) if "moment" in j else np.cross(j.get("point", [0, 0, 0]), u)
            if "moment" in j:
                m /= np.linalg.norm(j["direction"])
            np.testing.assert_allclose(line.direction, u, rtol=0, atol=1e-15)
            np.testing.assert_allclose(line.moment, m, rtol=0, atol=1e-14)


@pytest.mark.parametrize("path", OTHERS, ids=lambda p: p.name)
def test_other_tomls_are_value_errors_with_position(path):
    # The trajectory path files of examples/ are not robots.
    with pytest.raises(ValueError, match=rf"^{re.escape(str(path))}:\d+:\d+: "):
        hmd.load_robot(path)


def write(tmp_path, text, name="robot.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


OPW = """name = "test_arm"
[opw]
unit = "mm"
a1 = 25
a2 = -35
b = 0
c1 = 400
c2 = 315
c3 = 365
c4 = 80
"""


CHAIN = """name = "c"
[[joint]]
direction = [1, 0, 0]
point = [0, 0, 0]
[[joint]]
direction = [0, 1, 0]
point = [0, 1, 0]
[[joint]]
direction = [0, 0, 1]
moment = [0, 0, 0]
"""


@pytest.mark.parametrize(
    "text, message",
    [
        # A TOML syntax error: the parser's line and column.
        ("name = \"x\"\n[opw\nunit = \"m\"\n", r":2:5: TOML syntax error: "),
        # OPW values: the runtime's checks, at the value concerned.
        (OPW.replace("c2 = 315", "c2 = 0"), r":8:6: opw.c2: c2 = 0 mm \(0e0 m\) must be positive"),
        (OPW.replace("a2 = -35", "a2 = 0").replace("c3 = 365", "c3 = 0"), r":5:6: opw.a2/c3: OPW parameters a2 = 0, c3 = 0"),
        (OPW.replace('unit = "mm"', 'unit = "inch"'), r":3:8: opw.unit: unknown unit \"inch\""),
        (OPW.replace("c4 = 80\n", ""), r":2:1: opw.c4: missing"),
        (OPW + "sign_corrections = [1, 1, 2, 1, 1, 1]\n", r":11:20: opw.sign_corrections: joint 3: 2 must be 1 or -1"),
        (OPW + "offsets = [0, 0, 0]\n", r":11:11: opw.offsets: needs 6 values \(joints 1 to 6\), found 3"),
        (OPW + "colour = 1\n", r"unknown field `colour`"),
        # 3C chains.
        ('name = "c"\n[[joint]]\ndirection = [1, 0, 0]\n[[joint]]\ndirection = [0, 1, 0]\n', r":1:1: joint: a 3C chain needs exactly 3 \[\[joint\]\] tables"),
        (CHAIN.replace("direction = [0, 1, 0]", "direction = [2, 0, 0]"), r":6:13: joint 2 is parallel to joint 1"),
        (CHAIN.replace("direction = [0, 0, 1]", "direction = [0, 0, 0]"), r":9:13: joint 3: direction: direction has zero length"),
        (CHAIN.replace("point = [0, 1, 0]", "point = [0, 1]"), r":7:9: joint 2: point: "),
    ],
)
def test_broken_files_name_line_and_column(tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(ValueError, match=message) as info:
        hmd.load_robot(path)
    assert str(info.value).startswith(f"{path}:")


def test_unreadable_files_are_os_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="cannot read the file"):
        hmd.load_robot(tmp_path / "missing.toml")
    with pytest.raises(OSError):
        hmd.load_robot(tmp_path)  # a directory
    bad = tmp_path / "latin1.toml"
    bad.write_bytes(b'name = "\xe9"\n')
    with pytest.raises(OSError, match="not UTF-8 text"):
        hmd.load_robot(bad)
    with pytest.raises(TypeError):
        hmd.load_robot(42)


def test_loaded_arm_equals_the_constructor(tmp_path):
    path = write(tmp_path, OPW + "offsets = [0.0, -1.5707963267948966, 0.0, 0.0, 0.0, 0.0]\nsign_corrections = [-1, 1, 1, -1, 1, -1]\n")
    arm = hmd.load_robot(path)
    assert arm == hmd.OpwArm(
        a1=0.025, a2=-0.035, b=0.0, c1=0.4, c2=0.315, c3=0.365, c4=0.08,
        offsets=[0.0, -math.pi / 2, 0.0, 0.0, 0.0, 0.0], sign_corrections=[-1, 1, 1, -1, 1, -1],
    )
    assert arm == hmd.load_robot(EXAMPLES / "kuka_kr6_r700_sixx.toml")
    chain = hmd.load_robot(write(tmp_path, CHAIN, "chain.toml"))
    assert chain == hmd.Chain3C([hmd.Line([1, 0, 0]), hmd.Line([0, 1, 0], point=[0, 1, 0]), hmd.Line([0, 0, 1])])
