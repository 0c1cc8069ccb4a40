"""Type stubs of the hmd package (closed-form IK of 3C chains and OPW arms on the hyper-state)."""

import os
from typing import Any, List, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

from typing_extensions import TypeAlias

_ArrayLike: TypeAlias = npt.ArrayLike
_F64Array: TypeAlias = npt.NDArray[np.float64]
_U32Array: TypeAlias = npt.NDArray[np.uint32]

__all__ = [
    "Line",
    "Chain3C",
    "OpwArm",
    "load_robot",
    "hyper_state_from_pose_derivatives",
    "pose_derivatives_from_hyper_state",
    "paper_example",
    "valid",
    "REACHABLE",
    "REGULAR",
    "NONDEGENERATE",
    "FINITE",
    "VALID",
    "MAX_ORDER",
]

REACHABLE: int
"""Status bit 0: the Main Theorem's (21) holds, c^2 <= a^2 + b^2 on real parts."""
REGULAR: int
"""Status bit 1: d (Eq. 29) is not ~0, the branches are distinct."""
NONDEGENERATE: int
"""Status bit 2: (22) holds, R u3 != +-u1, so alpha1 and alpha3 are unique."""
FINITE: int
"""Status bit 3: every output coefficient is finite."""
VALID: int
"""All four bits: the branch is valid."""
MAX_ORDER: int
"""The largest supported order (10); K = order + 1 coefficients."""

@final
class Line:
    """A line of space (unit dual vector direction + eps0 moment), a joint axis.

    Give the direction and either the moment about the origin (p x direction for a point
    p on the line) or a point on the line; with neither, the line passes through the
    origin. A non-unit direction is normalized (the moment divided by the same length).
    Raises ValueError for a zero or non-finite direction, a non-finite moment or point,
    a moment not orthogonal to the direction, or both moment and point given.
    """

    def __new__(
        cls,
        direction: _ArrayLike,
        moment: Optional[_ArrayLike] = None,
        point: Optional[_ArrayLike] = None,
    ) -> "Line": ...
    @property
    def direction(self) -> Tuple[float, float, float]:
        """The unit direction."""
    @property
    def moment(self) -> Tuple[float, float, float]:
        """The moment about the origin."""
    def closest_point(self) -> Tuple[float, float, float]:
        """The point of the line closest to the origin."""
    def __eq__(self, other: object, /) -> bool: ...
    def __reduce__(self) -> Tuple[Any, Tuple[Any, ...]]: ...

@final
class Chain3C:
    """A chain of three cylindrical joints given by their lines, base to tip (Eq. 17).

    Raises ValueError when consecutive axes are parallel, or for anything but 3 lines.
    """

    def __new__(cls, lines: Sequence[Line]) -> "Chain3C": ...
    @property
    def lines(self) -> List[Line]:
        """The joint lines, base to tip."""
    def ik(
        self, targets: _ArrayLike, order: Optional[int] = None, check: bool = True
    ) -> Tuple[_F64Array, _U32Array]:
        """Closed-form inverse kinematics on the hyper-state, both branches.

        targets: [..., 3, 3, 2, K] (row, column, re/du, Taylor coefficient).
        order: solve up to this order (0 to 10) from the first order + 1 coefficients;
            default K - 1.
        check: validate each finite target (orthogonal, proper), ValueError otherwise.
            NaN/inf targets are never an error: their status lacks FINITE.

        Returns (joints [..., 2, 3, 2, K], status [..., 2] uint32); branch 0 is the
        paper's primary solution; valid(status) masks the valid branches.
        """
    def ik_with_error(
        self,
        targets: _ArrayLike,
        order: Optional[int] = None,
        check: bool = True,
        tracked: bool = False,
    ) -> Tuple[_F64Array, _U32Array, _F64Array]:
        """ik with each branch's error estimate: (joints, status, error [..., 2]), the
        estimated relative error of the branch's least accurate coefficient (<= 1e-9 on a
        valid branch). tracked=True decides status and estimate by the running error
        bound: far fewer accurate branches rejected, about 4.5 times the work."""
    def conditioning(self, targets: _ArrayLike) -> _F64Array:
        """[..., 2]: d / sqrt(a^2 + b^2) (0 at singular targets) and |u1 x R u3| (0 at
        degenerate targets), from each target's pose; NaN for non-finite targets."""
    def fk(self, joints: _ArrayLike) -> _F64Array:
        """Forward kinematics: joints [..., 3, 2, K] to the target [..., 3, 3, 2, K]."""
    def __eq__(self, other: object, /) -> bool: ...
    def __reduce__(self) -> Tuple[Any, Tuple[Any, ...]]: ...

