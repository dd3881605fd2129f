// ClosedLoopCalibration on its own, with edits it is handed: a node is calibrated once and
// then read from the cache (the reach of the outer node once for all inner ones), forget()
// and new settings start over, degenerate edits end a search while other errors
// propagate; and the DetectorPool it re-detects with lends more clones than its size.
#include <gtest/gtest.h>

#include <mutex>
#include <stdexcept>
#include <utility>
#include <vector>

#include "emotune/face/closed_loop_calibration.h"
#include "face_edit_support.h"

using namespace emotune;
using emotune::test::astronaut_image;
using emotune::test::astronaut_landmarks;

namespace {

const cv::Rect kAstronautBox(179, 83, 88, 88);

std::shared_ptr<const FaceModel> smile_model() {
  static const auto model = std::make_shared<const FaceModel>(emotune::test::synthetic_smile_model());
  return model;
}

ClosedLoopCalibration::Face astronaut_face(const cv::Mat& image) {
  return {kAstronautBox, smile_model()->score(image, astronaut_landmarks()).strength};
}

// Every edit handed to the calibration, as (delta, gain): the face's neighbourhood as it
// is (the calibration needs pixels to re-fit, not a particular edit).
class RecordedEdits {
 public:
  // `shift`: each edit is the neighbourhood moved by that many pixels (a face the HOG
  // detector then finds in another box).
  explicit RecordedEdits(cv::Mat image, cv::Point shift = {}) : image_(std::move(image)), shift_(shift) {}
  ClosedLoopCalibration::EditAtGain edit() {
    return [this](int, double delta, double gain) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        calls_.emplace_back(delta, gain);
      }
      EditedCrop edited;
      edited.crop = fit_neighbourhood(kAstronautBox) & cv::Rect(0, 0, image_.cols, image_.rows);
      edited.pixels = image_(edited.crop - shift_).clone();
      return edited;
    };
  }
  std::size_t count() const { return calls_.size(); }
  std::size_t count_of(double delta) const {
    std::size_t n = 0;
    for (const auto& call : calls_) n += call.first == delta;
    return n;
  }

 private:
  cv::Mat image_;
  cv::Point shift_;
  std::mutex mutex_;
  std::vector<std::pair<double, double>> calls_;
};

}  // namespace

TEST(ClosedLoopCalibration, ANodeIsCalibratedOnceThenReadFromTheCache) {
  EMOTUNE_REQUIRE_LANDMARK_MODEL();
  const cv::Mat image = astronaut_image();
  ClosedLoopCalibration loop(image, smile_model(), LandmarkDetector());
  loop.set_faces({astronaut_face(image)});
  ASSERT_TRUE(loop.active());
  RecordedEdits edits(image);

  EXPECT_FALSE(loop.calibrated_change(0, 1.0).has_value());
  const double g1 = loop.calibrate(0, 1.0, edits.edit());
  const std::size_t first = edits.count();
  EXPECT_GT(edits.count_of(1.0), 0u);
  EXPECT_EQ(edits.count_of(2.0), 1u);  // the reach of node 2: one edit at first_gain
  EXPECT_TRUE(loop.calibrated_change(0, 1.0).has_value());
  EXPECT_EQ(loop.calibrate(0, 1.0, edits.edit()), g1);
  EXPECT_EQ(edits.count(), first);  // read from the cache

  // Between nodes 1 and 1.5 only node 1.5 is new, and the reach of node 2 is reused.
  loop.calibrate(0, 1.25, edits.edit());
  EXPECT_GT(edits.count_of(1.5), 0u);
  EXPECT_EQ(edits.count_of(2.0), 1u);
  const std::size_t second = edits.count();
  loop.calibrate(0, 1.5, edits.edit());
  loop.calibrate(0, 1.1, edits.edit());
  EXPECT_EQ(edits.count(), second);
  EXPECT_FALSE(loop.calibrated_change(0, 0.5).has_value());  // never visited
  // Node 2 re-detects (redetect_from); the HOG box found on these edits is the face's own,
  // so its box re-fit is known: the change the predictor finds in the face's box.
  const double g2 = loop.calibrate(0, 2.0, edits.edit());
  const std::optional<double> at_node_two = loop.calibrated_change(0, 2.0);
  ASSERT_TRUE(at_node_two.has_value());
  EXPECT_EQ(*at_node_two, loop.verified_change(0, edits.edit()(0, 2.0, g2), false));

  // Forgotten: calibrated again, to the same gain.
  const std::size_t at_two = edits.count_of(2.0);
  loop.forget();
  EXPECT_FALSE(loop.calibrated_change(0, 1.0).has_value());
  EXPECT_EQ(loop.calibrate(0, 1.0, edits.edit()), g1);
  EXPECT_EQ(edits.count_of(2.0), at_two + 1);  // the reach measured again
  // New settings forget too.
  EditCalibration fewer_steps = loop.settings();
  fewer_steps.max_steps = 1;
  loop.set_settings(fewer_steps);
  EXPECT_FALSE(loop.calibrated_change(0, 1.0).has_value());
}

