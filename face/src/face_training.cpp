#include "emotune/face/face_training.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <unordered_set>

#include "emotune/core/metrics.h"
#include "emotune/face/mouth_appearance.h"

namespace emotune {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Pairs built on the faces `rows`, renumbered to dataset rows (or kept local).
PairSet remap(const PairSet& local, const std::vector<int>& rows) {
  PairSet out;
  for (const auto& p : local.ordered) out.ordered.push_back({rows[p.higher], rows[p.lower]});
  for (const auto& p : local.similar) out.similar.push_back({rows[p.higher], rows[p.lower]});
  return out;
}

void append(PairSet& to, const PairSet& from) {
  to.ordered.insert(to.ordered.end(), from.ordered.begin(), from.ordered.end());
  to.similar.insert(to.similar.end(), from.similar.begin(), from.similar.end());
}

std::vector<double> attribute_of(const FaceDataset& d, const std::vector<int>& rows) {
  std::vector<double> a;
  for (int r : rows) a.push_back(d.attribute[r]);
  return a;
}

std::vector<int> expression_of(const FaceDataset& d, const std::vector<int>& rows) {
  std::vector<int> e;
  for (int r : rows) e.push_back(d.expression[r]);
  return e;
}

bool has_levels(const std::vector<int>& levels) {
  return std::count(levels.begin(), levels.end(), 0) > 0 && std::count(levels.begin(), levels.end(), 1) > 0;
}

// Training pairs of both label sources, indexed locally into `rows`.
PairSet training_pairs(const FaceDataset& d, const std::vector<int>& rows, const FaceModelTrainer& t) {
  PairSet pairs;
  PairSampling sampling{t.pair_fraction, t.max_pairs, t.seed, true};
  const std::vector<double> a = attribute_of(d, rows);
  if (std::count_if(a.begin(), a.end(), [](double v) { return std::isfinite(v); }) >= 2)
    append(pairs, pairs_from_scores(a, t.ordered_threshold, t.similar_threshold, sampling));
  const std::vector<int> e = expression_of(d, rows);
  if (has_levels(e)) {
    sampling.seed = t.seed + 1;
    sampling.include_similar = t.expression_similar_pairs;
    append(pairs, pairs_from_classes(e, sampling));
  }
  return pairs;
}

Matrix rows_of(const Matrix& m, const std::vector<int>& rows) {
  Matrix out(static_cast<Eigen::Index>(rows.size()), m.cols());
  for (std::size_t i = 0; i < rows.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = m.row(rows[i]);
  return out;
}

struct Standardizer {
  Vector mean, std;
  explicit Standardizer(const Matrix& X) {
    mean = X.colwise().mean().transpose();
    std = ((X.rowwise() - mean.transpose()).array().square().colwise().sum() / std::max<Eigen::Index>(1, X.rows() - 1))
              .sqrt()
              .transpose();
    std = std.cwiseMax(1e-9);
  }
  Matrix apply(const Matrix& X) const {
    return (X.rowwise() - mean.transpose()).array().rowwise() / std.transpose().array();
  }
};

std::vector<int> local_members(const std::vector<int>& cluster, int k) {
  std::vector<int> members;
  for (std::size_t i = 0; i < cluster.size(); ++i)
    if (cluster[i] == k) members.push_back(static_cast<int>(i));
  return members;
}
}  // namespace

FaceDataset make_face_dataset(const LandmarkCache& cache, const std::unordered_map<std::string, double>& attribute,
                              const std::unordered_map<std::string, std::string>& expressions, int jobs) {
  FaceDataset d;
  std::vector<Vector> features, poses;
  std::vector<const cv::Mat*> patches;
  for (std::size_t i = 0; i < cache.files.size(); ++i) {
    if (!cache.records[i].found) continue;
    const std::string& file = cache.files[i];
    const auto a = attribute.find(file);
    const auto e = expressions.find(file);
    const double value = a == attribute.end() ? kNaN : a->second;
    const int level = e == expressions.end() ? -1 : e->second == "happiness" ? 1 : e->second == "neutral" ? 0 : -1;
    if (!std::isfinite(value) && level < 0) continue;
    d.files.push_back(file);
    d.persons.push_back(file.substr(0, file.find('/')));
    d.attribute.push_back(value);
    d.expression.push_back(level);
    d.landmarks.push_back(cache.records[i].landmarks);
    d.mouth_patches.push_back(cache.records[i].mouth_patch);
    features.push_back(face_features(cache.records[i].landmarks));
    poses.push_back(pose_features(cache.records[i].landmarks));
    patches.push_back(&cache.records[i].mouth_patch);
  }
  d.features.resize(static_cast<Eigen::Index>(features.size()), kFaceFeatureDimension);
  d.poses.resize(static_cast<Eigen::Index>(poses.size()), kPoseFeatureDimension);
  for (std::size_t i = 0; i < features.size(); ++i) {
    d.features.row(static_cast<Eigen::Index>(i)) = features[i].transpose();
    d.poses.row(static_cast<Eigen::Index>(i)) = poses[i].transpose();
  }
  if (!patches.empty() && std::all_of(patches.begin(), patches.end(), [](const cv::Mat* p) { return !p->empty(); })) {
    d.mouths.resize(static_cast<Eigen::Index>(patches.size()), kMouthDescriptorDimension);
    parallel_for(patches.size(), jobs, [&](std::size_t i) {
      d.mouths.row(static_cast<Eigen::Index>(i)) = mouth_descriptor(*patches[i]).transpose();
    });
  }
  return d;
}

FaceModel FaceModelTrainer::train(const FaceDataset& data, const std::vector<int>& rows_in) const {
  std::vector<int> rows = rows_in;
  if (rows.empty()) {
    rows.resize(static_cast<std::size_t>(data.size()));
    std::iota(rows.begin(), rows.end(), 0);
  }
  const PairSet pairs = training_pairs(data, rows, *this);
  if (pairs.ordered.empty()) throw InvalidArgument("FaceModelTrainer: no ordered training pairs");

  FaceModel model;
  model.attribute = attribute;
  PoseClusterTrainer clustering_settings = clustering;
  clustering_settings.clusters = std::min<int>(clustering.clusters, static_cast<int>(rows.size()));
  model.clusters = clustering_settings.train(rows_of(data.poses, rows));
  const int K = model.clusters.size();
  const std::vector<int> cluster = model.clusters.assign(rows_of(data.poses, rows));

  // Ranker inputs: the geometric features, then the mouth's principal components.
  Matrix X = rows_of(data.features, rows);
  if (appearance_components > 0) {
    if (data.mouths.rows() != data.size())
      throw InvalidArgument("FaceModelTrainer: the faces have no mouth crops (appearance_components = 0 trains on "
                            "geometry alone)");
    const Matrix mouths = rows_of(data.mouths, rows);
    // The basis from evenly spaced training faces: 3,000 describe 12 directions of 924
    // values as well as all do, in a fifth of the time.
    std::vector<int> sample;
    const std::size_t step = std::max<std::size_t>(1, rows.size() / std::max(1, appearance_pca_faces));
    for (std::size_t i = 0; i < rows.size(); i += step) sample.push_back(static_cast<int>(i));
    model.appearance = PcaTrainer{appearance_components, 0.0}.train(rows_of(mouths, sample));
    X.conservativeResize(Eigen::NoChange, X.cols() + model.appearance.output_dimension());
    X.rightCols(model.appearance.output_dimension()) = model.appearance.project(mouths);
  }
  const Standardizer standardize(X);
  const Matrix Z = standardize.apply(X);
  const Eigen::Index D = X.cols();
  // Unit-length directions on standardized features, one column per cluster: the
  // cluster's own ranker shrunk towards the ranker of all faces, with weight
  // n_k / (n_k + cluster_prior) on its own (n_k = the cluster's training faces).
  const Vector global = ranker.train(Z, pairs).weights.normalized();
  Matrix W(D, K);
  // Clusters are independent: each thread writes its own column (and below, its own model).
  parallel_for(static_cast<std::size_t>(K), jobs, [&](std::size_t cluster_index) {
    const int k = static_cast<int>(cluster_index);
    const std::vector<int> members = local_members(cluster, k);
    const double own_weight = std::isfinite(cluster_prior) ? members.size() / (members.size() + std::max(0.0, cluster_prior)) : 0.0;
    W.col(k) = global;
    if (own_weight <= 0.0) return;
    std::vector<int> local_index(rows.size(), -1);
    for (std::size_t i = 0; i < members.size(); ++i) local_index[static_cast<std::size_t>(members[i])] = static_cast<int>(i);
    PairSet own = filter_pairs(pairs, [&](int i) { return local_index[static_cast<std::size_t>(i)] >= 0; });
    for (auto* kind : {&own.ordered, &own.similar})
      for (auto& p : *kind) p = {local_index[static_cast<std::size_t>(p.higher)], local_index[static_cast<std::size_t>(p.lower)]};
    // A cluster without ordered pairs of its own keeps the ranker of all faces.
    if (own.ordered.empty()) return;
    const Vector w = ranker.train(rows_of(Z, members), own).weights.normalized();
    W.col(k) = own_weight * w + (1.0 - own_weight) * global;
  });

  model.models.resize(static_cast<std::size_t>(K));
  parallel_for(static_cast<std::size_t>(K), jobs, [&](std::size_t cluster_index) {
    const int k = static_cast<int>(cluster_index);
    std::vector<int> members = local_members(cluster, k);
    // Too few faces for a cluster's own statistics and regressor: use every face.
    if (members.size() < 12) {
      members.resize(rows.size());
      std::iota(members.begin(), members.end(), 0);
    }
    FaceClusterModel m;
    m.training_faces = static_cast<int>(local_members(cluster, k).size());
    m.ranker.weights = W.col(k).cwiseQuotient(standardize.std);  // back to raw features
    const Matrix Xk = rows_of(X, members);
    const Vector s = Xk * m.ranker.weights;
    // z-score statistics: of this cluster's faces, or of all training faces scored by this
    // cluster's ranker (then clusters whose faces are happier on average stay happier).
    const Vector reference = cluster_statistics ? s : Vector(X * m.ranker.weights);
    m.ranker.score_mean = reference.mean();
    m.ranker.score_std = std::max(
        std::sqrt((reference.array() - reference.mean()).square().sum() / std::max<Eigen::Index>(1, reference.size() - 1)),
        1e-12);
    m.regressor = train_strength_regressor(s, Xk.leftCols(kFaceFeatureDimension), regressor);
    model.models[cluster_index] = std::move(m);
  });

  const bool has_crops = data.mouth_patches.size() == static_cast<std::size_t>(data.size()) &&
                         std::none_of(rows.begin(), rows.end(), [&](int r) { return data.mouth_patches[r].empty(); });
  if (mouth_texture && has_crops) {
    std::vector<cv::Mat> patches;
    std::vector<Landmarks> landmarks;
    std::vector<double> strengths;
    for (int r : rows) {
      patches.push_back(data.mouth_patches[r]);
      landmarks.push_back(data.landmarks[r]);
      strengths.push_back(model.score_measured(data.poses.row(r).transpose(), data.features.row(r).transpose(),
                                               model.uses_appearance() ? Vector(data.mouths.row(r).transpose()) : Vector())
                              .strength);
    }
    MouthTextureTrainer texture_trainer = texture;
    texture_trainer.jobs = jobs;
    model.texture = texture_trainer.train(patches, landmarks, strengths);
  }
  return model;
}

RidgeScorer fit_ridge(const Matrix& X, const Vector& target, double lambda) {
  if (X.rows() != target.size() || X.rows() < 2) throw InvalidArgument("fit_ridge: need >= 2 rows and one target each");
  const Standardizer standardize(X);
  const Matrix Z = standardize.apply(X);
  const double mean = target.mean();
  // Closed-form ridge; 98 unknowns make the normal equations the simplest exact solve.
  const Matrix A = Z.transpose() * Z + lambda * Matrix::Identity(Z.cols(), Z.cols());
  const Vector w = A.ldlt().solve(Z.transpose() * (target.array() - mean).matrix());
  RidgeScorer r;
  r.weights = w.cwiseQuotient(standardize.std);
  r.bias = mean - r.weights.dot(standardize.mean);
  return r;
}

namespace {
struct TestPairs {
  PairSet attribute_05, attribute_10, expression;  // dataset rows
};

TestPairs test_pairs(const FaceDataset& d, const std::vector<int>& rows, std::uint64_t seed) {
  TestPairs t;
  const PairSampling sampling{1.0, 2000000, seed, false};
  const std::vector<double> a = attribute_of(d, rows);
  if (std::count_if(a.begin(), a.end(), [](double v) { return std::isfinite(v); }) >= 2) {
    t.attribute_05 = remap(pairs_from_scores(a, 0.5, 0.0, sampling), rows);
    t.attribute_10 = remap(pairs_from_scores(a, 1.0, 0.0, sampling), rows);
  }
  const std::vector<int> e = expression_of(d, rows);
  if (has_levels(e)) t.expression = remap(pairs_from_classes(e, sampling), rows);
  return t;
}

double accuracy(const Vector& scores, const std::vector<RankPair>& pairs) {
  return pairs.empty() ? kNaN : pairwise_accuracy(scores, pairs);
}

PairAccuracies accuracies(const Vector& scores, const TestPairs& t) {
  PairAccuracies a;
  a.attribute_05 = accuracy(scores, t.attribute_05.ordered);
  a.attribute_10 = accuracy(scores, t.attribute_10.ordered);
  a.expression = accuracy(scores, t.expression.ordered);
  a.attribute_05_pairs = t.attribute_05.ordered.size();
  a.attribute_10_pairs = t.attribute_10.ordered.size();
  a.expression_pairs = t.expression.ordered.size();
  return a;
}

// Running mean over repeats; NaN entries (no pairs) stay out of the mean.
struct AccuracyMean {
  double sum[3] = {0, 0, 0};
  int count[3] = {0, 0, 0};
  double pairs[3] = {0, 0, 0};
  void add(const PairAccuracies& a) {
    const double v[3] = {a.attribute_05, a.attribute_10, a.expression};
    const std::size_t n[3] = {a.attribute_05_pairs, a.attribute_10_pairs, a.expression_pairs};
    for (int i = 0; i < 3; ++i) {
      if (std::isfinite(v[i])) sum[i] += v[i], ++count[i];
      pairs[i] += static_cast<double>(n[i]);
    }
  }
  PairAccuracies mean(int repeats) const {
    PairAccuracies a;
    double* out[3] = {&a.attribute_05, &a.attribute_10, &a.expression};
    std::size_t* n[3] = {&a.attribute_05_pairs, &a.attribute_10_pairs, &a.expression_pairs};
    for (int i = 0; i < 3; ++i) {
      *out[i] = count[i] ? sum[i] / count[i] : kNaN;
      *n[i] = static_cast<std::size_t>(std::llround(pairs[i] / std::max(1, repeats)));
    }
    return a;
  }
};

// Train/test halves: faces at random, or people at random (no identity on both sides).
std::pair<std::vector<int>, std::vector<int>> split_halves(const FaceDataset& d, bool by_identity, std::mt19937_64& rng) {
  std::vector<int> train, test;
  if (by_identity) {
    std::vector<std::string> people(d.persons);
    std::sort(people.begin(), people.end());
    people.erase(std::unique(people.begin(), people.end()), people.end());
    std::shuffle(people.begin(), people.end(), rng);
    const std::unordered_set<std::string> train_people(people.begin(), people.begin() + static_cast<std::ptrdiff_t>(people.size() / 2));
    for (int i = 0; i < d.size(); ++i) (train_people.count(d.persons[i]) ? train : test).push_back(i);
  } else {
    std::vector<int> all(static_cast<std::size_t>(d.size()));
    std::iota(all.begin(), all.end(), 0);
    std::shuffle(all.begin(), all.end(), rng);
    train.assign(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(all.size() / 2));
    test.assign(all.begin() + static_cast<std::ptrdiff_t>(all.size() / 2), all.end());
  }
  return {train, test};
}

// Baseline scores for the test faces: one ridge per label source.
Vector ridge_scores(const FaceDataset& d, const std::vector<int>& train, bool use_expression, double lambda) {
  std::vector<int> labelled;
  std::vector<double> target;
  for (int r : train) {
    if (use_expression ? d.expression[r] >= 0 : std::isfinite(d.attribute[r])) {
      labelled.push_back(r);
      target.push_back(use_expression ? d.expression[r] : d.attribute[r]);
    }
  }
  Vector scores = Vector::Constant(d.size(), 0.0);
  if (labelled.size() < 2) return scores;
  const RidgeScorer ridge = fit_ridge(rows_of(d.features, labelled), Eigen::Map<Vector>(target.data(), static_cast<Eigen::Index>(target.size())), lambda);
  for (int i = 0; i < d.size(); ++i) scores[i] = ridge.score(d.features.row(i).transpose());
  return scores;
}
}  // namespace

FaceEvaluation evaluate_face_model(const FaceDataset& data, const FaceModelTrainer& trainer,
                                   const FaceEvaluationSettings& settings, const ProgressCallback& progress) {
  FaceEvaluation result;
  const std::size_t steps = 2 * static_cast<std::size_t>(settings.repeats) * settings.fractions.size();
  std::size_t done = 0;
  for (int by_identity = 0; by_identity < 2; ++by_identity) {
    std::mt19937_64 rng(settings.seed + 1000 * by_identity);
    const std::size_t F = settings.fractions.size();
    const int K = trainer.clustering.clusters;
    std::vector<AccuracyMean> model_mean(F), baseline_mean(F);
    std::vector<std::vector<AccuracyMean>> cluster_mean(F, std::vector<AccuracyMean>(static_cast<std::size_t>(K)));
    for (int rep = 0; rep < settings.repeats; ++rep) {
      const auto [train, test] = split_halves(data, by_identity != 0, rng);
      const TestPairs pairs = test_pairs(data, test, settings.seed + static_cast<std::uint64_t>(rep));
      const Vector ridge_attribute = ridge_scores(data, train, false, settings.ridge_lambda);
      const Vector ridge_expression = ridge_scores(data, train, true, settings.ridge_lambda);
      PairAccuracies baseline = accuracies(ridge_attribute, pairs);
      baseline.expression = accuracies(ridge_expression, pairs).expression;
      for (std::size_t f = 0; f < F; ++f) {
        FaceModelTrainer t = trainer;
        t.pair_fraction = settings.fractions[f];
        t.seed = trainer.seed + static_cast<std::uint64_t>(rep);
        const FaceModel model = t.train(data, train);
        Vector strength = Vector::Zero(data.size());
        std::vector<int> cluster(static_cast<std::size_t>(data.size()), -1);
        for (int r : test) {
          const FaceScore s = model.score_measured(data.poses.row(r).transpose(), data.features.row(r).transpose(),
                                                   model.uses_appearance() ? Vector(data.mouths.row(r).transpose()) : Vector());
          strength[r] = s.strength;
          cluster[static_cast<std::size_t>(r)] = s.cluster;
        }
        model_mean[f].add(accuracies(strength, pairs));
        baseline_mean[f].add(baseline);
        for (int k = 0; k < std::min(K, model.clusters.size()); ++k) {
          const auto in_k = [&](int i) { return cluster[static_cast<std::size_t>(i)] == k; };
          TestPairs own{filter_pairs(pairs.attribute_05, in_k), filter_pairs(pairs.attribute_10, in_k),
                        filter_pairs(pairs.expression, in_k)};
          cluster_mean[f][static_cast<std::size_t>(k)].add(accuracies(strength, own));
        }
        if (progress) progress(++done, steps);
      }
    }
    auto& rows = by_identity ? result.identity_split : result.image_split;
    for (std::size_t f = 0; f < F; ++f) {
      FaceEvaluationRow row;
      row.fraction = settings.fractions[f];
      row.model = model_mean[f].mean(settings.repeats);
      row.baseline = baseline_mean[f].mean(settings.repeats);
      for (const auto& c : cluster_mean[f]) row.per_cluster.push_back(c.mean(settings.repeats));
      rows.push_back(row);
    }
  }
  return result;
}

}  // namespace emotune
