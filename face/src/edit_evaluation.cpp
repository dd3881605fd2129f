#include "emotune/face/edit_evaluation.h"

#include <algorithm>
#include <cmath>

#include "emotune/face/detector_pool.h"
#include "emotune/face/face_features.h"
#include "emotune/face/ibug68.h"

namespace emotune {

namespace {
constexpr int kDeltas = static_cast<int>(kEditFidelityDeltas.size());

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}
}  // namespace

FaceFidelity measure_edit_fidelity(const FaceEditor& editor, const FaceModel& model, LandmarkDetector& detector) {
  FaceFidelity r;
  const EditorFace& face = editor.faces()[0];
  const double before = face.score.strength;
  const double eyes = face_frame(face.detected.landmarks).scale;  // eye distance in pixels
  for (int d = 0; d < kDeltas; ++d) {
    const double delta = kEditFidelityDeltas[static_cast<std::size_t>(d)];
    const Landmarks targeted = editor.moved_landmarks(0, delta);
    r.gain[d] = editor.calibrate(0, delta);
    const cv::Mat edited = detection_image(editor.render(delta));
    r.intended[d] = model.score(edited, targeted).strength - before;
    const std::vector<DetectedFace> found = detector.detect(edited);  // kept: `again` points into it
    const DetectedFace* again = overlapping_face(found, face.detected.box);
    if (!again) return r;  // lost: the face is left out of the figures
    // How often the editor's cheaper check (LandmarkDetector::detect_nearby) sees the ruler's box.
    const std::vector<DetectedFace> near = detector.detect_nearby(edited, face.detected.box);
    const DetectedFace* seen = overlapping_face(near, face.detected.box);
    r.nearby_agrees += seen && seen->box == again->box;
    r.achieved[d] = model.score(edited, again->landmarks).strength - before;
    std::vector<double> errors;
    for (int i = 0; i < kLandmarkCount; ++i)
      if (ibug68::is_inner_point(i)) errors.push_back(cv::norm(again->landmarks[i] - targeted[i]) / eyes);
    r.landmark_error[d] = median(errors);
  }
  r.measured = true;
  return r;
}

FidelitySummary summarize_fidelity(const std::vector<FaceFidelity>& results, const std::vector<bool>& use) {
  if (use.size() != results.size()) throw InvalidArgument("summarize_fidelity: one use flag per result needed");
  std::size_t measured = 0, monotonic = 0, sign_ok = 0, nearby_agrees = 0;
  std::vector<double> ratio[kDeltas], error[kDeltas], intended[kDeltas], gain[kDeltas], all_ratio, all_error, all_intended;
  for (std::size_t k = 0; k < results.size(); ++k) {
    if (!use[k]) continue;
    const FaceFidelity& r = results[k];
    ++measured;
    nearby_agrees += static_cast<std::size_t>(r.nearby_agrees);
    const double s[5] = {r.achieved[0], r.achieved[1], 0.0, r.achieved[2], r.achieved[3]};
    monotonic += s[0] < s[1] && s[1] < s[2] && s[2] < s[3] && s[3] < s[4];
    for (int d = 0; d < kDeltas; ++d) {
      const double delta = kEditFidelityDeltas[static_cast<std::size_t>(d)];
      sign_ok += r.achieved[d] * delta > 0;
      ratio[d].push_back(r.achieved[d] / delta);
      error[d].push_back(r.landmark_error[d]);
      intended[d].push_back(r.intended[d] / delta);
      gain[d].push_back(r.gain[d]);
      all_intended.push_back(intended[d].back());
      all_ratio.push_back(ratio[d].back());
      all_error.push_back(error[d].back());
    }
  }
  FidelitySummary f;
  f.measured = measured;
  f.sign_agreement = measured ? sign_ok / (4.0 * measured) : 0.0;
  f.median_achieved_over_requested = median(all_ratio);
  f.median_intended_over_requested = median(all_intended);
  f.monotonic = measured ? static_cast<double>(monotonic) / measured : 0.0;
  f.median_landmark_error = median(all_error);
  f.nearby_agreement = measured ? nearby_agrees / (4.0 * measured) : 0.0;
  for (int d = 0; d < kDeltas; ++d)
    f.per_delta[static_cast<std::size_t>(d)] = {kEditFidelityDeltas[static_cast<std::size_t>(d)], median(ratio[d]),
                                                median(intended[d]), median(error[d]), median(gain[d])};
  return f;
}

EditFidelity evaluate_edit_fidelity(const std::vector<FidelityTestFace>& faces,
                                    const std::shared_ptr<const FaceModel>& model, const LandmarkDetector& detector,
                                    const std::function<void(FaceEditor&)>& configure, int jobs,
                                    const ProgressCallback& progress) {
  // Each face edited twice: closed loop (the editor's default) and open loop (no calibration).
  std::vector<FaceFidelity> closed(faces.size()), open(faces.size());
  std::vector<std::string> failures(faces.size());
  jobs = resolve_jobs(jobs);
  DetectorPool pool(detector, jobs);
  parallel_for(
      faces.size(), jobs,
      [&](std::size_t k) {
        FaceEditor editor(read_photo(faces[k].photo), model, {faces[k].face}, detector);
        configure(editor);
        DetectorPool::Lease lease(pool);
        try {
          closed[k] = measure_edit_fidelity(editor, *model, lease.detector());
          EditCalibration off = editor.calibration();
          off.enabled = false;
          editor.set_calibration(off);
          open[k] = measure_edit_fidelity(editor, *model, lease.detector());
        } catch (const InvalidArgument& e) {  // counted as lost, like a face not found again
          failures[k] = faces[k].photo.string() + ": " + e.what();
          closed[k].measured = open[k].measured = false;
        }
      },
      progress);
  EditFidelity result;
  result.test_faces = faces.size();
  std::vector<bool> use(faces.size());
  for (std::size_t k = 0; k < faces.size(); ++k) use[k] = closed[k].measured && open[k].measured;
  result.closed_loop = summarize_fidelity(closed, use);
  result.open_loop = summarize_fidelity(open, use);
  for (std::string& failure : failures)
    if (!failure.empty()) result.failures.push_back(std::move(failure));
  return result;
}

}  // namespace emotune
