#include "emotune/face/batch_editor.h"

#include <algorithm>
#include <mutex>
#include <stdexcept>

#include "emotune/core/safe_file.h"
#include "emotune/face/detector_pool.h"
#include "emotune/face/face_editor.h"

namespace emotune {
namespace fs = std::filesystem;

namespace {

fs::path canonical_or_absolute(const fs::path& p) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(p);  // weakly_canonical keeps a relative path relative
  const fs::path c = fs::weakly_canonical(absolute, ec);
  return ec ? absolute : c;
}

bool is_hidden(const fs::path& p) { return !p.filename().empty() && p.filename().string()[0] == '.'; }

void finish(BatchItem& item, BatchStatus status, std::string reason) {
  item.status = status;
  item.reason = std::move(reason);
}

// True when `file` was written after `start` (by a run working beside this one).
bool written_since(const fs::path& file, fs::file_time_type start) {
  std::error_code ec;
  const fs::file_time_type written = fs::last_write_time(file, ec);
  return !ec && written >= start;
}

void edit_one(BatchItem& item, const fs::path& output_dir, const BatchSettings& settings,
              const std::shared_ptr<const FaceModel>& model, DetectorPool& pool, fs::file_time_type start) {
  if (same_file(item.input, item.output))
    return finish(item, BatchStatus::kFailed, "output '" + item.output.string() + "' is the input file");
  try {
    check_output_inside(item.output, output_dir);
  } catch (const FileError& e) {
    return finish(item, BatchStatus::kFailed, e.what());
  }
  if (!settings.overwrite && output_exists(item.output))
    return finish(item, BatchStatus::kSkipped, "output exists (use --overwrite to replace)");
  std::error_code ec;
  fs::create_directories(item.output.parent_path(), ec);
  if (ec)
    return finish(item, BatchStatus::kFailed,
                  "cannot create folder '" + item.output.parent_path().string() + "': " + ec.message());
  try {
    // One run edits each photo: a run beside this one (same OUT_DIR) skips what it holds or finished.
    const OutputClaim claim = OutputClaim::try_claim(item.output);
    if (!claim.claimed())
      return finish(item, BatchStatus::kSkipped, "being edited by another run into the same folder");
    if (output_exists(item.output) && (!settings.overwrite || written_since(item.output, start)))
      return finish(item, BatchStatus::kSkipped, "output written by another run into the same folder");
    DetectorPool::Lease lease(pool);
    FaceEditor editor = FaceEditor::open(item.input, model, lease.detector(), settings.read);
    editor.set_force(settings.force);
    item.warnings = editor.photo().warnings;
    if (editor.face_count() == 0)
      return finish(item, BatchStatus::kFailed, "'" + item.input.string() + "': no face found");
    PhotoWriteSettings write = settings.write;
    write.overwrite = settings.overwrite;
    write_photo(item.output, editor.edited_photo(std::vector<double>(editor.face_count(), settings.delta)), write);
    item.status = BatchStatus::kDone;
    item.faces = editor.face_count();
    for (int i = 0; i < editor.face_count(); ++i) {
      const EditorFace& face = editor.faces()[static_cast<std::size_t>(i)];
      // The box re-fit: free on a calibration node (what a batch's change usually is).
      item.face_results.push_back({face.detected.box, face.score.strength, face.score.strength + settings.delta,
                                   editor.reached_strength(i, settings.delta, false),
                                   editor.edits(i) ? std::string() : face.skipped});
    }
  } catch (const std::exception& e) {
    finish(item, BatchStatus::kFailed, e.what());
  }
}

}  // namespace

std::size_t BatchReport::count(BatchStatus status) const {
  return static_cast<std::size_t>(std::count_if(items.begin(), items.end(),
                                                [&](const BatchItem& i) { return i.status == status; }));
}

const char* to_string(BatchStatus status) {
  switch (status) {
    case BatchStatus::kDone: return "done";
    case BatchStatus::kSkipped: return "skipped";
    case BatchStatus::kFailed: return "failed";
  }
  return "failed";
}

