//! Compile-time checks of a chain's axes with the runtime's own math
//! (`hmd_runtime::Line::new`, `Chain3C::new`), reported on the user's tokens.

use crate::errors::Errors;
use crate::parse::{JointAttr, Locator};
use hmd_runtime::{Chain3C, ChainError, Line, LineError};

/// Builds the three lines (Eq. 16: unit direction, moment `p x u`) and checks the
/// Main Theorem's axis conditions `Re(u2 x u1) != 0`, `Re(u2 x u3) != 0`.
/// Joints with mistakes (`None`) are skipped; the axis conditions are checked only when
/// exactly three valid lines are given.
pub fn chain(joints: &[Option<JointAttr>], errors: &mut Errors) -> Option<Chain3C<f64>> {
    let mut lines = Vec::with_capacity(3);
    let mut all = true;
    for (i, j) in joints.iter().enumerate() {
        let Some(j) = j else {
            all = false;
            continue;
        };
        let d = j.direction.value;
        let line = match &j.locator {
            Locator::Moment(m) => Line::new(d, m.value),
            Locator::Point(p) => Line::through_point(d, p.value),
        };
        match line {
            Ok(l) => lines.push(l),
            Err(e) => {
                all = false;
                let span = match (&e, &j.locator) {
                    (LineError::ZeroDirection { .. }, _) => j.direction.span,
                    (
                        LineError::NotFinite {
                            quantity: "direction",
                        },
                        _,
                    ) => j.direction.span,
                    (_, Locator::Moment(m)) => m.span,
                    (_, Locator::Point(p)) => p.span,
                };
                let hint = match (&e, &j.locator) {
                    (LineError::NotOrthogonal { .. }, Locator::Moment(_)) => {
                        "; or give `point = [x, y, z]` instead of the moment"
                    }
                    _ => "",
                };
                errors.at(span, format!("joint {}: {e}{hint}", i + 1));
            }
        }
    }
    if !all {
        return None;
    }
    let lines: [Line<f64>; 3] = lines.try_into().ok()?;
    let joints: Vec<&JointAttr> = joints.iter().flatten().collect();
    match Chain3C::new(lines) {
        Ok(c) => Some(c),
        Err(e) => {
            let span = match e {
                // The later joint of the pair: u2 for (1, 2), u3 for (2, 3).
                ChainError::ParallelAxes { second, .. } => joints[second - 1].direction.span,
                ChainError::NotUnitLine { joint, .. } => joints[joint - 1].span,
            };
            errors.at(span, e);
            None
        }
    }
}
