#include "emotune/motion/bvh.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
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
    parse_joints(skeleton);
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

  // A joint's header after its keyword: name, "{", OFFSET, CHANNELS. Appends the joint.
  void parse_joint_header(Skeleton* skeleton, int parent) {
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
    skeleton->joints.push_back(std::move(joint));
  }

  // The ROOT joint and everything nested in it. Iterative (a stack of open joints), so a
  // hierarchy of any depth costs heap, not call stack.
  void parse_joints(Skeleton* skeleton) {
    std::vector<int> open;  // joints whose "}" is still to come, innermost last
    parse_joint_header(skeleton, -1);
    open.push_back(0);
    while (!open.empty()) {
      const int index = open.back();
      const std::string_view t = token("JOINT, End Site or }");
      if (t == "}") {
        open.pop_back();
      } else if (t == "JOINT") {
        parse_joint_header(skeleton, index);
        open.push_back(skeleton->joint_count() - 1);
      } else if (t == "End") {
        expect("Site");
        expect("{");
        const Eigen::Vector3d o = offset();
        expect("}");
        skeleton->joints[index].end_sites.push_back(o);
      } else if (t == "OFFSET" || t == "CHANNELS") {
        fail("joint '" + skeleton->joints[index].name + "': " + std::string(t) + " given twice (wrong channel count?)");
      } else {
        fail("joint '" + skeleton->joints[index].name + "': expected JOINT, End Site or }, found '" + std::string(t) + "'");
      }
    }
  }

  const std::vector<std::string_view>& lines_;
  const std::string& name_;
  std::vector<std::string_view> tokens_;
  std::size_t token_index_ = 0, line_index_ = 0, current_line_ = 0;
  std::set<std::string> names_;
};

// The "Frames: N" / "Frame Time: t" header line at or after `*index` (0-based), blank
// lines before it skipped with a warning (real files have them); returns the value tokens
// and leaves `*index` on the header line.
std::vector<std::string_view> header_line(const std::vector<std::string_view>& lines, std::size_t* index,
                                          const std::string& label, const std::string& after, const std::string& name,
                                          std::vector<std::string>* warnings) {
  const std::size_t first = *index;
  while (*index < lines.size() && detail::split_tokens(lines[*index]).empty()) ++*index;
  const int line_number = static_cast<int>(*index) + 1;
  if (*index >= lines.size()) throw MotionFormatError(name, line_number, "file ends early (truncated?): expected '" + label + "'");
  if (*index > first)
    warnings->push_back("line " + std::to_string(first + 1) + ": blank line after " + after + " (accepted)");
  std::string_view line = lines[*index];
  const std::size_t start = line.find_first_not_of(" \t");
  if (line.substr(start).rfind(label, 0) != 0) throw MotionFormatError(name, line_number, "expected '" + label + "'");
  return detail::split_tokens(line.substr(start + label.size()));
}

}  // namespace

