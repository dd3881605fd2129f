#pragma once
// Model quality measures, free functions on plain data.
//
// Thread safety: pure functions; safe to call from many threads at once.
#include <vector>

#include "emotune/core/pairs.h"
#include "emotune/core/types.h"

namespace emotune {

// Share of ordered pairs with scores[higher] > scores[lower] (ties count half), in [0, 1].
// requires: every index of `ordered` in [0, scores.size()).
// ensures: NaN for an empty pair list.
// throws: InvalidArgument for an index out of range.
double pairwise_accuracy(const Vector& scores, const std::vector<RankPair>& ordered);

// Root mean square of (A - B) over all entries.
// requires: A and B of equal shape (else InvalidArgument). ensures: NaN for empty matrices.
double rms_error(const Matrix& A, const Matrix& B);

// Mean over rows of the Euclidean norm of (A - B) row by row.
// requires: A and B of equal shape (else InvalidArgument). ensures: NaN for no rows.
double mean_row_error(const Matrix& A, const Matrix& B);

// Spearman rank correlation of two equally long sequences (average ranks for ties).
// requires: a.size() == b.size() (else InvalidArgument).
// ensures: NaN when there are fewer than 2 values or one sequence is constant.
double spearman_rho(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace emotune
