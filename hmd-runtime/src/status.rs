//! Status bits of an IK branch (DESIGN.md) and the typed errors of the safe API.

use core::fmt;

/// Status of a branch: bit flags computed without branching (DESIGN.md table).
///
/// REGULAR and NONDEGENERATE are order-aware: besides their fixed-tolerance tests on
/// real parts, a branch whose estimated error (`Branch::error_estimate`, see
/// `Chain3C::inverse_raw`) exceeds `VALID_TOL` loses REGULAR when it is nearer the
/// singular set (`d / sqrt(a^2 + b^2) <= |u1 x R u3|`), else NONDEGENERATE. So VALID
/// (15) means accurate: every coefficient within `VALID_TOL * max(1, |x|)` of the exact
/// solution for the given target (checked against double-double in
/// tests/status_sweep.rs); the bound is conservative, so some accurate branches of
/// high order near the singular or degenerate set are reported invalid. In single
/// precision (`Chain3C<f32>`, or a kernel emitted for `float`) the estimate uses f32's
/// epsilon and the tolerance is `VALID_TOL_F32` (1e-3) instead.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Status(pub u32);

impl Status {
    /// Bit 0: the Main Theorem's (21) holds, `c^2 <= a^2 + b^2` on real parts.
    pub const REACHABLE: Status = Status(1);
    /// Bit 1: `d` (Eq. 29) is not ~0, the branches are distinct, and (order-aware) the
    /// branch is accurate to `VALID_TOL` or its inaccuracy is blamed on NONDEGENERATE.
    pub const REGULAR: Status = Status(2);
    /// Bit 2: (22) holds, `R u3 != +-u1`, so alpha1 and alpha3 are unique, and
    /// (order-aware) the branch is accurate to `VALID_TOL` or its inaccuracy is blamed on
    /// REGULAR.
    pub const NONDEGENERATE: Status = Status(4);
    /// Bit 3: every output coefficient is finite, and so is every target coefficient
    /// (also one the compiled kernels' constant axes would otherwise never read).
    pub const FINITE: Status = Status(8);
    /// All four bits: the branch is valid, i.e. accurate to `VALID_TOL`.
    pub const VALID: Status = Status(15);

    /// Whether every bit of `flag` is set.
    pub fn contains(self, flag: Status) -> bool {
        self.0 & flag.0 == flag.0
    }

    /// Whether all four bits are set.
    pub fn is_valid(self) -> bool {
        self.contains(Status::VALID)
    }

    /// `Ok` for a valid branch, else the first condition that fails.
    pub fn check(self) -> Result<(), IkError> {
        for (flag, err) in [
            (Status::REACHABLE, IkError::Unreachable),
            (Status::NONDEGENERATE, IkError::Degenerate),
            (Status::REGULAR, IkError::Singular),
            (Status::FINITE, IkError::NotFinite),
        ] {
            if !self.contains(flag) {
                return Err(err);
            }
        }
        Ok(())
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names = [
            (Status::REACHABLE, "REACHABLE"),
            (Status::REGULAR, "REGULAR"),
            (Status::NONDEGENERATE, "NONDEGENERATE"),
            (Status::FINITE, "FINITE"),
        ];
        // Written straight into the formatter (no allocation, no_std).
        write!(f, "{:#06b} (", self.0)?;
        let mut set = names
            .iter()
            .filter(|(b, _)| self.contains(*b))
            .map(|(_, n)| *n);
        match set.next() {
            None => f.write_str("none")?,
            Some(first) => {
                f.write_str(first)?;
                for name in set {
                    write!(f, " | {name}")?;
                }
            }
        }
        f.write_str(")")
    }
}

/// Why a branch of the inverse is not a valid solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IkError {
    /// The target violates the Main Theorem's (21): no real alpha2 exists.
    Unreachable,
    /// `d = 0` (Eq. 29): the two branches coincide and the higher-order coefficients of
    /// alpha2 are not defined; or `d` is so small for the order that the branch is not
    /// accurate to `VALID_TOL`.
    Singular,
    /// `R u3 = +-u1` (22): alpha1 and alpha3 are not unique; or `|u1 x R u3|` is so
    /// small for the order that the branch is not accurate to `VALID_TOL`.
    Degenerate,
    /// Some coefficient is not finite.
    NotFinite,
}

impl fmt::Display for IkError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            IkError::Unreachable => {
                "target unreachable: |u1 (R - u2 (x) u2) u3| exceeds |u2 x u1| |u2 x u3| (Main Theorem, 21)"
            }
            IkError::Singular => {
                "singular target: d = 0 (Eq. 29), the branches coincide, or d too small \
                 for this order (estimated error above VALID_TOL)"
            }
            IkError::Degenerate => {
                "degenerate target: R u3 = +-u1 (Main Theorem, 22), or too close to it \
                 for this order (estimated error above VALID_TOL)"
            }
            IkError::NotFinite => "a joint coefficient is not finite",
        })
    }
}

impl core::error::Error for IkError {}

/// A flat buffer of the wrong length.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LengthError {
    /// What the buffer holds.
    pub what: &'static str,
    /// Length expected.
    pub expected: usize,
    /// Length found.
    pub found: usize,
}

impl LengthError {
    pub(crate) fn check(what: &'static str, expected: usize, found: usize) -> Result<(), Self> {
        if expected == found {
            Ok(())
        } else {
            Err(LengthError {
                what,
                expected,
                found,
            })
        }
    }
}

impl fmt::Display for LengthError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} needs {} values, got {}",
            self.what, self.expected, self.found
        )
    }
}

impl core::error::Error for LengthError {}

/// A batch call whose buffers do not hold the same number of items: every per-item buffer
/// needs one entry per entry of the leading input (`targets` of an IK, `joints` of an FK).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BatchLengthError {
    /// The buffer of the wrong length (`joints`, `status`, `out`, ...).
    pub buffer: &'static str,
    /// Its number of entries.
    pub found: usize,
    /// The leading input it must match (`targets`, `joints`).
    pub leader: &'static str,
    /// The leading input's number of entries, the batch size.
    pub expected: usize,
}

impl BatchLengthError {
    /// `Ok` when `found == expected`, else the error naming both buffers.
    pub fn check(
        buffer: &'static str,
        found: usize,
        leader: &'static str,
        expected: usize,
    ) -> Result<(), Self> {
        if found == expected {
            Ok(())
        } else {
            Err(BatchLengthError {
                buffer,
                found,
                leader,
                expected,
            })
        }
    }
}

impl fmt::Display for BatchLengthError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "batch length mismatch: `{}` has {} entries, but `{}` has {} (one entry per item is needed)",
            self.buffer, self.found, self.leader, self.expected
        )
    }
}

impl core::error::Error for BatchLengthError {}
