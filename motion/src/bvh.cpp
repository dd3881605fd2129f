#include "emotune/motion/bvh.h"

#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "emotune/core/safe_file.h"
#include "emotune/motion/motion_error.h"
#include "text_numbers.h"

namespace emotune::motion {

namespace {

// Walks the hierarchy tokens one at a time, remembering each token's line.
class HierarchyParser {
 public:
  HierarchyParser(const std::vector<std::string_view>& lines, const std::string& name)
      : lines_(lines), name_(name) {}

  // Parses from the first line through the MOTION keyword; returns the line index after it.
  std::size_t parse(Skeleton* skeleton) {
    expect("HIERARCHY");
    expect("ROOT");
    parse_joint(skeleton, -1);
    const std::string_view next = token("MOTION");
    if (next == "ROOT") fail("a second ROOT: files with several skeletons are not supported");
    if (next != "MOTION") fail("expected MOTION after the hierarchy, found '" + std::string(next) + "'");
    if (token_index_ < tokens_.size()) fail("unexpected '" + std::string(tokens_[token_index_]) + "' after MOTION");
    return line_index_;
  }

  [[noreturn]] void fail(const std::string& problem) const {
    throw MotionFormatError(name_, static_cast<int>(current_line_), problem);
  }

 private:
  // The next token; `what` names what was expected for the truncated-file message.
  std::string_view token(const std::string& what) {
    while (token_index_ >= tokens_.size()) {
      if (line_index_ >= lines_.size()) {
        current_line_ = lines_.size();
        fail("file ends early (truncated?): expected " + what);
      }
      tokens_ = detail::split_tokens(lines_[line_index_]);
      token_index_ = 0;
      current_line_ = ++line_index_;
    }
    return tokens_[token_index_++];
  }
  void expect(const std::string& keyword) {
    const std::string_view t = token(keyword);
    if (t != keyword) fail("expected " + keyword + ", found '" + std::string(t) + "'");
  }
  double number(const std::string& what) {
    const std::string_view t = token(what);
    double v = 0.0;
    if (!detail::parse_finite(t, &v)) fail(what + ": '" + std::string(t) + "' is not a finite number");
    return v;
  }
  Eigen::Vector3d offset() {
    expect("OFFSET");
    Eigen::Vector3d o;
    for (int i = 0; i < 3; ++i) o[i] = number("OFFSET value");
    return o;
  }

  void parse_joint(Skeleton* skeleton, int parent) {
    const std::string name(token("joint name"));
    if (name == "{") fail("joint without a name");
    if (!names_.insert(name).second) fail("duplicate joint name '" + name + "'");
    Joint joint;
    joint.name = name;
    joint.parent = parent;
    expect("{");
    joint.offset = offset();
    expect("CHANNELS");
    const std::string_view count_token = token("channel count");
    double count = 0;
    if (!detail::parse_finite(count_token, &count) || count < 0 || count > 6 || count != std::floor(count))
      fail("joint '" + name + "': channel count '" + std::string(count_token) + "' is not 0..6");
    std::set<Channel> seen;
    for (int i = 0; i < static_cast<int>(count); ++i) {
      const std::string_view t = token("channel name");
      Channel c;
      if (!parse_channel(std::string(t), &c))
        fail("joint '" + name + "': unknown channel or rotation order '" + std::string(t) +
             "' (expected X/Y/Z position or rotation; channel count " + std::to_string(int(count)) + "?)");
      if (!seen.insert(c).second) fail("joint '" + name + "': channel " + std::string(t) + " repeated");
      joint.channels.push_back(c);
    }
    const int index = skeleton->joint_count();
    skeleton->joints.push_back(joint);
    for (;;) {
      const std::string_view t = token("JOINT, End Site or }");
      if (t == "}") return;
      if (t == "JOINT") {
        parse_joint(skeleton, index);
      } else if (t == "End") {
        expect("Site");
        expect("{");
        const Eigen::Vector3d o = offset();
        expect("}");
        skeleton->joints[index].end_sites.push_back(o);
      } else if (t == "OFFSET" || t == "CHANNELS") {
        fail("joint '" + name + "': " + std::string(t) + " given twice (wrong channel count?)");
      } else {
        fail("joint '" + name + "': expected JOINT, End Site or }, found '" + std::string(t) + "'");
      }
    }
  }

