#include "emotune/face/face_model.h"

#include <cstdlib>
#include <filesystem>

#include "emotune/core/model_io.h"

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

FaceScore FaceModel::score(const Landmarks& landmarks) const {
  FaceScore s;
  s.cluster = cluster_of(landmarks);
  const LinearRanker& ranker = model_for(*this, s.cluster).ranker;
  const Vector x = face_features(landmarks);
  s.score = ranker.score(Eigen::Ref<const Vector>(x));  // Ref: a plain Vector also matches score(Matrix)
  s.strength = (s.score - ranker.score_mean) / ranker.score_std;
  return s;
}

FaceScore FaceModel::score(const cv::Mat& /*image: no appearance part yet*/, const Landmarks& landmarks) const {
  return score(landmarks);
}

Landmarks FaceModel::moved_landmarks(const Landmarks& landmarks, double delta) const {
  return delta == 0.0 ? landmarks : moved_landmarks(landmarks, score(landmarks), delta);
}

Landmarks FaceModel::moved_landmarks(const Landmarks& landmarks, const FaceScore& s, double delta) const {
  if (delta == 0.0) return landmarks;
  const FaceClusterModel& m = model_for(*this, s.cluster);
  const double target = s.score + delta * m.ranker.score_std;
  return apply_feature_change(landmarks, m.regressor.predict(target) - m.regressor.predict(s.score));
}

void save_face_model(const std::string& path, const FaceModel& model) {
  if (model.clusters.size() == 0 || static_cast<int>(model.models.size()) != model.clusters.size())
    throw InvalidArgument("save_face_model: clusters and models differ in number");
  save_model_file(path, kFaceModelFormat, kFaceModelVersion, [&](cv::FileStorage& fs) {
    fs << "attribute" << model.attribute;
    write_pose_clusters(fs, "clusters", model.clusters);
    fs << "models" << "[";
    for (const auto& m : model.models) {
      fs << "{";
      fs << "training_faces" << m.training_faces;
      write_ranker(fs, "ranker", m.ranker);
      write_regressor(fs, "regressor", m.regressor);
      fs << "}";
    }
    fs << "]";
  });
}

FaceModel load_face_model(const std::string& path) {
  FaceModel model;
  load_model_file(path, kFaceModelFormat, kFaceModelVersion, [&](const ModelReader& root, int) {
    model.attribute = root.text("attribute");
    model.clusters = read_pose_clusters(root.child("clusters"), kPoseFeatureDimension);
    const ModelReader models = root.child("models");
    if (models.size() != model.clusters.size())
      root.fail("models", "expected " + std::to_string(model.clusters.size()) + " cluster models, found " +
                              std::to_string(models.size()));
    for (int k = 0; k < models.size(); ++k) {
      const ModelReader e = models.element(k);
      FaceClusterModel m;
      m.training_faces = e.integer("training_faces");
      m.ranker = read_ranker(e.child("ranker"), kFaceFeatureDimension);
      m.regressor = read_regressor(e.child("regressor"), kFaceFeatureDimension);
      if (!(m.ranker.score_std > 0)) e.fail("ranker.score_std", "must be positive");
      model.models.push_back(std::move(m));
    }
  });
  return model;
}

std::string default_face_model_path() {
  if (const char* env = std::getenv("EMOTUNE_FACE_MODEL"); env && *env) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  const fs::path dir = exe.parent_path();
  for (const fs::path& candidate : {dir / "../../resources/face/happiness.yml", dir / "../share/emotune/face/happiness.yml",
                                    fs::path(EMOTUNE_RESOURCE_DIR) / "face/happiness.yml"})
    if (fs::is_regular_file(candidate, ec)) return fs::weakly_canonical(candidate, ec).string();
  return {};
}

}  // namespace emotune