@final
class OpwArm:
    """A 6R arm with an ortho-parallel basis and a spherical wrist (OPW class).

    a1, a2, b, c1, c2, c3, c4: the seven lengths (any unit; robot files use metres).
    offsets: 6 joint offsets in rad (default 0), wrapped into (-pi, pi].
    sign_corrections: 6 values +1 or -1 (default +1). Model angle q = sign * joint - offset.
    Raises ValueError (hmd-runtime's message) for a non-finite value, c2 <= 0, a zero
    forearm sqrt(a2^2 + c3^2) or a sign correction other than +1 or -1.
    """

    def __new__(
        cls,
        a1: float,
        a2: float,
        b: float,
        c1: float,
        c2: float,
        c3: float,
        c4: float,
        offsets: Optional[_ArrayLike] = None,
        sign_corrections: Optional[_ArrayLike] = None,
    ) -> "OpwArm": ...
    @property
    def a1(self) -> float:
        """Offset of joint 2 from joint 1 along x."""
    @property
    def a2(self) -> float:
        """Offset of the wrist centre from joint 3 along x."""
    @property
    def b(self) -> float:
        """Lateral offset along y."""
    @property
    def c1(self) -> float:
        """Height of joint 2 above the base."""
    @property
    def c2(self) -> float:
        """Length from joint 2 to joint 3."""
    @property
    def c3(self) -> float:
        """Length from joint 3 to the wrist centre along z."""
    @property
    def c4(self) -> float:
        """Length from the wrist centre to the flange."""
    @property
    def offsets(self) -> List[float]:
        """The joint offsets in rad, wrapped into (-pi, pi]."""
    @property
    def sign_corrections(self) -> List[int]:
        """The sign corrections, +1 or -1 per joint."""
    def joint_lines(self) -> List[Line]:
        """The six joint lines at the zero configuration, base to tip."""
    def ik(
        self, targets: _ArrayLike, order: Optional[int] = None, check: bool = True
    ) -> Tuple[_F64Array, _U32Array]:
        """Closed-form inverse kinematics on the hyper-state, all 8 branches.

        targets: [..., 3, 3, 2, K] (row, column, re/du, Taylor coefficient).
        order: solve up to this order (0 to 10) from the first order + 1 coefficients.
        check: validate each finite target (orthogonal, proper), ValueError otherwise.

        Returns (joints [..., 8, 6, 2, K] with du = 0, status [..., 8] uint32); slot =
        4 * shoulder + 2 * elbow + wrist (0 front / elbow up / no flip).
        """
    def ik_with_error(
        self,
        targets: _ArrayLike,
        order: Optional[int] = None,
        check: bool = True,
        tracked: bool = False,
    ) -> Tuple[_F64Array, _U32Array, _F64Array]:
        """ik with each slot's error estimate: (joints, status, error [..., 8]), the
        estimated relative error of the slot's least accurate coefficient (<= 1e-9 on a
        valid slot, inf where unreachable or not finite). tracked=True decides status and
        estimate by the running error bound: many fewer accurate slots rejected near
        singularities, about 4 times the work."""
    def fk(self, joints: _ArrayLike) -> _F64Array:
        """Forward kinematics: joints [..., 6, 2, K] to the target [..., 3, 3, 2, K]."""
    def conditioning(self, targets: _ArrayLike) -> _F64Array:
        """[..., 8, 2]: per slot the arm measure (0 at shoulder/elbow singularities) and
        |sin q5| (0 at the wrist singularity), from each target's pose."""
    def __eq__(self, other: object, /) -> bool: ...
    def __reduce__(self) -> Tuple[Any, Tuple[Any, ...]]: ...

def load_robot(path: Union[str, "os.PathLike[str]"]) -> Union[Chain3C, OpwArm]:
    """A Chain3C or an OpwArm from a robot TOML file (ValueError naming file:line:column,
    FileNotFoundError / OSError when it cannot be read)."""

def hyper_state_from_pose_derivatives(poses: _ArrayLike) -> _F64Array:
    """Targets [..., 3, 3, 2, K] from pose derivatives [..., K, 4, 4] (g, g', g'', ...)."""

def pose_derivatives_from_hyper_state(target: _ArrayLike) -> _F64Array:
    """Pose derivatives [..., K, 4, 4] from valid targets [..., 3, 3, 2, K]."""

def paper_example() -> Tuple[List[Line], _F64Array]:
    """The paper's lines (Fig. 1, u2's moment corrected) and order-3 target [3, 3, 2, 4]."""

def valid(status: Union[_U32Array, _ArrayLike]) -> npt.NDArray[np.bool_]:
    """Mask of the branches with every status bit set."""
