#include "emotune/core/model_io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

namespace emotune {
namespace {

namespace fs = std::filesystem;

class ModelIo : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("emotune_core_" + std::to_string(::getpid()) + "_" + std::string(info->name()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  static std::string read(const std::string& file) {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  static void write(const std::string& file, const std::string& text) {
    std::ofstream(file, std::ios::binary) << text;
  }
  // Replaces the first occurrence of `from` in the file's text (which must exist).
  static void edit(const std::string& file, const std::string& from, const std::string& to) {
    std::string text = read(file);
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    write(file, text);
  }

  // Saves `model`, replaces `from` by `to` in the file and expects `load` to refuse it.
  template <class Save, class Model, class Load>
  void expect_edit_refused(Save save, const Model& model, Load load, const std::string& name, const std::string& from,
                           const std::string& to, const std::string& field, const std::string& problem);

  fs::path dir_;
};

// Values a decimal round trip gets wrong with too few digits.
Vector awkward_values(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Vector v(n);
  for (int i = 0; i < n; ++i) v[i] = normal(rng) * std::pow(10.0, (i % 13) - 6);
  v[0] = 1.0 / 3.0;
  if (n > 4) {
    v[1] = std::numeric_limits<double>::denorm_min();
    v[2] = std::numeric_limits<double>::max();
    v[3] = -0.0;
    v[4] = std::nextafter(1.0, 2.0);
  }
  return v;
}

LinearRanker sample_ranker() {
  LinearRanker r;
  r.weights = awkward_values(37, 1);
  r.score_mean = -0.1;
  r.score_std = 2.0 / 7.0;
  return r;
}

StrengthRegressor sample_mlp() {
  StrengthRegressor g;
  g.kind = StrengthRegressor::Kind::Mlp;
  g.input_mean = 0.3;
  g.input_std = 1.0 / 7.0;
  g.s_min = -1.25;
  g.s_max = 2.0 / 3.0;
  g.output_mean = awkward_values(6, 2);
  g.output_std = awkward_values(6, 3).cwiseAbs().array() + 0.5;
  g.W1 = awkward_values(4, 4);
  g.b1 = awkward_values(4, 5);
  g.W2 = Matrix::Random(6, 4) / 3.0;
  g.b2 = awkward_values(6, 6);
  return g;
}

void expect_equal(const StrengthRegressor& a, const StrengthRegressor& b) {
  EXPECT_EQ(a.kind, b.kind);
  EXPECT_EQ(a.input_mean, b.input_mean);
  EXPECT_EQ(a.input_std, b.input_std);
  EXPECT_EQ(a.s_min, b.s_min);
  EXPECT_EQ(a.s_max, b.s_max);
  EXPECT_EQ(a.output_mean, b.output_mean);
  EXPECT_EQ(a.output_std, b.output_std);
  EXPECT_EQ(a.W1, b.W1);
  EXPECT_EQ(a.b1, b.b1);
  EXPECT_EQ(a.W2, b.W2);
  EXPECT_EQ(a.b2, b.b2);
}

// Runs load and expects a ModelFormatError naming the file and containing `field`.
template <class Load>
void expect_refused(Load load, const std::string& file, const std::string& field, const std::string& problem = "") {
  try {
    load(file);
    ADD_FAILURE() << "accepted " << file << " (expected an error at " << field << ")";
  } catch (const ModelFormatError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.file(), file);
    EXPECT_NE(what.find(file), std::string::npos) << what;
    EXPECT_NE(what.find(field), std::string::npos) << what;
    EXPECT_NE(e.field().find(field), std::string::npos) << what;
    if (!problem.empty()) {
      EXPECT_NE(what.find(problem), std::string::npos) << what;
    }
  }
}

template <class Save, class Model, class Load>
void ModelIo::expect_edit_refused(Save save, const Model& model, Load load, const std::string& name,
                                  const std::string& from, const std::string& to, const std::string& field,
                                  const std::string& problem) {
  const std::string file = path(name);
  save(file, model);
  edit(file, from, to);
  expect_refused(load, file, field, problem);
}

TEST_F(ModelIo, RankerRoundTripIsExactInYamlAndJson) {
  const LinearRanker r = sample_ranker();
  for (const char* name : {"ranker.yml", "ranker.json"}) {
    save_ranker(path(name), r);
    const LinearRanker back = load_ranker(path(name));
    EXPECT_EQ(back.weights, r.weights) << name;
    EXPECT_EQ(back.score_mean, r.score_mean);
    EXPECT_EQ(back.score_std, r.score_std);
    // (-0.0 compares equal but comes back as +0.0: cv::FileStorage prints integral values as integers.)
  }
}

TEST_F(ModelIo, RegressorRoundTripIsExactForBothKinds) {
  StrengthRegressor linear = sample_mlp();
  linear.kind = StrengthRegressor::Kind::Linear;
  linear.W1.resize(0);
  linear.b1.resize(0);
  linear.W2 = Matrix::Random(6, 1);
  for (const StrengthRegressor& g : {sample_mlp(), linear})
    for (const char* name : {"g.yml", "g.json"}) {
      save_regressor(path(name), g);
      expect_equal(load_regressor(path(name)), g);
    }
}

TEST_F(ModelIo, PcaRoundTripIsExact) {
  Pca p;
  p.mean = awkward_values(5, 7);
  const Matrix random = Matrix::Random(5, 3);
  p.components = Eigen::HouseholderQR<Matrix>(random).householderQ() * Matrix::Identity(5, 3);
  p.explained_variance = (Vector(3) << 3.0, 2.0 / 3.0, 1e-20).finished();
  p.total_variance = 4.125;
  save_pca(path("p.yml"), p);
  const Pca back = load_pca(path("p.yml"));
  EXPECT_EQ(back.mean, p.mean);
  EXPECT_EQ(back.components, p.components);
  EXPECT_EQ(back.explained_variance, p.explained_variance);
  EXPECT_EQ(back.total_variance, p.total_variance);
}

TEST_F(ModelIo, CompositeFilesNameTheNestedField) {
  const std::string file = path("clusters.yml");
  save_model_file(file, "emotune.test", 3, [&](cv::FileStorage& fs) {
    fs << "clusters" << "[";
    for (int i = 0; i < 3; ++i) {
      fs << "{";
      write_ranker(fs, "ranker", sample_ranker());
      fs << "}";
    }
    fs << "]";
  });
  int count = 0;
  auto load = [&](const std::string& f) {
    return load_model_file(f, "emotune.test", 3, [&](const ModelReader& root, int version) {
      EXPECT_EQ(version, 3);
      const ModelReader clusters = root.child("clusters");
      count = clusters.size();
      for (int i = 0; i < clusters.size(); ++i) read_ranker(clusters.element(i).child("ranker"), 37);
    });
  };
  EXPECT_EQ(load(file), 3);
  EXPECT_EQ(count, 3);
  // Break the third cluster's weights.
  std::string text = read(file);
  const auto third = text.find("weights", text.find("weights", text.find("weights") + 1) + 1);
  text.replace(text.find('[', third) + 1, 0, "7, ");
  write(file, text);
  expect_refused(load, file, "clusters[2].ranker.weights", "expected 37 values, found 38");
}

TEST_F(ModelIo, TruncatedFilesAreRefused) {
  const std::string good = path("good.yml");
  save_ranker(good, sample_ranker());
  const std::string text = read(good);
  for (const double share : {0.1, 0.5, 0.9, 0.99}) {
    const std::string cut = path("cut.yml");
    write(cut, text.substr(0, static_cast<std::size_t>(share * text.size())));
    try {
      load_ranker(cut);
      ADD_FAILURE() << "accepted a file cut at " << share;
    } catch (const ModelFormatError& e) {
      EXPECT_NE(std::string(e.what()).find(cut), std::string::npos) << e.what();
    }
  }
  // Cut after a complete line near the end: valid YAML, but incomplete.
  const std::string cut = path("cut_line.yml");
  write(cut, text.substr(0, text.rfind("end_of_model")));
  expect_refused(load_ranker, cut, "end_of_model", "truncated");
  write(cut, "");
  expect_refused(load_ranker, cut, "", "empty");
}

// load_model_header reads the leading scalars alone: a file cut after them still lists,
// nothing past them is read, and the format and version are checked as by a full load.
TEST_F(ModelIo, HeaderReadsTheLeadingScalarsAlone) {
  const std::string file = path("named.yml");
  save_model_file(file, "emotune.test", 2, [](cv::FileStorage& fs) {
    fs << "name" << "walk" << "kind" << "energy";
    write_vector(fs, "values", Vector::Constant(3, 1.5));
    fs << "later" << "not read";
  });
  const auto names = [](const std::string& f, const std::string& format = "emotune.test") {
    std::string got;
    load_model_header(f, format, 2, [&](const ModelReader& header, int version) {
      EXPECT_EQ(version, 2);
      got = header.text("name") + "/" + header.text("kind");
      EXPECT_FALSE(header.has("values"));
      EXPECT_FALSE(header.has("later"));
    });
    return got;
  };
  EXPECT_EQ(names(file), "walk/energy");
  const std::string text = read(file);
  const std::string cut = path("cut.yml");
  write(cut, text.substr(0, text.find("values") + 12));  // cut inside the vector
  EXPECT_EQ(names(cut), "walk/energy");
  EXPECT_THROW(load_model_file(cut, "emotune.test", 2, [](const ModelReader&, int) {}), ModelFormatError);
  EXPECT_THROW(names(file, "emotune.other"), ModelFormatError);
  write(cut, "not: [a model");
  EXPECT_THROW(names(cut), ModelFormatError);
  write(cut, "");
  EXPECT_THROW(names(cut), ModelFormatError);
}

TEST_F(ModelIo, WrongFormatOrVersionIsRefused) {
  const std::string file = path("r.yml");
  save_ranker(file, sample_ranker());
  save_regressor(path("g.yml"), sample_mlp());
  expect_refused(load_ranker, path("g.yml"), "format", "emotune.ranker");
  edit(file, "version: 1", "version: 2");
  expect_refused(load_ranker, file, "version", "found 2");
  edit(file, "version: 2", "version: 0");
  expect_refused(load_ranker, file, "version", "found 0");
  edit(file, "version: 0", "version: one");
  expect_refused(load_ranker, file, "version", "integer");
}

TEST_F(ModelIo, WrongShapeIsRefused) {
  expect_edit_refused(save_regressor, sample_mlp(), load_regressor, "g.yml", "output_dimension: 6",
                      "output_dimension: 5", "regressor.output_mean", "expected 5 values, found 6");
  expect_edit_refused(save_regressor, sample_mlp(), load_regressor, "g.yml", "rows: 6", "rows: 3", "regressor.W2",
                      "expected shape 6x4, found 3x4");
  expect_edit_refused(save_regressor, sample_mlp(), load_regressor, "g.yml", "hidden_units: 4", "hidden_units: 3",
                      "regressor.W1", "expected 3 values, found 4");
  // A model for other features than the caller's.
  save_ranker(path("r.yml"), sample_ranker());
  expect_refused(
      [](const std::string& f) {
        load_model_file(f, "emotune.ranker", 1,
                        [](const ModelReader& root, int) { read_ranker(root.child("ranker"), 40); });
      },
      path("r.yml"), "ranker.dimension", "expected 40, found 37");
}

TEST_F(ModelIo, MissingFieldsAreRefused) {
  expect_edit_refused(save_ranker, sample_ranker(), load_ranker, "r.yml", "score_std", "score_spread",
                      "ranker.score_std", "missing");
  save_pca(path("p.yml"), [] {
    Pca p;
    p.mean = Vector::Zero(2);
    p.components = Matrix::Identity(2, 1);
    p.explained_variance = Vector::Ones(1);
    p.total_variance = 2.0;
    return p;
  }());
  edit(path("p.yml"), "total_variance", "total");
  expect_refused(load_pca, path("p.yml"), "pca.total_variance", "missing");
  expect_refused(load_ranker, path("no_such_file.yml"), "", "no such file");
  expect_refused(load_ranker, dir_.string(), "", "is a folder");
}

TEST_F(ModelIo, NonFiniteAndMistypedValuesAreRefused) {
  const std::string file = path("r.yml");
  save_ranker(file, sample_ranker());
  const std::string text = read(file);
  const auto weights = text.find('[', text.find("weights"));
  for (const char* bad : {".nan", ".inf", "-.Inf", "abc"}) {
    std::string broken = text;
    broken.replace(weights + 1, broken.find(',', weights) - weights - 1, bad);
    write(file, broken);
    expect_refused(load_ranker, file, "ranker.weights", "value 0");
  }
  expect_edit_refused(save_ranker, sample_ranker(), load_ranker, "r.yml", "score_mean: ", "score_mean: .nan #",
                      "ranker.score_mean", "not finite");
  expect_edit_refused(save_ranker, sample_ranker(), load_ranker, "r.yml", "score_std: ", "score_std: -",
                      "ranker.score_std", "positive");
}

TEST_F(ModelIo, IntegersBeyond32BitsAreRefusedNotWrapped) {
  // OpenCV reads 4294967333 as 37 and 3000000000 as -1294967296: the count would look valid.
  for (const char* bad : {"4294967333", "3000000000", "-2147483649", "0x100000025", "99999999999999999999999"}) {
    for (const char* name : {"r.yml", "r.json"}) {
      save_ranker(path(name), sample_ranker());
      const std::string text = read(path(name));
      std::string broken = text;
      const auto at = broken.find("37", broken.find("dimension"));
      ASSERT_NE(at, std::string::npos);
      broken.replace(at, 2, bad);
      write(path(name), broken);
      expect_refused(load_ranker, path(name), "line ", std::string("integer ") + bad + " does not fit in 32 bits");
      expect_refused(load_ranker, path(name), "line ", "dimension");  // the line shown names the field
    }
  }
  // The largest ints and integers inside strings and comments are fine.
  save_ranker(path("r.yml"), sample_ranker());
  edit(path("r.yml"), "end_of_model:",
       "extra: 2147483647\nminimum: -2147483648\nnote: \"3000000000\"  # 4000000000\nend_of_model:");
  EXPECT_NO_THROW(load_ranker(path("r.yml")));
}

TEST_F(ModelIo, DeepNestingIsRefusedBeforeOpenCvRecursesIntoIt) {
  // 100,000 levels overflow the stack of OpenCV's recursive parsers (a crash, not an error).
  const std::string deep_flow = std::string(100000, '[') + std::string(100000, ']');
  std::string deep_block;
  for (int level = 0; level < 600; ++level) deep_block += std::string(static_cast<std::size_t>(level), ' ') + "a:\n";
  const std::string deep_dashes = "\n  " + [] {
    std::string dashes;
    for (int level = 0; level < 100000; ++level) dashes += "- ";
    return dashes;
  }() + "1";
  save_ranker(path("r.yml"), sample_ranker());
  const std::string text = read(path("r.yml"));
  for (const std::string& deep : {deep_flow, deep_dashes}) {
    std::string broken = text;
    broken.replace(broken.find("end_of_model:"), 0, "extra: " + deep + "\n");
    write(path("r.yml"), broken);
    expect_refused(load_ranker, path("r.yml"), "line ", "nested deeper than 512 levels");
  }
  write(path("r.yml"), text + deep_block);
  expect_refused(load_ranker, path("r.yml"), "line ", "nested deeper than 512 levels");
  const std::string deep_xml = "<?xml version=\"1.0\"?>\n<opencv_storage>" + [] {
    std::string tags;
    for (int level = 0; level < 100000; ++level) tags += "<a>";
    return tags;
  }() + "</opencv_storage>\n";
  write(path("r.xml"), deep_xml);
  expect_refused(load_ranker, path("r.xml"), "line ", "nested deeper than 512 levels");
}

TEST_F(ModelIo, FilesLargerThanAModelMayBeAreRefusedBeforeReading) {
  save_ranker(path("r.yml"), sample_ranker());
  fs::resize_file(path("r.yml"), static_cast<std::uintmax_t>(kMaxModelFileBytes) + 1);  // sparse: nothing written
  expect_refused(load_ranker, path("r.yml"), "", "more than a model file may have");
}

TEST_F(ModelIo, ParsesTextInMemoryAsFromAFile) {
  for (const char* name : {"r.yml", "r.json"}) {
    save_ranker(path(name), sample_ranker());
    LinearRanker parsed;
    parse_model_text(read(path(name)), name, "emotune.ranker", 1,
                     [&](const ModelReader& root, int) { parsed = read_ranker(root.child("ranker")); });
    EXPECT_EQ(parsed.weights, sample_ranker().weights);
  }
  try {
    parse_model_text("", "memory.yml", "emotune.ranker", 1, [](const ModelReader&, int) {});
    ADD_FAILURE() << "empty text accepted";
  } catch (const ModelFormatError& e) {
    EXPECT_EQ(std::string(e.what()), "memory.yml: empty file");
  }
}

TEST_F(ModelIo, SavingIsAtomicAndRefusesNonFiniteModels) {
  const std::string file = path("r.yml");
  save_ranker(file, sample_ranker());
  const std::string before = read(file);
  LinearRanker bad = sample_ranker();
  bad.weights[5] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(save_ranker(file, bad), emotune::InvalidArgument);
  EXPECT_EQ(read(file), before) << "a failed save leaves the old file alone";
  EXPECT_THROW(save_ranker(path("missing_dir/r.yml"), sample_ranker()), std::runtime_error);
  int entries = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    (void)entry;
    ++entries;
  }
  EXPECT_EQ(entries, 1) << "no temporary files left behind";
}

}  // namespace
}  // namespace emotune
