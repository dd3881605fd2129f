#pragma once
// The order people read faces in a group photo: row by row from the top, left to right
// within a row.
#include <QRectF>
#include <vector>

namespace emotune::studio {

// Indices into `boxes` in reading order. A box starts a new row when its centre lies
// below the bottom of the row's first (topmost) box; within a row, left to right by
// centre. Deterministic for equal boxes (ties keep the input order).
std::vector<int> reading_order(const std::vector<QRectF>& boxes);

}  // namespace emotune::studio
