#include "emotune/motion/motion_dataset.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <mutex>
#include <random>
#include <sstream>

#include "emotune/motion/bvh.h"
#include "emotune/motion/normalization.h"
#include "emotune/motion/ptd.h"

namespace emotune::motion {

namespace fs = std::filesystem;

namespace {
std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::stringstream in(s);
  for (std::string part; std::getline(in, part, sep);) parts.push_back(part);
  return parts;
}
}  // namespace

std::optional<TakeName> parse_take_name(const std::string& path) {
  const fs::path p(path);
  const auto parts = split(p.stem().string(), '_');
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".bvh" && parts.size() == 4 && parts[0].rfind("dataset-", 0) == 0 && !parts[1].empty() &&
      !parts[2].empty())
    return TakeName{parts[1], parts[2]};
  if (ext == ".ptd" && parts.size() == 5 && parts[4] == "fin") {
    static const std::map<std::string, std::string> styles = {
        {"an", "angry"}, {"ha", "happy"}, {"nu", "normal"}, {"sa", "sad"}};
    const auto it = styles.find(parts[2]);
    if (it != styles.end() && !parts[1].empty()) return TakeName{parts[1], it->second};
  }
  return std::nullopt;
}

Vector rotation_channel_statistics(const Skeleton& skeleton, const Matrix& channels) {
  std::vector<int> columns;
  int column = 0;
  for (const auto& joint : skeleton.joints)
    for (Channel c : joint.channels) {
      if (is_rotation(c)) columns.push_back(column);
      ++column;
    }
  Vector stats(2 * columns.size());
  for (std::size_t i = 0; i < columns.size(); ++i) {
    const auto col = channels.col(columns[i]);
    const double mean = col.mean();
    stats[2 * i] = mean;
    stats[2 * i + 1] = std::sqrt((col.array() - mean).square().mean());
  }
  return stats;
}

Take make_take(const std::string& path, const TakeName& name, const Motion& raw, const Vector& rotation_statistics) {
  if (raw.frame_count() < 2) throw std::runtime_error(path + ": needs at least 2 frames to train on");
  if (!raw.positions.allFinite() || !joint_speeds(raw).allFinite())
    throw std::runtime_error(path + ": joint positions or speeds are not finite (values too large)");
  Take take;
  take.path = path;
  take.action = name.action;
  take.style = name.style;
  take.source_metres_per_unit = raw.metres_per_unit;
  take.motion = normalized(raw);
  take.rotation_statistics = rotation_statistics;
  return take;
}

std::vector<Take> load_takes(const std::vector<std::string>& directories, int jobs,
                             std::vector<LoadFailure>* failures, const emotune::ProgressCallback& progress,
                             const TakeLoadOptions& options) {
  std::vector<std::string> paths;
  for (const auto& dir : directories) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) {
      if (failures) failures->push_back({dir, "not a directory"});
      continue;
    }
    std::vector<std::string> here;
    for (const auto& entry : fs::directory_iterator(dir)) {
      std::string ext = entry.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
      // Not only regular files: a dangling link or a pipe named like a take fails with its reason.
      if (!entry.is_directory() && (ext == ".bvh" || ext == ".ptd")) here.push_back(entry.path().string());
    }
    std::sort(here.begin(), here.end());
    paths.insert(paths.end(), here.begin(), here.end());
  }
  std::vector<std::optional<Take>> loaded(paths.size());
  std::vector<std::string> errors(paths.size());
  emotune::parallel_for(
      paths.size(), jobs,
      [&](std::size_t i) {
        std::optional<TakeName> name;
        if (options.labels) {
          const auto it = options.labels->find(fs::path(paths[i]).filename().string());
          if (it != options.labels->end()) name = it->second;
        }
        if (!name) name = parse_take_name(paths[i]);
        if (!name) {
          errors[i] = std::string(options.labels ? "not in the labels file, and the " : "") +
                      "file name follows neither dataset-N_<action>_<style>_NNN.bvh nor "
                      "<actor>_<action>_<an|ha|nu|sa>_<rep>_fin.ptd";
          return;
        }
        try {
          MotionReadReport reading;
          if (fs::path(paths[i]).extension() == ".ptd") {
            loaded[i] = make_take(paths[i], *name, load_motion(paths[i], options.read, &reading), Vector());
          } else {
            const BvhFile bvh = read_bvh(paths[i]);
            int first = 0;
            const Motion raw = motion_from_bvh(bvh, options.read, &reading, &first);
            loaded[i] = make_take(paths[i], *name, raw,
                                  rotation_channel_statistics(bvh.skeleton, bvh.channels.bottomRows(bvh.channels.rows() - first)));
          }
          loaded[i]->reading = std::move(reading);
        } catch (const std::exception& e) {
          errors[i] = e.what();
        }
      },
      progress);
  std::vector<Take> takes;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    if (!loaded[i]) {
      if (failures) failures->push_back({paths[i], errors[i]});
      continue;
    }
    if (!takes.empty() && !same_hierarchy(takes.front().motion.skeleton, loaded[i]->motion.skeleton)) {
      const Skeleton& a = takes.front().motion.skeleton;
      const Skeleton& b = loaded[i]->motion.skeleton;
      std::string where = std::to_string(b.joint_count()) + " joints, " + takes.front().path + " has " +
                          std::to_string(a.joint_count());
      for (int j = 0; j < std::min(a.joint_count(), b.joint_count()); ++j)
        if (a.joints[j].name != b.joints[j].name || a.joints[j].parent != b.joints[j].parent ||
            a.joints[j].channels != b.joints[j].channels) {
          where = "joint " + std::to_string(j + 1) + " is '" + b.joints[j].name + "', in " + takes.front().path +
                  " it is '" + a.joints[j].name + "' (name, parent or channels differ)";
          break;
        }
      if (failures)
        failures->push_back({paths[i], "skeleton differs from the training set's: " + where +
                                           "; one training set needs one skeleton"});
      continue;
    }
    takes.push_back(std::move(*loaded[i]));
  }
  return takes;
}

TakeSplit split_half(const std::vector<Take>& takes, const EmotionScale& scale, std::uint64_t seed) {
  std::map<std::pair<std::string, std::string>, std::vector<int>> groups;
  for (int i = 0; i < static_cast<int>(takes.size()); ++i)
    if (scale.level(takes[i].style) >= 0) groups[{takes[i].action, takes[i].style}].push_back(i);
  TakeSplit split;
  std::mt19937_64 random(seed);
  for (auto& [key, members] : groups) {
    std::shuffle(members.begin(), members.end(), random);
    const std::size_t train_count = members.size() < 2 ? members.size() : (members.size() + 1) / 2;
    split.train.insert(split.train.end(), members.begin(), members.begin() + train_count);
    split.test.insert(split.test.end(), members.begin() + train_count, members.end());
  }
  std::sort(split.train.begin(), split.train.end());
  std::sort(split.test.begin(), split.test.end());
  return split;
}

}  // namespace emotune::motion