BvhFile parse_bvh(const std::string& text, const std::string& name) {
  const std::vector<std::string_view> lines = detail::split_lines(text);
  BvhFile bvh;
  HierarchyParser parser(lines, name);
  std::size_t index = parser.parse(&bvh.skeleton);

  const auto frames_tokens = header_line(lines, &index, "Frames:", "MOTION", name, &bvh.warnings);
  const int frames_line = static_cast<int>(index) + 1;
  double frames = 0;
  if (frames_tokens.size() != 1 || !detail::parse_finite(frames_tokens[0], &frames) || frames < 0 ||
      frames != std::floor(frames))
    throw MotionFormatError(name, frames_line, "Frames: needs one whole number");
  if (frames == 0) throw MotionFormatError(name, frames_line, "zero frames");
  ++index;
  const auto time_tokens = header_line(lines, &index, "Frame Time:", "Frames:", name, &bvh.warnings);
  if (time_tokens.size() != 1 || !detail::parse_finite(time_tokens[0], &bvh.frame_time) || bvh.frame_time <= 0)
    throw MotionFormatError(name, static_cast<int>(index) + 1, "Frame Time: needs one positive number");
  ++index;

  const int channel_count = bvh.skeleton.channel_count();
  if (channel_count == 0) throw MotionFormatError(name, frames_line, "the hierarchy declares no channels");
  // Every value takes at least one character and one separator: storage for more frames
  // than the rest of the file can hold is never allocated (a wrong or hostile count ends
  // as a truncated file below).
  const std::size_t rest = index < lines.size() ? static_cast<std::size_t>(text.data() + text.size() - lines[index].data()) : 0;
  const double fit = std::floor((static_cast<double>(rest) + 1.0) / (2.0 * channel_count));
  if (frames > std::numeric_limits<int>::max())
    throw MotionFormatError(name, frames_line, "Frames: " + std::string(frames_tokens[0]) + " is more than " +
                                                   std::to_string(std::numeric_limits<int>::max()) + " frames");
  const int frame_count = static_cast<int>(frames);
  // One row more than fits, so the first bad line is reported as such.
  bvh.channels.resize(static_cast<Eigen::Index>(std::min(frames, fit + 1)), channel_count);
  int frame = 0;
  // A frame line's values, checked; false for a line without values.
  auto read_frame = [&](std::size_t at, Eigen::MatrixXd& into, Eigen::Index row) {
    const auto tokens = detail::split_tokens(lines[at]);
    const int line_number = static_cast<int>(at) + 1;
    if (tokens.empty()) return false;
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
      into(row, c) = v;
    }
    return true;
  };
  for (; index < lines.size() && frame < bvh.channels.rows(); ++index)
    if (read_frame(index, bvh.channels, frame)) ++frame;
  if (frame < frame_count)
    throw MotionFormatError(name, static_cast<int>(lines.size()),
                            "file ends early (truncated?): " + std::to_string(frame) + " of " +
                                std::to_string(frame_count) + " frames");
  // One frame line more than Frames: says is common (other readers load it); it is checked
  // like any frame and left out. More is refused: the header is then not to be trusted.
  Eigen::MatrixXd extra(1, channel_count);
  int extra_lines = 0;
  for (; index < lines.size(); ++index) {
    if (detail::split_tokens(lines[index]).empty()) continue;
    if (++extra_lines > 1 || !read_frame(index, extra, 0))
      throw MotionFormatError(name, static_cast<int>(index) + 1,
                              "more frame lines than Frames: " + std::to_string(frame_count));
    bvh.warnings.push_back("line " + std::to_string(index + 1) + ": one frame line more than Frames: " +
                           std::to_string(frame_count) + " (left out)");
  }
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

constexpr std::size_t kMaxIndent = 32;

void append_offset(std::string* out, const std::string& indent, const Eigen::Vector3d& offset) {
  out->append(indent).append("OFFSET");
  for (int i = 0; i < 3; ++i) out->append(" "), append_number(out, offset[i]);
  out->append("\n");
}

// The hierarchy, depth first with an explicit stack (any depth): a joint's header, its
// children, then its End Sites and its closing brace.
void append_hierarchy(std::string* out, const Skeleton& s) {
  std::vector<std::vector<int>> children(s.joint_count());
  for (int j = 1; j < s.joint_count(); ++j) children[s.joints[j].parent].push_back(j);
  struct Open {
    int joint;
    std::size_t next_child;
  };
  std::vector<Open> stack = {{0, 0}};
  // One tab per level up to a cap: deeper hierarchies would grow as depth squared.
  auto indent = [&] { return std::string(std::min<std::size_t>(stack.size() - 1, kMaxIndent), '\t'); };
  auto open_joint = [&](int index) {
    const Joint& j = s.joints[index];
    const std::string in = indent();
    out->append(in).append(j.parent < 0 ? "ROOT " : "JOINT ").append(j.name).append("\n");
    out->append(in).append("{\n");
    append_offset(out, in + "\t", j.offset);
    out->append(in).append("\tCHANNELS ").append(std::to_string(j.channels.size()));
    for (Channel c : j.channels) out->append(" ").append(channel_name(c));
    out->append("\n");
  };
  open_joint(0);
  while (!stack.empty()) {
    Open& top = stack.back();
    if (top.next_child < children[top.joint].size()) {
      const int child = children[top.joint][top.next_child++];
      stack.push_back({child, 0});
      open_joint(child);
      continue;
    }
    const std::string in = indent();
    for (const auto& e : s.joints[top.joint].end_sites) {
      out->append(in).append("\tEnd Site\n").append(in).append("\t{\n");
      append_offset(out, in + "\t\t", e);
      out->append(in).append("\t}\n");
    }
    out->append(in).append("}\n");
    stack.pop_back();
  }
}

}  // namespace

std::string format_bvh(const BvhFile& bvh) {
  std::string out = "HIERARCHY\n";
  append_hierarchy(&out, bvh.skeleton);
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
