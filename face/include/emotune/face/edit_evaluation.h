#pragma once
// Edit fidelity (`emotune eval-edit`, docs/EVALUATION.md): how faithfully an edit changes
// the strength that the landmark detector and the model see, beside the model's own
// protocol (evaluate_face_model, face_training.h). Each test face is edited by
// kEditFidelityDeltas, closed loop (the editor's default) and open loop (calibration off);
// every edited photo is run through the full detector again (HOG and shape predictor: the
// ruler) and re-scored.
//
// Thread safety: summarize_fidelity reads only its arguments; evaluate_edit_fidelity runs
// its own worker threads (one detector clone each) and may be called from any thread.
#include <array>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "emotune/core/parallel.h"
#include "emotune/face/face_editor.h"

namespace emotune {

inline constexpr std::array<double, 4> kEditFidelityDeltas = {-2.0, -1.0, 1.0, 2.0};

// One face's figures for one way of editing, per kEditFidelityDeltas.
struct FaceFidelity {
  bool measured = false;                        // all four edits re-detected
  std::array<double, 4> achieved{};             // re-detected strength - before
  std::array<double, 4> landmark_error{};       // median |re-detected - targeted| / eye distance
  std::array<double, 4> intended{};             // strength of the targeted landmarks - before
  std::array<double, 4> gain = {1, 1, 1, 1};    // the editor's factor on the model's displacement
  int nearby_agrees = 0;  // edits whose nearby re-detection (the editor's check) found the ruler's box
};

// Edits face 0 of `editor` by each of kEditFidelityDeltas (calibrating as it goes),
// re-detects each edited photo with `detector` (detect: the ruler) and re-scores it with
// `model`. Also counts the edits where the editor's cheaper check, detect_nearby, finds the
// ruler's box. The landmark error is over the points an edit moves (ibug68::is_inner_point).
// ensures: measured is false when the ruler loses the face after some edit (the figures of
// the edits before it are filled in).
// requires: editor.face_count() >= 1, editor.has_model(). Throws InvalidArgument when an
// edit or a re-fit is degenerate (no eye line, no mouth to crop).
// Thread safety: `detector` is used (not thread safe); the editor as its const members are.
FaceFidelity measure_edit_fidelity(const FaceEditor& editor, const FaceModel& model, LandmarkDetector& detector);

// One change's figures over the faces.
struct DeltaFidelity {
  double delta = 0;
  double median_achieved_over_requested = 0;
  double median_intended_over_requested = 0;
  double median_landmark_error = 0;
  double median_gain = 0;
};

// The figures over the faces used. Medians are NaN and fractions 0 when no face is used.
struct FidelitySummary {
  std::size_t measured = 0;           // faces used
  double sign_agreement = 0;          // fraction of edits whose achieved change has the sign of D
  double median_achieved_over_requested = 0;  // over every edit
  double median_intended_over_requested = 0;
  double monotonic = 0;               // fraction of faces with achieved -2 < -1 < 0 < +1 < +2
  double median_landmark_error = 0;
  double nearby_agreement = 0;        // fraction of edits whose nearby check found the ruler's box
  std::array<DeltaFidelity, 4> per_delta{};
};

// The figures over results[k] for every k with use[k]. requires: use.size() == results.size().
FidelitySummary summarize_fidelity(const std::vector<FaceFidelity>& results, const std::vector<bool>& use);

// A test face: its photo and where it was detected.
struct FidelityTestFace {
  std::filesystem::path photo;
  DetectedFace face;
};

struct EditFidelity {
  std::size_t test_faces = 0;
  // Over the faces measured in both loops (the same faces for both).
  FidelitySummary closed_loop, open_loop;
  std::vector<std::string> failures;  // "photo: reason" per face lost to a degenerate edit
};

// Each test face read (read_photo), put in a FaceEditor with `model` and a clone of
// `detector` as verifier, `configure`d (settings of the editor and its calibration), and
// measured (measure_edit_fidelity) closed loop, then with calibration off, on `jobs`
// threads (0: all cores). A face whose edit or re-fit is degenerate is lost, as one the
// ruler does not find again. Throws what read_photo throws for a photo it cannot read.
EditFidelity evaluate_edit_fidelity(const std::vector<FidelityTestFace>& faces,
                                    const std::shared_ptr<const FaceModel>& model, const LandmarkDetector& detector,
                                    const std::function<void(FaceEditor&)>& configure, int jobs = 0,
                                    const ProgressCallback& progress = {});

}  // namespace emotune
