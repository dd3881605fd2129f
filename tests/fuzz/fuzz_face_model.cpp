// Face model text -> parse_face_model, and a model that loads is then used as an edit uses
// it: the mean LFW face (tests/data/face/mean_shape_68.txt) on a grey test card is scored,
// its landmarks moved one step happier and the mouth texture applied. ModelFormatError
// (loading) and InvalidArgument (an edit the model cannot make) are the documented
// refusals; anything else fails the run.
#include <string>

#include <opencv2/core.hpp>

#include "emotune/core/model_io.h"
#include "emotune/core/types.h"
#include "emotune/face/face_model.h"
#include "fuzz_input.h"
#include "mean_face.h"

namespace {

struct Face {
  emotune::Landmarks landmarks = emotune::fuzz::mean_face();
  cv::Mat image;  // a grey ramp, 250 x 250 as the LFW photos
};

const Face& test_face() {
  static const Face face = [] {
    Face f;
    f.image.create(250, 250, CV_8UC3);
    for (int y = 0; y < f.image.rows; ++y)
      for (int x = 0; x < f.image.cols; ++x) f.image.at<cv::Vec3b>(y, x) = cv::Vec3b::all(static_cast<uchar>(x + y));
    return f;
  }();
  return face;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = emotune::fuzz::as_text(data, size);
  emotune::FaceModel model;
  try {
    model = emotune::parse_face_model(text, emotune::fuzz::model_file_name(text));
  } catch (const emotune::ModelFormatError&) {
    return 0;
  }
  const Face& face = test_face();
  try {
    const emotune::FaceScore before = model.score(face.image, face.landmarks);
    const emotune::Landmarks moved = model.moved_landmarks(face.landmarks, before, 1.0);
    cv::Mat edited = face.image.clone();
    model.texture.apply(edited, moved, 1.0, 20.0, cv::Rect(0, 0, edited.cols, edited.rows));
  } catch (const emotune::InvalidArgument&) {
  }
  return 0;
}
