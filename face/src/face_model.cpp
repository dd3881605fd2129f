#include "emotune/face/face_model.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "emotune/core/model_io.h"
#include "emotune/core/resources.h"
#include "emotune/face/mouth_appearance.h"

namespace emotune {
namespace fs = std::filesystem;

namespace {
const FaceClusterModel& model_for(const FaceModel& m, int cluster) {
  if (m.clusters.size() == 0 || static_cast<int>(m.models.size()) != m.clusters.size())
    throw InvalidArgument("FaceModel: not trained or loaded (clusters and models differ)");
  return m.models[static_cast<std::size_t>(cluster)];
}
}  // namespace

int FaceModel::cluster_of(const Landmarks& landmarks) const { return clusters.nearest(pose_features(landmarks)); }

FaceScore FaceModel::score_measured(const Vector& pose, const Vector& geometry, const Vector& mouth) const {
  FaceScore s;
  s.cluster = clusters.nearest(pose);
  const LinearRanker& ranker = model_for(*this, s.cluster).ranker;
  if (uses_appearance()) {
    if (mouth.size() != appearance.input_dimension())
      throw InvalidArgument("FaceModel::score: expected a mouth descriptor of " +
                            std::to_string(appearance.input_dimension()) + " values");
    Vector x(geometry.size() + appearance.output_dimension());
    x << geometry, appearance.project(mouth);
    s.score = ranker.score(Eigen::Ref<const Vector>(x));
  } else {
    s.score = ranker.score(Eigen::Ref<const Vector>(geometry));  // Ref: a plain Vector also matches score(Matrix)
  }
  s.strength = (s.score - ranker.score_mean) / ranker.score_std;
  if (!std::isfinite(s.strength)) throw InvalidArgument("FaceModel::score: non-finite score (bad features)");
  return s;
}

FaceScore FaceModel::score(const Landmarks& landmarks) const {
  if (uses_appearance())
    throw std::logic_error("FaceModel::score: this model reads the mouth's pixels: pass the image too");
  return score_measured(pose_features(landmarks), face_features(landmarks), Vector());
}

FaceScore FaceModel::score(const cv::Mat& image, const Landmarks& landmarks) const {
  const Vector mouth = uses_appearance() ? mouth_descriptor(mouth_patch(image, landmarks)) : Vector();
  return score_measured(pose_features(landmarks), face_features(landmarks), mouth);
}

Landmarks FaceModel::moved_landmarks(const Landmarks& landmarks, double delta) const {
  return delta == 0.0 ? landmarks : moved_landmarks(landmarks, score(landmarks), delta);
}

Landmarks FaceModel::moved_landmarks(const Landmarks& landmarks, const FaceScore& s, double delta) const {
  if (delta == 0.0) return landmarks;
  const FaceClusterModel& m = model_for(*this, s.cluster);
  const double target = s.score + delta * m.ranker.score_std;
  if (!std::isfinite(target)) throw InvalidArgument("FaceModel::moved_landmarks: non-finite score or change");
  const Landmarks moved = apply_feature_change(landmarks, m.regressor.predict(target) - m.regressor.predict(s.score));
  for (const auto& p : moved)
    if (!std::isfinite(p.x) || !std::isfinite(p.y))
      throw InvalidArgument("FaceModel::moved_landmarks: the change is too large to represent");
  return moved;
}

void save_face_model(const std::string& path, const FaceModel& model) {
  if (model.clusters.size() == 0 || static_cast<int>(model.models.size()) != model.clusters.size())
    throw InvalidArgument("save_face_model: clusters and models differ in number");
  save_model_file(path, kFaceModelFormat, kFaceModelVersion, [&](cv::FileStorage& fs) {
    fs << "attribute" << model.attribute;
    write_pose_clusters(fs, "clusters", model.clusters);
    fs << "appearance_components" << model.appearance.output_dimension();
    if (model.uses_appearance()) {
      fs << "appearance_layout" << mouth_appearance_layout();
      write_pca(fs, "appearance", model.appearance);
    }
    fs << "models" << "[";
    for (const auto& m : model.models) {
      fs << "{";
      fs << "training_faces" << m.training_faces;
      write_ranker(fs, "ranker", m.ranker);
      write_regressor(fs, "regressor", m.regressor);
      fs << "}";
    }
    fs << "]";
    fs << "has_texture" << static_cast<int>(!model.texture.empty());
    if (!model.texture.empty()) write_mouth_texture(fs, "texture", model.texture);
  });
}

namespace {

FaceModel read_face_model(const ModelReader& root, int version) {
  FaceModel model;
  model.attribute = root.text("attribute");
  model.clusters = read_pose_clusters(root.child("clusters"), kPoseFeatureDimension);
  const int components = version >= 2 ? root.integer("appearance_components") : 0;
  if (components < 0) root.fail("appearance_components", "must not be negative");
  if (components > 0) {
    if (root.text("appearance_layout") != mouth_appearance_layout())
      root.fail("appearance_layout", "made for another mouth descriptor; this build uses '" +
                                         std::string(mouth_appearance_layout()) + "'");
    model.appearance = read_pca(root.child("appearance"));
    if (model.appearance.input_dimension() != kMouthDescriptorDimension ||
        model.appearance.output_dimension() != components)
      root.fail("appearance", "expected " + std::to_string(kMouthDescriptorDimension) + " inputs and " +
                                  std::to_string(components) + " components");
  }
  const ModelReader models = root.child("models");
  if (models.size() != model.clusters.size())
    root.fail("models", "expected " + std::to_string(model.clusters.size()) + " cluster models, found " +
                            std::to_string(models.size()));
  for (int k = 0; k < models.size(); ++k) {
    const ModelReader e = models.element(k);
    FaceClusterModel m;
    m.training_faces = e.integer("training_faces");
    if (m.training_faces < 0) e.fail("training_faces", "must not be negative");
    m.ranker = read_ranker(e.child("ranker"), kFaceFeatureDimension + components);
    m.regressor = read_regressor(e.child("regressor"), kFaceFeatureDimension);
    if (!(m.ranker.score_std > 0)) e.fail("ranker.score_std", "must be positive");
    model.models.push_back(std::move(m));
  }
  if (version >= 3 && root.integer("has_texture")) model.texture = read_mouth_texture(root.child("texture"));
  return model;
}

}  // namespace

FaceModel load_face_model(const std::string& path) {
  FaceModel model;
  load_model_file(path, kFaceModelFormat, kFaceModelVersion,
                  [&](const ModelReader& root, int version) { model = read_face_model(root, version); });
  return model;
}

FaceModel parse_face_model(const std::string& text, const std::string& name) {
  FaceModel model;
  parse_model_text(text, name, kFaceModelFormat, kFaceModelVersion,
                   [&](const ModelReader& root, int version) { model = read_face_model(root, version); });
  return model;
}

std::string default_face_model_path() { return shipped_resource("face/happiness.yml", "EMOTUNE_FACE_MODEL").string(); }

}  // namespace emotune