// A node whose re-detection moved the box is calibrated in the box found: what the
// predictor sees in the face's own box at its gain was never measured.
TEST(ClosedLoopCalibration, ANodeWhoseBoxMovedHasNoBoxChange) {
  EMOTUNE_REQUIRE_LANDMARK_MODEL();
  const cv::Mat image = astronaut_image();
  ClosedLoopCalibration loop(image, smile_model(), LandmarkDetector());
  loop.set_faces({astronaut_face(image)});
  RecordedEdits shifted(image, cv::Point(12, 9));
  loop.calibrate(0, 2.0, shifted.edit());
  EXPECT_FALSE(loop.calibrated_change(0, 2.0).has_value());
  loop.calibrate(0, 1.0, shifted.edit());  // no re-detection: the box re-fit is the node's check
  EXPECT_TRUE(loop.calibrated_change(0, 1.0).has_value());
}

TEST(ClosedLoopCalibration, SettingsKeepTheirNodesSortedAndNonZero) {
  ClosedLoopCalibration loop(astronaut_image(), smile_model(), std::nullopt);
  EditCalibration settings;
  settings.nodes = {2, 0, -1, 1};
  loop.set_settings(settings);
  EXPECT_EQ(loop.settings().nodes, (std::vector<double>{-1, 1, 2}));
}

TEST(ClosedLoopCalibration, WithoutAVerifierOrWhenOffNothingIsEdited) {
  const cv::Mat image = astronaut_image();
  RecordedEdits edits(image);
  ClosedLoopCalibration open_loop(image, smile_model(), std::nullopt);
  open_loop.set_faces({astronaut_face(image)});
  EXPECT_FALSE(open_loop.active());
  EXPECT_EQ(open_loop.calibrate(0, 1.0, edits.edit()), 1.0);
  EXPECT_THROW(open_loop.calibrate(1, 1.0, edits.edit()), std::out_of_range);
  EMOTUNE_REQUIRE_LANDMARK_MODEL();
  ClosedLoopCalibration off(image, smile_model(), LandmarkDetector());
  off.set_faces({astronaut_face(image)});
  EditCalibration settings;
  settings.enabled = false;
  off.set_settings(settings);
  EXPECT_EQ(off.calibrate(0, 1.0, edits.edit()), 1.0);
  EXPECT_EQ(edits.count(), 0u);
}

// An edit with no eye line or no mouth to crop (InvalidArgument) ends the search at the
// gains tried; any other error is no degenerate face and reaches the caller.
TEST(ClosedLoopCalibration, DegenerateEditsEndTheSearchOtherErrorsPropagate) {
  EMOTUNE_REQUIRE_LANDMARK_MODEL();
  const cv::Mat image = astronaut_image();
  ClosedLoopCalibration loop(image, smile_model(), LandmarkDetector());
  loop.set_faces({astronaut_face(image)});
  int degenerate_edits = 0;
  const auto degenerate = [&](int, double, double) -> EditedCrop {
    ++degenerate_edits;
    throw InvalidArgument("face_frame: the eye centres coincide");
  };
  EXPECT_EQ(loop.calibrate(0, 1.0, degenerate), loop.settings().first_gain);  // the first gain, untried
  EXPECT_EQ(degenerate_edits, 2);  // the reach of node 2, then the node's first try
  loop.forget();
  const auto failing = [](int, double, double) -> EditedCrop { throw std::runtime_error("out of memory"); };
  EXPECT_THROW(loop.calibrate(0, 1.0, failing), std::runtime_error);
}

TEST(DetectorPool, MoreLeasesThanItsSizeCloneThePrototype) {
  EMOTUNE_REQUIRE_LANDMARK_MODEL();
  const cv::Mat image = astronaut_image();
  DetectorPool pool(LandmarkDetector(), 1);
  DetectorPool::Lease first(pool);
  DetectorPool::Lease second(pool);
  EXPECT_EQ(first.detector().detect(image).size(), 1u);
  EXPECT_EQ(second.detector().detect(image).size(), 1u);
}