std::vector<fs::path> list_batch_inputs(const fs::path& input_dir, const fs::path& output_dir, bool recursive) {
  std::error_code ec;
  if (!fs::is_directory(input_dir, ec))
    throw std::runtime_error("'" + input_dir.string() + "' is not a folder");
  const fs::path output = canonical_or_absolute(output_dir);
  std::vector<fs::path> inputs;
  // Not only regular files: a dangling link or a pipe named like a photo is listed, so the
  // batch reports it as failed instead of leaving it out unseen.
  auto consider = [&](const fs::directory_entry& entry) {
    if (!is_hidden(entry.path()) && !entry.is_directory(ec) && is_photo_extension(entry.path()))
      inputs.push_back(entry.path());
  };
  if (recursive) {
    fs::recursive_directory_iterator it(input_dir, fs::directory_options::skip_permission_denied, ec), end;
    if (ec) throw std::runtime_error("cannot read folder '" + input_dir.string() + "': " + ec.message());
    for (; it != end; it.increment(ec)) {
      if (ec) throw std::runtime_error("cannot read folder '" + input_dir.string() + "': " + ec.message());
      if (it->is_directory(ec)) {
        // Never descend into the outputs (OUT_DIR inside IN_DIR) or hidden folders.
        if (is_hidden(it->path()) || canonical_or_absolute(it->path()) == output) it.disable_recursion_pending();
        continue;
      }
      consider(*it);
    }
  } else {
    fs::directory_iterator it(input_dir, ec), end;
    if (ec) throw std::runtime_error("cannot read folder '" + input_dir.string() + "': " + ec.message());
    for (; it != end; it.increment(ec)) {
      if (ec) throw std::runtime_error("cannot read folder '" + input_dir.string() + "': " + ec.message());
      consider(*it);
    }
  }
  std::sort(inputs.begin(), inputs.end());
  return inputs;
}

fs::path batch_output_path(const fs::path& input, const fs::path& input_dir, const fs::path& output_dir) {
  // Lexically: a link's target never decides where its edit goes.
  fs::path base = input_dir.lexically_normal();
  if (!base.has_filename() && base.has_relative_path()) base = base.parent_path();
  return output_dir / input.lexically_normal().lexically_relative(base);
}

void check_batch(const fs::path& input_dir, const fs::path& output_dir, const BatchSettings& settings) {
  std::error_code ec;
  if (!fs::is_directory(input_dir, ec))
    throw InvalidArgument("input folder '" + input_dir.string() + "' does not exist or is not a folder");
  if (canonical_or_absolute(input_dir) == canonical_or_absolute(output_dir))
    throw InvalidArgument("output folder '" + output_dir.string() +
                                "' is the input folder: outputs would replace the inputs");
  // The nearest existing ancestor of the output folder must be a folder.
  fs::path existing = canonical_or_absolute(output_dir);
  while (!existing.empty() && !fs::exists(existing, ec) && existing != existing.parent_path())
    existing = existing.parent_path();
  if (!fs::is_directory(existing, ec))
    throw InvalidArgument("output folder '" + output_dir.string() + "' cannot be created: '" +
                                existing.string() + "' is not a folder");
  if (settings.shard_count < 1 || settings.shard_index < 0 || settings.shard_index >= settings.shard_count)
    throw InvalidArgument("shard " + std::to_string(settings.shard_index) + "/" +
                                std::to_string(settings.shard_count) + ": need 0 <= I < N");
}

BatchReport run_batch(const fs::path& input_dir, const fs::path& output_dir, const BatchSettings& settings,
                      std::shared_ptr<const FaceModel> model, const LandmarkDetector& detector,
                      const ProgressCallback& progress, const std::atomic<bool>* cancel,
                      const BatchItemCallback& finished) {
  check_batch(input_dir, output_dir, settings);
  if (!model) throw InvalidArgument("run_batch: no face model");
  BatchReport report;
  const std::vector<fs::path> inputs = list_batch_inputs(input_dir, output_dir, settings.recursive);
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    if (static_cast<int>(i % static_cast<std::size_t>(settings.shard_count)) != settings.shard_index) continue;
    BatchItem item;
    item.input = inputs[i];
    item.output = batch_output_path(inputs[i], input_dir, output_dir);
    item.reason = "cancelled";
    item.status = BatchStatus::kSkipped;
    report.items.push_back(std::move(item));
  }
  const int jobs = std::max(1, std::min<int>(resolve_jobs(settings.jobs), static_cast<int>(report.items.size())));
  DetectorPool pool(detector, jobs);
  std::mutex finished_mutex;  // `finished` is never called concurrently
  const fs::file_time_type start = fs::file_time_type::clock::now();
  parallel_for(
      report.items.size(), jobs,
      [&](std::size_t i) {
        BatchItem& item = report.items[i];
        item.reason.clear();
        edit_one(item, output_dir, settings, model, pool, start);
        if (finished) {
          const std::lock_guard<std::mutex> lock(finished_mutex);
          finished(item);
        }
      },
      progress, cancel);
  report.cancelled = cancel && cancel->load();
  return report;
}

}  // namespace emotune
