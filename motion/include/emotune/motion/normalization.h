#pragma once
// Puts every motion in one frame of reference before features are taken: metres, Y up
// (readers already deliver Y up), the moving root's horizontal position of the first
// frame at the origin and the body's initial facing (yaw) turned to +Z.
//
// Thread safety: pure functions on values; safe to call from many threads at once.
// The input motion is never changed: each function returns a new one.
#include "emotune/motion/motion.h"

namespace emotune::motion {

// Scales positions and skeleton offsets to `metres_per_unit` (1 = metres).
Motion rescaled(const Motion& motion, double metres_per_unit);

// The facing direction is taken from the left-right joint pair nearest the root (and
// apart: not both on one point) whose
// names differ only in a left/right marker (UpperLeg_L/UpperLeg_R, LHip/RHip, ...):
// the vector from right to left, averaged over the first second, is turned onto +X, so
// the body faces +Z. Without such
// a pair only the translation is removed.
Motion normalized(const Motion& motion);

// Index pairs (left, right) of joints whose names differ only in a left/right marker
// ("_L"/"_R", "Left"/"Right", a leading "L"/"R"), nearest the root first.
std::vector<std::pair<int, int>> left_right_pairs(const Skeleton& skeleton);

}  // namespace emotune::motion
