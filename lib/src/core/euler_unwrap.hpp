#pragma once
// Internal: Euler angles for a sequence of rotations, as `tracks export --as euler:...` writes them and
// `plot` and the report page draw them, so that a table and the pictures of it agree row for row.
#include <array>

#include "retime/impl/rotation.hpp"

namespace retime {

// The angle triple of q's rotation nearest `reference` (radians): of the two triples every rotation has,
// e's (toEuler(q, order)) and (a0 + pi, pi - a1, a2 + pi), each angle unwrapped by whole turns to the
// reference's, the one nearer it in summed distance. A curve through these never jumps by a turn or
// flips through gimbal between rows. The other triple is taken only when it is nearer by more than
// 1e-12 rad, so that rounding does not alternate between two equally near ones row by row, and only when
// it still gives q within 1e-9 rad: near gimbal lock toEuler's triple is itself only within 1e-7 of q
// (the free angle folded into the first), and the exported rows stay on it there.
std::array<double, 3> nearestEuler(const Quat& q, const Euler& e, EulerOrder order,
                                   const std::array<double, 3>& reference);

}  // namespace retime
