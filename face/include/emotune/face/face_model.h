#pragma once
// FaceModel: one attribute (e.g. happiness) learned per pose cluster. Per cluster a
// LinearRanker (features -> score) and a StrengthRegressor (score -> the 98 geometric
// features). The ranker reads the 98 geometric features and, in an appearance model, a few
// principal components of the mouth's appearance (mouth_appearance.h) after them.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "emotune/core/pca.h"
#include "emotune/core/rank_svm.h"
#include "emotune/core/strength_regressor.h"
#include "emotune/face/face_features.h"
#include "emotune/face/mouth_texture.h"
#include "emotune/face/pose_clusters.h"

namespace emotune {

struct FaceClusterModel {
  LinearRanker ranker;           // score_mean / score_std: the z-score statistics (see FaceModelTrainer)
                                 // weights: 98 geometric, then appearance.output_dimension() values
  StrengthRegressor regressor;   // ranker score -> 98 geometric face features
  int training_faces = 0;
};

// A face's place in the model.
struct FaceScore {
  int cluster = 0;
  double score = 0.0;     // raw ranker score r_k(x)
  double strength = 0.0;  // z-score (score - mean_k) / std_k: comparable across clusters
};

// A value: cheap enough to copy, and every const member may be called from many threads.
struct FaceModel {
  std::string attribute;                 // what the strength measures, e.g. "happiness"
  PoseClusters clusters;
  Pca appearance;                        // mouth_descriptor -> appearance features; empty
                                         // (no components) in a geometry-only model
  std::vector<FaceClusterModel> models;  // one per cluster
  MouthTexture texture;                  // how the lower face's shading changes with strength;
                                         // empty: edits change the geometry only

  // True when the rankers read the mouth's pixels (score needs the image).
  bool uses_appearance() const { return appearance.output_dimension() > 0; }

  // The pose cluster the face belongs to (PoseClusters::nearest). requires: a loaded or
  // trained model (InvalidArgument when there are no clusters).
  int cluster_of(const Landmarks& landmarks) const;
  // The canonical score. `image` is the 8-bit picture the landmarks were found in
  // (detection_image of the photo, 1, 3 or 4 channels): an appearance model reads the
  // mouth's pixels there (mouth_patch; its errors are InvalidArgument); a geometry-only
  // model ignores it. The result is finite (else InvalidArgument). requires:
  // clusters.size() == models.size() > 0 (a loaded or trained model; else InvalidArgument).
  FaceScore score(const cv::Mat& image, const Landmarks& landmarks) const;
  // From the landmarks alone: geometry-only models; std::logic_error for an appearance model.
  FaceScore score(const Landmarks& landmarks) const;
  // From measurements made before (training and evaluation): pose_features, face_features
  // and, for an appearance model, mouth_descriptor of the face (ignored otherwise).
  // Throws InvalidArgument for vectors of the wrong size or a non-finite result.
  FaceScore score_measured(const Vector& pose, const Vector& geometry, const Vector& mouth) const;

  // The paper's edit (Chan et al. 2019, section 5): with s0 = r_k(x) and sigma = std_k (the
  // ranker's score_std), returns the detected landmarks plus (f(s0 + delta*sigma) - f(s0))
  // mapped back to image coordinates. delta = 0 returns `landmarks` unchanged; only inner
  // points move, the jaw stays. delta is in z-score units (strength changes by delta).
  // `before` is the face's score (as score() gave it): its cluster and raw score are s0.
  // Throws InvalidArgument if the result would not be finite (a non-finite score or delta).
  Landmarks moved_landmarks(const Landmarks& landmarks, const FaceScore& before, double delta) const;
  // The same with before = score(landmarks) (geometry-only models; std::logic_error otherwise).
  Landmarks moved_landmarks(const Landmarks& landmarks, double delta) const;
};

inline constexpr const char* kFaceModelFormat = "emotune-face-model";
// Version 2 added the appearance part (version-1 files load as geometry-only models),
// version 3 the mouth texture (older files load without it).
inline constexpr int kFaceModelVersion = 3;

// YAML, or JSON for a .json name (XML for .xml), written atomically via core model_io;
// an existing file is replaced. Throws InvalidArgument when clusters and models differ in
// number or a vector or matrix holds a non-finite value, FileError when the file cannot be written.
void save_face_model(const std::string& path, const FaceModel& model);
// Throws ModelFormatError naming the file and the bad field (also for an appearance part
// made with another mouth_appearance_layout()). What loads is usable: every value finite,
// the mouth texture's within float range.
FaceModel load_face_model(const std::string& path);
// The same from the text of a model file; `name` names it in errors, and its extension
// picks the parser as for a file (core's parse_model_text). Throws ModelFormatError.
FaceModel parse_face_model(const std::string& text, const std::string& name);

// The shipped happiness model: $EMOTUNE_FACE_MODEL when set, else face/happiness.yml in
// the resources folder (the one lookup of emotune/core/resources.h); empty when neither.
// The variable's value is returned even if no such file exists (the reader says so).
// Reads the environment and the file system; safe from any thread.
std::string default_face_model_path();

}  // namespace emotune
