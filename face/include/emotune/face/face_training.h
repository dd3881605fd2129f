#pragma once
// Training and evaluating a FaceModel on labelled faces (paper section 5 and its
// evaluation protocol). FaceModelTrainer holds the recipe; train() returns a FaceModel.
//
// Thread safety: plain values; the functions read their arguments only and may run on
// many threads at once (each uses `jobs` threads of its own).
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "emotune/core/pairs.h"
#include "emotune/core/parallel.h"
#include "emotune/core/rank_svm.h"
#include "emotune/core/strength_regressor.h"
#include "emotune/face/face_model.h"
#include "emotune/face/landmark_cache.h"

namespace emotune {

// The faces found, with their features and labels. Row i of every member is face i.
struct FaceDataset {
  std::vector<std::string> files;    // relative paths
  std::vector<std::string> persons;  // identity of each face (LFW folder)
  Matrix features;                   // n x 98 face features
  Matrix poses;                      // n x 34 pose features
  Matrix mouths;                     // n x 924 mouth_descriptor values; no columns when a
                                     // face has no mouth crop (e.g. a synthetic cache)
  std::vector<double> attribute;     // real-valued attribute (Kumar), NaN when unlabelled
  std::vector<int> expression;       // 1 happiness, 0 neutral, -1 other or unlabelled
  std::vector<Landmarks> landmarks;  // the detected landmarks
  std::vector<cv::Mat> mouth_patches;  // mouth_patch crops; empty when a face has none

  int size() const { return static_cast<int>(files.size()); }
};

// Keeps the faces of `cache` that were found and carry at least one label (a finite
// `attribute` value or a happiness / neutral expression). Either map may be empty. Mouth
// descriptors are computed (on `jobs` threads) when every kept face has a mouth crop.
// Throws InvalidArgument (face_frame) for a found record with degenerate landmarks.
FaceDataset make_face_dataset(const LandmarkCache& cache, const std::unordered_map<std::string, double>& attribute,
                              const std::unordered_map<std::string, std::string>& expressions, int jobs = 0);

// The recipe (documented in docs/face-model.md). Training pairs come from two sources on
// the same faces: real-valued attribute pairs (|a_i - a_j| >= ordered_threshold ordered,
// <= similar_threshold similar) and expression pairs (happiness > neutral; same class
// similar when expression_similar_pairs), each sampled with `pair_fraction` and capped at
// max_pairs per kind. Each cluster's ranker is trained on the pairs within the cluster and
// shrunk towards the ranker of all faces: direction n_k/(n_k + cluster_prior) own, the rest
// global (n_k = the cluster's training faces). cluster_prior = 0 trains each cluster alone
// (the paper); infinity gives every cluster the global ranker (clusters then only set the
// z-score statistics and the regressors). With appearance_components > 0 the rankers
// also read that many principal components of the mouth descriptors (PCA fitted on
// evenly spaced training faces, at least appearance_pca_faces of them when there are
// that many); the regressors always map to the 98 geometric features. With
// mouth_texture and a mouth crop for every face, the model's MouthTexture is learned from
// the training faces' crops and their strengths under the trained model (no image is decoded).
struct FaceModelTrainer {
  std::string attribute = "happiness";
  PoseClusterTrainer clustering;
  RankSvmTrainer ranker{1.0, 50, 1e-6};
  double ordered_threshold = 0.5;
  double similar_threshold = 0.1;
  bool expression_similar_pairs = true;
  double pair_fraction = 1.0;
  std::size_t max_pairs = 1500000;
  double cluster_prior = 1000.0;
  int appearance_components = 12;
  int appearance_pca_faces = 3000;  // the appearance PCA is fitted on about this many training faces
  bool cluster_statistics = false;  // z-scores over all training faces (true: the cluster's faces only)
  MlpRegressorTrainer regressor;
  bool mouth_texture = true;
  MouthTextureTrainer texture;
  std::uint64_t seed = 1;
  int jobs = 0;  // threads for the per-cluster rankers and regressors (0: all cores); same result for any

  // rows: the faces of `data` to train on (all when empty). ensures: the same data and
  // recipe give the same model, for any `jobs`. Throws InvalidArgument when there are no
  // ordered training pairs, or appearance_components > 0 and `data` has no mouths, and
  // what the trainers of core throw (InvalidArgument).
  FaceModel train(const FaceDataset& data, const std::vector<int>& rows = {}) const;
};

// Ridge regression from the 98 features to a target, no clusters: the baseline.
struct RidgeScorer {
  Vector weights;
  double bias = 0.0;
  double score(const Eigen::Ref<const Vector>& x) const { return weights.dot(x) + bias; }
};
// Standardizes the columns of X internally; lambda is on the standardized scale.
// requires: X.rows() == target.size() >= 2 (else InvalidArgument).
RidgeScorer fit_ridge(const Matrix& X, const Vector& target, double lambda = 1.0);

// The paper's protocol with three kinds of held-out pairs.
struct FaceEvaluationSettings {
  std::vector<double> fractions{0.1, 0.3, 0.5, 0.7, 0.9};
  int repeats = 3;
  std::uint64_t seed = 1;
  double ridge_lambda = 1.0;
};

// Accuracies (NaN when a kind has no test pairs) and how many test pairs they came from.
struct PairAccuracies {
  double attribute_05 = 0, attribute_10 = 0, expression = 0;
  std::size_t attribute_05_pairs = 0, attribute_10_pairs = 0, expression_pairs = 0;
};

struct FaceEvaluationRow {
  double fraction = 0;
  PairAccuracies model;                    // averaged over repeats
  PairAccuracies baseline;                 // global ridge, same training faces (all labels)
  std::vector<PairAccuracies> per_cluster;  // model, pairs with both faces in cluster k
                                           // (clusters are numbered by size in each repeat)
};

struct FaceEvaluation {
  std::vector<FaceEvaluationRow> image_split;     // random half of the faces
  std::vector<FaceEvaluationRow> identity_split;  // random half of the people
};

// For each split kind, repeat, and fraction: trains `trainer` (with that pair fraction)
// on the training half, scores the test half with z-scores, and counts ordered test
// pairs. The ridge baseline is fitted on the same training faces (attribute values for
// attribute pairs, happiness = 1 / neutral = 0 for expression pairs). Throws what
// FaceModelTrainer::train throws.
FaceEvaluation evaluate_face_model(const FaceDataset& data, const FaceModelTrainer& trainer,
                                   const FaceEvaluationSettings& settings = {},
                                   const ProgressCallback& progress = {});

}  // namespace emotune