  const std::vector<std::string_view>& lines_;
  const std::string& name_;
  std::vector<std::string_view> tokens_;
  std::size_t token_index_ = 0, line_index_ = 0, current_line_ = 0;
  std::set<std::string> names_;
};

// "Frames: N" / "Frame Time: t" header line `index` (0-based); returns the value tokens.
std::vector<std::string_view> header_line(const std::vector<std::string_view>& lines, std::size_t index,
                                          const std::string& label, const std::string& name) {
  const int line_number = static_cast<int>(index) + 1;
  if (index >= lines.size()) throw MotionFormatError(name, line_number, "file ends early (truncated?): expected '" + label + "'");
  std::string_view line = lines[index];
  const std::size_t start = line.find_first_not_of(" \t");
  if (start == std::string_view::npos || line.substr(start).rfind(label, 0) != 0)
    throw MotionFormatError(name, line_number, "expected '" + label + "'");
  return detail::split_tokens(line.substr(start + label.size()));
}

}  // namespace

BvhFile parse_bvh(const std::string& text, const std::string& name) {
  const std::vector<std::string_view> lines = detail::split_lines(text);
  BvhFile bvh;
  HierarchyParser parser(lines, name);
  std::size_t index = parser.parse(&bvh.skeleton);

  const auto frames_tokens = header_line(lines, index, "Frames:", name);
  double frames = 0;
  if (frames_tokens.size() != 1 || !detail::parse_finite(frames_tokens[0], &frames) || frames < 0 ||
      frames != std::floor(frames))
    throw MotionFormatError(name, static_cast<int>(index) + 1, "Frames: needs one whole number");
  if (frames == 0) throw MotionFormatError(name, static_cast<int>(index) + 1, "zero frames");
  ++index;
  const auto time_tokens = header_line(lines, index, "Frame Time:", name);
  if (time_tokens.size() != 1 || !detail::parse_finite(time_tokens[0], &bvh.frame_time) || bvh.frame_time <= 0)
    throw MotionFormatError(name, static_cast<int>(index) + 1, "Frame Time: needs one positive number");
  ++index;

  const int channel_count = bvh.skeleton.channel_count();
  const int frame_count = static_cast<int>(frames);
  bvh.channels.resize(frame_count, channel_count);
  int frame = 0;
  for (; index < lines.size() && frame < frame_count; ++index) {
    const auto tokens = detail::split_tokens(lines[index]);
    const int line_number = static_cast<int>(index) + 1;
    if (tokens.empty()) continue;
    if (static_cast<int>(tokens.size()) != channel_count)
      throw MotionFormatError(name, line_number,
                              "frame " + std::to_string(frame + 1) + " has " + std::to_string(tokens.size()) +
                                  " values, the hierarchy declares " + std::to_string(channel_count) + " channels");
    for (int c = 0; c < channel_count; ++c) {
      double v = 0.0;
      if (!detail::parse_finite(tokens[c], &v))
        throw MotionFormatError(name, line_number,
                                "frame " + std::to_string(frame + 1) + ", value " + std::to_string(c + 1) + ": '" +
                                    std::string(tokens[c]) + "' is not a finite number");
      bvh.channels(frame, c) = v;
    }
    ++frame;
  }
  if (frame < frame_count)
    throw MotionFormatError(name, static_cast<int>(lines.size()),
                            "file ends early (truncated?): " + std::to_string(frame) + " of " +
                                std::to_string(frame_count) + " frames");
  for (; index < lines.size(); ++index)
    if (!detail::split_tokens(lines[index]).empty())
      throw MotionFormatError(name, static_cast<int>(index) + 1,
                              "more frame lines than Frames: " + std::to_string(frame_count));
  return bvh;
}

BvhFile read_bvh(const std::string& path) {
  const std::string problem = input_file_problem(path);  // a folder, pipe or device is never opened
  if (!problem.empty()) throw MotionFormatError(path, 0, problem);
  std::string text;
  try {
    text = detail::read_text_file(path);
  } catch (const std::runtime_error& e) {
    throw MotionFormatError(path, 0, "cannot read the file");
  }
  return parse_bvh(text, path);
}

namespace {

void append_number(std::string* out, double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.10g", v == 0.0 ? 0.0 : v);  // no "-0"
  out->append(buffer);
}

void append_joint(std::string* out, const Skeleton& s, int index, int depth) {
  const Joint& j = s.joints[index];
  const std::string indent(depth, '\t');
  out->append(indent).append(j.parent < 0 ? "ROOT " : "JOINT ").append(j.name).append("\n");
  out->append(indent).append("{\n");
  out->append(indent).append("\tOFFSET");
  for (int i = 0; i < 3; ++i) out->append(" "), append_number(out, j.offset[i]);
  out->append("\n").append(indent).append("\tCHANNELS ").append(std::to_string(j.channels.size()));
  for (Channel c : j.channels) out->append(" ").append(channel_name(c));
  out->append("\n");
  for (int child = index + 1; child < s.joint_count(); ++child)
    if (s.joints[child].parent == index) append_joint(out, s, child, depth + 1);
  for (const auto& e : j.end_sites) {
    out->append(indent).append("\tEnd Site\n").append(indent).append("\t{\n");
    out->append(indent).append("\t\tOFFSET");
    for (int i = 0; i < 3; ++i) out->append(" "), append_number(out, e[i]);
    out->append("\n").append(indent).append("\t}\n");
  }
  out->append(indent).append("}\n");
}

}  // namespace

std::string format_bvh(const BvhFile& bvh) {
  std::string out = "HIERARCHY\n";
  append_joint(&out, bvh.skeleton, 0, 0);
  out.append("MOTION\nFrames: ").append(std::to_string(bvh.channels.rows())).append("\nFrame Time: ");
  append_number(&out, bvh.frame_time);
  out.append("\n");
  for (Eigen::Index f = 0; f < bvh.channels.rows(); ++f) {
    for (Eigen::Index c = 0; c < bvh.channels.cols(); ++c) {
      if (c) out.push_back(' ');
      append_number(&out, bvh.channels(f, c));
    }
    out.push_back('\n');
  }
  return out;
}

void write_bvh(const std::string& path, const BvhFile& bvh) {
  detail::write_text_file_atomically(path, format_bvh(bvh));
}

}  // namespace emotune::motion
