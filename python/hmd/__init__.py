"""Closed-form inverse kinematics on the hyper-state: 3C chains and OPW 6R arms.

The hyper-state of a motion is its pose and time derivatives (velocity, acceleration,
jerk, ...) at one instant, as a 3 x 3 tensor of hyper-multidual (HMD) numbers. ``hmd``
solves the inverse kinematics of a chain of three cylindrical joints (``Chain3C``, both
branches) and of industrial 6R arms with an ortho-parallel basis and a spherical wrist
(``OpwArm``, all 8 branches) for all of them at once, with status flags per branch,
over NumPy arrays of any batch shape. ``load_robot`` reads either from a robot TOML.

Array layouts (K = order + 1 Taylor coefficients: entry k is the k-th time derivative
divided by k!):

- target (dual tensor): ``[..., 3, 3, 2, K]`` (row, column, re/du, coefficient);
- joints of one branch: ``[..., 3, 2, K]`` (joint, re = angle / du = translation,
  coefficient);
- ``Chain3C.ik`` returns joints ``[..., 2, 3, 2, K]`` (branch 0 is the paper's primary
  solution) and status ``[..., 2]`` (uint32 bit flags REACHABLE, REGULAR, NONDEGENERATE,
  FINITE; VALID = all four);
- ``OpwArm.ik`` returns joints ``[..., 8, 6, 2, K]`` (branch slot 4 * shoulder +
  2 * elbow + wrist, joint, re = angle / du = 0, coefficient) and status ``[..., 8]``;
  ``OpwArm.fk`` takes joints ``[..., 6, 2, K]``;
- pose derivatives: ``[..., K, 4, 4]`` (g, g', g'', ... as homogeneous matrices).

Example (the paper's Fig. 2)::

    import hmd
    lines, target = hmd.paper_example()
    joints, status = hmd.Chain3C(lines).ik(target)
    print(joints[0, 1, 0])      # alpha2 of the primary solution: -1.9106, 0, 0, 4.2426
    print(hmd.valid(status))    # [ True  True]
"""

import numpy as _np

from ._hmd import (
    FINITE,
    MAX_ORDER,
    NONDEGENERATE,
    REACHABLE,
    REGULAR,
    VALID,
    Chain3C,
    Line,
    OpwArm,
    hyper_state_from_pose_derivatives,
    load_robot,
    paper_example,
    pose_derivatives_from_hyper_state,
)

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


def valid(status):
    """Boolean mask of the valid branches: every status bit set (``status & VALID == VALID``).

    ``status`` is the uint32 status array returned by ``Chain3C.ik`` or ``OpwArm.ik`` (any
    shape); the mask has the same shape. Raises ValueError for a non-integer array.
    """
    s = _np.asarray(status)
    if s.dtype.kind not in "iu":
        raise ValueError(
            f"status must be an integer array (the uint32 status of ik), got dtype {s.dtype}"
        )
    return (s & VALID) == VALID
