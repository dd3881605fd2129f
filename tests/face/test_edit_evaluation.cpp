// The edit-fidelity figures (eval-edit) over hand-made per-face results: sign agreement,
// monotonicity, medians per change and over all, the faces left out.
#include <gtest/gtest.h>

#include <cmath>

#include "emotune/face/edit_evaluation.h"

using namespace emotune;

namespace {
FaceFidelity face_with(std::array<double, 4> achieved, int nearby_agrees) {
  FaceFidelity f;
  f.measured = true;
  f.achieved = achieved;
  for (std::size_t d = 0; d < 4; ++d) {
    f.intended[d] = 2 * achieved[d];
    f.landmark_error[d] = 0.01 * static_cast<double>(d + 1);
    f.gain[d] = 1.5;
  }
  f.nearby_agrees = nearby_agrees;
  return f;
}
}  // namespace

TEST(EditEvaluation, FiguresOverTheFacesUsed) {
  ASSERT_EQ(kEditFidelityDeltas, (std::array<double, 4>{-2, -1, 1, 2}));
  const std::vector<FaceFidelity> results = {
      face_with({-1.8, -0.9, 0.8, 1.7}, 4),  // faithful: right signs, monotone
      face_with({-0.5, -0.7, 0.4, 0.3}, 3),  // right signs, but -2 reaches less than -1
      face_with({0.2, -0.1, 0.5, 1.0}, 2),   // D = -2 the wrong way
      face_with({5, 5, 5, 5}, 0)};           // not used
  const FidelitySummary f = summarize_fidelity(results, {true, true, true, false});
  EXPECT_EQ(f.measured, 3u);
  EXPECT_DOUBLE_EQ(f.sign_agreement, 11.0 / 12);
  EXPECT_DOUBLE_EQ(f.monotonic, 1.0 / 3);
  EXPECT_DOUBLE_EQ(f.nearby_agreement, 9.0 / 12);
  // D = -2: ratios 0.9, 0.25, -0.1; D = +2: 0.85, 0.15, 0.5.
  EXPECT_DOUBLE_EQ(f.per_delta[0].delta, -2.0);
  EXPECT_DOUBLE_EQ(f.per_delta[0].median_achieved_over_requested, 0.25);
  EXPECT_DOUBLE_EQ(f.per_delta[3].median_achieved_over_requested, 0.5);
  EXPECT_DOUBLE_EQ(f.per_delta[3].median_intended_over_requested, 1.0);
  EXPECT_DOUBLE_EQ(f.per_delta[2].median_landmark_error, 0.03);
  EXPECT_DOUBLE_EQ(f.per_delta[1].median_gain, 1.5);
  // Over all twelve edits the upper median: sorted -0.1, 0.1, 0.15, 0.25, 0.4, 0.5, [0.5], 0.7, ...
  EXPECT_DOUBLE_EQ(f.median_achieved_over_requested, 0.5);
  EXPECT_DOUBLE_EQ(f.median_landmark_error, 0.03);
}

TEST(EditEvaluation, NoFaceUsedGivesNoFigures) {
  const FidelitySummary f = summarize_fidelity({FaceFidelity{}}, {false});
  EXPECT_EQ(f.measured, 0u);
  EXPECT_EQ(f.sign_agreement, 0.0);
  EXPECT_EQ(f.monotonic, 0.0);
  EXPECT_TRUE(std::isnan(f.median_achieved_over_requested));
  EXPECT_THROW(summarize_fidelity({FaceFidelity{}}, {}), InvalidArgument);
}
