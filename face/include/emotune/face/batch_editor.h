#pragma once
// The batch engine behind `emotune batch` and the studio's Batch tab: every photo of a
// folder (optionally its subfolders) edited by the same strength change, written to a
// mirrored folder structure.
//
// Guarantees: inputs are never modified nor replaced (also not with `overwrite`, nor
// through links); outputs land inside the output folder (batch_output_path; never through
// a link inside it); each output is written to a temporary name and renamed (an
// interrupted batch leaves no half-written photo); an existing output is skipped unless
// `overwrite`, so a rerun continues where the last run stopped; several runs into one
// output folder (--shard jobs, two terminals) claim each photo (OutputClaim), so each photo
// is edited once and the others report it skipped; an output folder inside the input
// folder is never read as input; a failing photo (also a dangling link or a pipe named
// like a photo) is reported with its reason and the batch goes on.
//
// Thread safety: run_batch may run on any thread (a GUI worker); it calls `progress` and
// `finished` from its worker threads, never concurrently with themselves. The model is
// shared read-only.
#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "emotune/core/errors.h"
#include "emotune/core/parallel.h"
#include "emotune/face/face_model.h"
#include "emotune/face/landmark_detector.h"
#include "emotune/face/photo_io.h"

namespace emotune {

struct BatchSettings {
  double delta = 1.0;        // strength change for every face (cluster standard deviations)
  bool recursive = false;    // also the subfolders, mirrored under the output folder
  int jobs = 1;              // worker threads (<= 0: one per core)
  int shard_index = 0;       // this run edits the photos whose sorted position p has
  int shard_count = 1;       //   p % shard_count == shard_index (0 <= index < count)
  bool overwrite = false;    // replace existing outputs instead of skipping them
  bool force = false;        // also edit the faces FaceEditor skips (EditorFace::skipped)
  PhotoReadSettings read;
  PhotoWriteSettings write;  // its `overwrite` is replaced by the one above
};

enum class BatchStatus { kDone, kSkipped, kFailed };

// One face of a photo a batch edited (BatchItem::face_results).
struct BatchFace {
  cv::Rect box;                             // the detector's box
  double happiness_before = 0.0;            // FaceModel strength before the edit
  double happiness_requested = 0.0;         // before + the batch's change
  std::optional<double> happiness_reached;  // FaceEditor::reached_strength, the box re-fit
  std::string skipped;                      // why the face was left unedited; empty when edited
};

struct BatchItem {
  std::filesystem::path input, output;
  BatchStatus status = BatchStatus::kFailed;
  std::string reason;  // why skipped or failed; empty when done
  int faces = 0;       // faces found (done items), skipped ones included
  std::vector<BatchFace> face_results;  // per face, in the editor's order (done items)
  std::vector<std::string> warnings;  // the decoder's non-fatal warnings (Photo::warnings)
};

struct BatchReport {
  std::vector<BatchItem> items;  // this shard's photos, in sorted input order
  bool cancelled = false;        // stopped by `cancel`: unstarted items are skipped ("cancelled")
  std::size_t count(BatchStatus status) const;
};

// The photos a batch reads: entries that are not folders (regular files, and links or
// pipes that then fail with their reason) with a photo extension (is_photo_extension) directly in
// `input_dir`, or anywhere below it with `recursive`, sorted; hidden files (temporaries)
// and everything under `output_dir` are left out. Throws std::runtime_error naming the
// folder when `input_dir` is not a readable folder.
std::vector<std::filesystem::path> list_batch_inputs(const std::filesystem::path& input_dir,
                                                     const std::filesystem::path& output_dir,
                                                     bool recursive);

// Where the edit of `input` (a path list_batch_inputs gave for `input_dir`) goes:
// output_dir / <input's path relative to input_dir as listed>, lexically, so a symbolic
// link's target never moves an output out of output_dir.
std::filesystem::path batch_output_path(const std::filesystem::path& input, const std::filesystem::path& input_dir,
                                        const std::filesystem::path& output_dir);

// Checks the folders and settings before any work: input_dir must be a folder, output_dir
// must differ from it (outputs would replace inputs) and must be creatable (a path through
// a regular file is not), shard_index in [0, shard_count). Throws InvalidArgument
// with a message that names the folder or setting.
void check_batch(const std::filesystem::path& input_dir, const std::filesystem::path& output_dir,
                 const BatchSettings& settings);

// Called once per photo as soon as it is done, skipped or failed (a front end shows
// failures while the batch still runs); the item is final and equals its report entry.
using BatchItemCallback = std::function<void(const BatchItem& item)>;

// Runs the batch (check_batch first): creates the output folders, edits this shard's photos
// on settings.jobs threads with copies of `detector`, and reports every photo. `progress`
// is called with (items finished, items in this shard). `cancel`, when set, stops new
// photos from starting; photos in flight finish (unstarted ones get no `finished` call).
// Throws what check_batch and list_batch_inputs throw, and InvalidArgument for a null model;
// a photo's own failure is a kFailed item, never an exception.
BatchReport run_batch(const std::filesystem::path& input_dir, const std::filesystem::path& output_dir,
                      const BatchSettings& settings, std::shared_ptr<const FaceModel> model,
                      const LandmarkDetector& detector, const ProgressCallback& progress = {},
                      const std::atomic<bool>* cancel = nullptr, const BatchItemCallback& finished = {});

const char* to_string(BatchStatus status);  // "done", "skipped", "failed"

}  // namespace emotune
