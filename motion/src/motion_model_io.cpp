#include "emotune/motion/motion_model_io.h"

#include <cstdint>
#include <sstream>

#include "emotune/core/model_io.h"
#include "emotune/motion/emotion_scale.h"

namespace emotune::motion {

namespace {

constexpr const char* kModelFormat = "emotune-motion-model";
constexpr int kModelVersion = 8;

std::string channel_list(const Joint& joint) {
  std::string s;
  for (Channel c : joint.channels) s += (s.empty() ? "" : " ") + std::string(channel_name(c));
  return s;
}

bool parse_tempo_target(const std::string& name, TempoTarget* out) {
  for (TempoTarget t : kTempoTargets)
    if (name == tempo_target_name(t)) return *out = t, true;
  return false;
}

bool parse_ranker_input(const std::string& name, RankerInput* out) {
  for (RankerInput i : {RankerInput::MotionVector, RankerInput::Statistics})
    if (name == ranker_input_name(i)) return *out = i, true;
  return false;
}
}  // namespace

namespace {
// A matrix in metres as whole millimetres (what the detail and the exemplars keep): a
// quarter of the text of 17-digit doubles.
void write_millimetres(cv::FileStorage& fs, const char* key, const Matrix& metres) {
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> mm = (metres * 1000.0).array().round();
  fs << key << "{" << "rows" << static_cast<int>(mm.rows()) << "cols" << static_cast<int>(mm.cols()) << "data" << "[:";
  for (Eigen::Index i = 0; i < mm.size(); ++i) fs << static_cast<int>(mm.data()[i]);
  fs << "]" << "}";
}

// The detail with its residuals in whole millimetres (what detail_donor keeps): a quarter
// of the text of 17-digit doubles.
void write_detail(cv::FileStorage& fs, const MotionDetail& detail) {
  fs << "detail_gain" << detail.gain << "detail_donors" << "[";
  for (const DetailDonor& d : detail.donors) {
    fs << "{" << "strength" << d.strength << "gain" << d.gain;
    emotune::write_vector(fs, "key_times", d.key_times);
    write_millimetres(fs, "residual_mm", d.residual);
    fs << "}";
  }
  fs << "]";
}

// Exemplar takes in whole micrometres, as motion_exemplars keeps them (whole millimetres
// jitter a standing foot at several cm/s, more than it moves), each frame as its change
// from the frame before (the first from 0): small numbers, and exact. Each registration as
// its two frame lists.
void write_exemplars(cv::FileStorage& fs, const MotionExemplars& exemplars) {
  fs << "exemplars" << "[";
  for (const Exemplar& e : exemplars.takes) {
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> um =
        (e.positions * 1e6).array().round();
    fs << "{" << "strength" << e.strength << "frames" << static_cast<int>(um.rows()) << "columns"
       << static_cast<int>(um.cols()) << "positions_um_steps" << "[:";
    for (Eigen::Index f = 0; f < um.rows(); ++f)
      for (Eigen::Index c = 0; c < um.cols(); ++c) fs << static_cast<int>(um(f, c) - (f > 0 ? um(f - 1, c) : 0.0));
    fs << "]" << "}";
  }
  fs << "]" << "exemplar_registration" << "[";
  for (const auto& path : exemplars.registration) {
    fs << "{" << "first" << "[:";
    for (const auto& step : path) fs << step.first;
    fs << "]" << "second" << "[:";
    for (const auto& step : path) fs << step.second;
    fs << "]" << "}";
  }
  fs << "]";
}

MotionExemplars read_exemplars(const emotune::ModelReader& r) {
  MotionExemplars exemplars;
  const emotune::ModelReader takes = r.child("exemplars");
  for (int k = 0; k < takes.size(); ++k) {
    const emotune::ModelReader e = takes.element(k);
    Exemplar exemplar;
    exemplar.strength = e.real("strength");
    const int frames = e.integer("frames"), columns = e.integer("columns");
    if (frames < 1 || columns < 3 || columns % 3 != 0 || std::int64_t{frames} * columns > (1 << 30))
      e.fail("frames", "needs frames and 3 columns per joint");
    const Vector steps = e.vector("positions_um_steps", frames * columns);
    exemplar.positions.resize(frames, columns);
    for (int f = 0; f < frames; ++f)
      for (int c = 0; c < columns; ++c)
        exemplar.positions(f, c) = steps[static_cast<Eigen::Index>(f) * columns + c] + (f > 0 ? exemplar.positions(f - 1, c) : 0.0);
    exemplar.positions /= 1e6;
    if (!exemplars.takes.empty() && exemplar.strength < exemplars.takes.back().strength)
      e.fail("strength", "exemplars must come in increasing strength");
    exemplars.takes.push_back(std::move(exemplar));
  }
  const emotune::ModelReader paths = r.child("exemplar_registration");
  if (paths.size() + 1 != static_cast<int>(exemplars.takes.size()) && !exemplars.takes.empty())
    r.fail("exemplar_registration", "needs one registration per two neighbouring exemplars");
  for (int k = 0; k < paths.size() && k + 1 < static_cast<int>(exemplars.takes.size()); ++k) {
    const emotune::ModelReader e = paths.element(k);
    const Vector first = e.vector("first"), second = e.vector("second");
    const Eigen::Index last_a = exemplars.takes[k].positions.rows() - 1,
                       last_b = exemplars.takes[k + 1].positions.rows() - 1;
    if (first.size() != second.size() || first.size() == 0) e.fail("first", "needs as many frames as second");
    std::vector<std::pair<int, int>> path;
    for (Eigen::Index p = 0; p < first.size(); ++p) {
      const bool steps = p == 0 ? first[0] == 0 && second[0] == 0
                                : first[p] - first[p - 1] >= 0 && first[p] - first[p - 1] <= 1 &&
                                      second[p] - second[p - 1] >= 0 && second[p] - second[p - 1] <= 1 &&
                                      first[p] + second[p] > first[p - 1] + second[p - 1];
      if (!steps) e.fail("first", "not a warping path from (0, 0) in steps of one frame");
      path.emplace_back(static_cast<int>(first[p]), static_cast<int>(second[p]));
    }
    if (first[first.size() - 1] != last_a || second[second.size() - 1] != last_b)
      e.fail("first", "must end at both exemplars' last frames");
    exemplars.registration.push_back(std::move(path));
  }
  return exemplars;
}

MotionDetail read_detail(const emotune::ModelReader& r, bool donor_gains) {
  MotionDetail detail;
  detail.gain = r.real("detail_gain");
  if (detail.gain < 0) r.fail("detail_gain", "must not be negative");
  const emotune::ModelReader donors = r.child("detail_donors");
  for (int d = 0; d < donors.size(); ++d) {
    const emotune::ModelReader e = donors.element(d);
    DetailDonor donor;
    donor.strength = e.real("strength");
    if (donor_gains) {
      donor.gain = e.real("gain");
      if (!(donor.gain >= 0)) e.fail("gain", "must not be negative");
    }
    donor.key_times = e.vector("key_times");
    for (Eigen::Index k = 1; k < donor.key_times.size(); ++k)
      if (!(donor.key_times[k] > donor.key_times[k - 1])) e.fail("key_times", "must increase");
    if (donor.key_times.size() > 0 && donor.key_times[0] != 0.0) e.fail("key_times", "must start at 0");
    donor.residual = e.matrix("residual_mm") / 1000.0;
    if (donor.residual.rows() == 0) e.fail("residual_mm", "no frames");
    if (!detail.donors.empty() && donor.strength < detail.donors.back().strength)
      e.fail("strength", "donors must come in increasing strength");
    detail.donors.push_back(std::move(donor));
  }
  return detail;
}
}  // namespace

void save_motion_model(const std::string& path, const MotionModel& m) {
  emotune::save_model_file(path, kModelFormat, kModelVersion, [&](cv::FileStorage& fs) {
    fs << "action" << m.action << "emotion" << m.emotion << "ranker_scope" << m.ranker_scope
       << "keyframes" << m.keyframes << "root_joint" << m.root_joint << "use_pca" << (m.use_pca ? 1 : 0)
       << "ranker_input" << ranker_input_name(m.ranker_input);
    if (m.use_pca) emotune::write_pca(fs, "pca", m.pca);
    emotune::write_ranker(fs, "ranker", m.ranker);
    fs << "neutral_score" << m.neutral_score << "strongest_score" << m.strongest_score
       << "min_training_strength" << m.min_training_strength << "max_training_strength" << m.max_training_strength;
    emotune::write_regressor(fs, "regressor", m.regressor);
    fs << "tempo_target" << tempo_target_name(m.tempo.target);
    emotune::write_regressor(fs, "tempo", m.tempo.line);
    fs << "tempo_held" << (m.tempo.held() ? 1 : 0)
       << "keyframes_registered" << (m.keyframe_source == KeyframeSource::Registered ? 1 : 0);
    fs << "registered_poses" << (m.registered_poses ? 1 : 0);
    if (m.registered_poses) {
      if (m.use_pca) emotune::write_pca(fs, "pose_pca", m.registered_poses->pca);
      emotune::write_regressor(fs, "pose_regressor", m.registered_poses->regressor);
    }
    fs << "frame_rate" << m.frame_rate << "metres_per_unit" << m.metres_per_unit << "max_joint_speed"
       << m.max_joint_speed;
    fs << "feet_above_floor" << (m.floor ? 1 : 0) << "floor_height" << (m.floor ? m.floor->height : 0.0);
    fs << "neutral_hand_speed" << m.neutral_hand_speed << "strongest_hand_speed" << m.strongest_hand_speed;
    write_detail(fs, m.detail);
    write_exemplars(fs, m.exemplars);
    emotune::write_vector(fs, "bone_lengths", m.bone_lengths);
    Vector rigid(m.rigid.size());
    for (std::size_t j = 0; j < m.rigid.size(); ++j) rigid[j] = m.rigid[j] ? 1.0 : 0.0;
    emotune::write_vector(fs, "rigid", rigid);
    fs << "joints" << "[";
    for (const auto& joint : m.skeleton.joints) {
      fs << "{" << "name" << joint.name << "parent" << joint.parent;
      emotune::write_vector(fs, "offset", joint.offset);
      fs << "channels" << channel_list(joint);
      Vector ends(3 * joint.end_sites.size());
      for (std::size_t e = 0; e < joint.end_sites.size(); ++e) ends.segment<3>(3 * e) = joint.end_sites[e];
      emotune::write_vector(fs, "end_sites", ends);
      fs << "}";
    }
    fs << "]";
  });
}

namespace {

// The upgrade step: which sections a file of `version` holds. What an older file lacks
// keeps MotionModel's defaults, which are the older behaviour: version 1 had no tempo
// (Eq. 2's timing as is), version 2 no tempo_held / keyframes_registered (the tempo
// extrapolates, keyframes per take), version 3 no registered poses, version 4 no floor,
// version 5 no detail, version 6 no per-donor gains (each 1) nor class hand speeds (0),
// version 7 no exemplars (synthesis through the keyframes).
struct FileSections {
  bool tempo, tempo_held_and_keyframe_source, registered_poses, floor, detail, donor_gains, class_hand_speeds,
      exemplars;
};
FileSections sections_of(int version) {
  return {version >= 2, version >= 3, version >= 4, version >= 5, version >= 6, version >= 7, version >= 7,
          version >= 8};
}

MotionModelNames read_names(const emotune::ModelReader& r) {
  MotionModelNames names{r.text("action"), r.text("emotion"), r.text("ranker_scope")};
  if (!find_emotion_scale(names.emotion)) r.fail("emotion", "unknown emotion '" + names.emotion + "'");
  return names;
}

MotionModel read_motion_model(const emotune::ModelReader& r, int version) {
  MotionModel m;
  MotionModelNames names = read_names(r);
  m.action = std::move(names.action);
  m.emotion = std::move(names.emotion);
  m.ranker_scope = std::move(names.ranker_scope);
  m.keyframes = r.integer("keyframes");
  if (m.keyframes < 2) r.fail("keyframes", "must be at least 2");
  m.root_joint = r.integer("root_joint");
  m.use_pca = r.integer("use_pca") != 0;
  const std::string input = r.text("ranker_input");
  if (!parse_ranker_input(input, &m.ranker_input)) r.fail("ranker_input", "unknown ranker input '" + input + "'");
  if (m.use_pca) m.pca = emotune::read_pca(r.child("pca"));
  m.ranker = emotune::read_ranker(r.child("ranker"));
  m.neutral_score = r.real("neutral_score");
  m.strongest_score = r.real("strongest_score");
  if (!(m.strongest_score > m.neutral_score)) r.fail("strongest_score", "must exceed neutral_score");
  m.min_training_strength = r.real("min_training_strength");
  m.max_training_strength = r.real("max_training_strength");
  if (m.max_training_strength < m.min_training_strength) r.fail("max_training_strength", "below min_training_strength");
  m.regressor = emotune::read_regressor(r.child("regressor"));
  const FileSections has = sections_of(version);
  if (has.tempo) {
    const std::string target = r.text("tempo_target");
    if (!parse_tempo_target(target, &m.tempo.target)) r.fail("tempo_target", "unknown tempo target '" + target + "'");
    m.tempo.line = emotune::read_regressor(r.child("tempo"));
    if (m.tempo.line.output_dimension() != 1) r.fail("tempo", "must map a strength to one value");
  }
  if (has.tempo_held_and_keyframe_source) {
    if (r.integer("tempo_held") != 0) m.tempo.beyond_training = Tempo::Beyond::MotionHeld;
    if (r.integer("keyframes_registered") != 0) m.keyframe_source = KeyframeSource::Registered;
  }
  if (has.registered_poses && r.integer("registered_poses") != 0) {
    RegisteredPoses poses;
    if (m.use_pca) poses.pca = emotune::read_pca(r.child("pose_pca"));
    poses.regressor = emotune::read_regressor(r.child("pose_regressor"));
    m.registered_poses = std::move(poses);
  }
  m.frame_rate = r.real("frame_rate");
  if (!(m.frame_rate > 0)) r.fail("frame_rate", "must be positive");
  m.metres_per_unit = r.real("metres_per_unit");
  if (!(m.metres_per_unit > 0)) r.fail("metres_per_unit", "must be positive");
  m.max_joint_speed = r.real("max_joint_speed");
  if (has.floor && r.integer("feet_above_floor") != 0) m.floor = Floor{r.real("floor_height")};
  if (has.class_hand_speeds) {
    m.neutral_hand_speed = r.real("neutral_hand_speed");
    m.strongest_hand_speed = r.real("strongest_hand_speed");
  }
  if (has.detail) m.detail = read_detail(r, has.donor_gains);
  if (has.exemplars) m.exemplars = read_exemplars(r);
  const emotune::ModelReader joints = r.child("joints");
  for (int j = 0; j < joints.size(); ++j) {
    const emotune::ModelReader e = joints.element(j);
    Joint joint;
    joint.name = e.text("name");
    joint.parent = e.integer("parent");
    if (joint.parent >= j || (j > 0 && joint.parent < 0) || (j == 0 && joint.parent != -1))
      e.fail("parent", "must name an earlier joint (the root: -1)");
    joint.offset = e.vector("offset", 3);
    std::istringstream names(e.text("channels"));
    for (std::string name; names >> name;) {
      Channel c;
      if (!parse_channel(name, &c)) e.fail("channels", "unknown channel '" + name + "'");
      joint.channels.push_back(c);
    }
    const Vector ends = e.vector("end_sites");
    if (ends.size() % 3 != 0) e.fail("end_sites", "needs 3 values per end site");
    for (Eigen::Index k = 0; k + 2 < ends.size(); k += 3) joint.end_sites.push_back(ends.segment<3>(k));
    m.skeleton.joints.push_back(std::move(joint));
  }
  const int J = m.skeleton.joint_count();
  if (J == 0) r.fail("joints", "no joints");
  m.bone_lengths = r.vector("bone_lengths", J);
  if (m.root_joint < 0 || m.root_joint >= J) r.fail("root_joint", "not a joint index");
  const Vector rigid = r.vector("rigid", J);
  for (int j = 0; j < J; ++j) m.rigid.push_back(rigid[j] != 0.0);
  // Sizes as 64-bit: a keyframe count from the file times a width must not wrap.
  const std::int64_t width = m.use_pca ? m.pca.output_dimension() : std::int64_t{6} * J;
  const std::int64_t motion_vector_size = m.keyframes * width;
  const std::int64_t vector_size = m.ranker_input == RankerInput::Statistics ? 0 : motion_vector_size;
  const std::int64_t statistics_size = m.ranker_input == RankerInput::Statistics ? std::int64_t{7} * J : 0;
  if (m.ranker.dimension() != vector_size + statistics_size)
    r.fail("ranker", "dimension " + std::to_string(m.ranker.dimension()) + " does not match the " +
                         ranker_input_name(m.ranker_input) + " of " + std::to_string(J) + " joints (" +
                         std::to_string(vector_size + statistics_size) + ")");
  if (m.regressor.output_dimension() != motion_vector_size)
    r.fail("regressor", "output dimension does not match the motion vector");
  if (m.use_pca && m.pca.input_dimension() != 6 * J)
    r.fail("pca", "input dimension does not match 6 x " + std::to_string(J) + " joints");
  if (m.registered_poses && m.use_pca && m.registered_poses->pca.input_dimension() != 6 * J)
    r.fail("pose_pca", "input dimension does not match 6 x " + std::to_string(J) + " joints");
  for (int d = 0; d < static_cast<int>(m.detail.donors.size()); ++d) {
    const DetailDonor& donor = m.detail.donors[d];
    const std::string field = "detail_donors[" + std::to_string(d) + "]";
    if (donor.key_times.size() != m.keyframes) r.fail(field, "needs one key time per keyframe");
    if (donor.residual.cols() != 3 * J) r.fail(field, "residual needs 3 x " + std::to_string(J) + " columns");
    if (donor.key_times[m.keyframes - 1] * m.frame_rate > donor.residual.rows() - 1 + 1e-6)
      r.fail(field, "key times run past the residual's frames");
  }
  for (std::size_t k = 0; k < m.exemplars.takes.size(); ++k)
    if (m.exemplars.takes[k].positions.cols() != 3 * J)
      r.fail("exemplars[" + std::to_string(k) + "]", "positions need 3 x " + std::to_string(J) + " columns");
  if (m.registered_poses &&
      m.registered_poses->regressor.output_dimension() !=
          m.keyframes * (m.use_pca ? m.registered_poses->pca.output_dimension() : std::int64_t{6} * J))
    r.fail("pose_regressor", "output dimension does not match the registered motion vector");
  return m;
}

}  // namespace

MotionModelNames read_motion_model_names(const std::string& path) {
  MotionModelNames names;
  emotune::load_model_header(path, kModelFormat, kModelVersion,
                             [&](const emotune::ModelReader& r, int) { names = read_names(r); });
  return names;
}

MotionModel load_motion_model(const std::string& path) {
  MotionModel m;
  emotune::load_model_file(path, kModelFormat, kModelVersion,
                           [&](const emotune::ModelReader& r, int version) { m = read_motion_model(r, version); });
  return m;
}

MotionModel parse_motion_model(const std::string& text, const std::string& name) {
  MotionModel m;
  emotune::parse_model_text(text, name, kModelFormat, kModelVersion,
                            [&](const emotune::ModelReader& r, int version) { m = read_motion_model(r, version); });
  return m;
}

}  // namespace emotune::motion
