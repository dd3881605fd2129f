#pragma once
// Model quality measures, free functions on plain data.
#include <vector>

#include "emotune/core/pairs.h"
#include "emotune/core/types.h"

namespace emotune {

// Share of ordered pairs with scores[higher] > scores[lower] (ties count half).
// Returns NaN for an empty pair list; throws InvalidArgument for an index out of range.
double pairwise_accuracy(const Vector& scores, const std::vector<RankPair>& ordered);

// Root mean square of (A - B) over all entries; equal shapes required (else
// InvalidArgument); NaN for empty matrices.
double rms_error(const Matrix& A, const Matrix& B);

// Mean over rows of the Euclidean norm of (A - B) row by row (same checks as rms_error).
double mean_row_error(const Matrix& A, const Matrix& B);

// Spearman rank correlation of two equally long sequences (average ranks for ties).
// NaN when there are fewer than 2 values or one sequence is constant; InvalidArgument
// when the lengths differ.
double spearman_rho(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace emotune
