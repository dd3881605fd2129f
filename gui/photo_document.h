#pragma once
// One open photo in Studio: the decoded pixels, the faces found, and renders of an edit
// (a change of happiness per face). Wraps the face library's editor for the Qt side.
#include <QImage>
#include <QString>
#include <QVector>
#include <memory>
#include <optional>
#include <vector>

#include "image_view.h"

namespace emotune {
class LandmarkDetector;
struct FaceModel;
}  // namespace emotune

namespace emotune::studio {

class PhotoDocument {
 public:
  // Reads `file` (EXIF orientation applied, metadata kept) and finds its faces with a copy
  // of `detector`. `model` may be null: the photo and its faces show, editing is off.
  // Throws std::exception whose what() names the file and the problem. Slow: call off the
  // UI thread.
  static std::shared_ptr<PhotoDocument> open(const QString& file, const LandmarkDetector& detector,
                                             std::shared_ptr<const FaceModel> model);
  ~PhotoDocument();

  QString file() const;
  // The photo as shown: 8-bit, upright, QImage::Format_RGB32 (ARGB32 with alpha).
  const QImage& original() const;
  int face_count() const;
  bool can_edit() const;  // a face model is loaded and there is at least one face
  // The faces in reading order (reading_order.h): face i of every member below is the
  // i-th in that order, whatever order the detector found them in.
  QVector<FaceOverlay> faces() const;
  // Face `face` cut from the photo with a margin, at most `size` pixels wide and high.
  QImage thumbnail(int face, int size) const;
  // The part of the photo an edit may change: the faces' warp regions, with a margin.
  QRect editable_region() const;
  // The happiness each face shows now (z-score over its pose cluster's training faces).
  double strength(int face) const;
  // The happiness face `face` shows once changed by `delta`, as the detector and the model
  // see it in the edited photo (FaceEditor::reached_strength): what a saved file scores,
  // which falls short of strength + delta where the face cannot follow. nullopt when it
  // cannot be measured. Slow on a first visit (calibration): call off the UI thread;
  // thread safe, also beside render().
  std::optional<double> reached_strength(int face, double delta) const;

  // The photo with face i's happiness changed by deltas[i] (deltas.size() == face_count()).
  // Reuses the previous render's buffers and converts only the face regions, so a slider
  // step costs the warp, not a copy of the photo. One render at a time (Studio runs them in
  // turn on one worker); the other const members may be called meanwhile.
  // `draft`: FaceEditor::render_into's draft (while the slider is dragged).
  QImage render(const std::vector<double>& deltas, bool draft = false) const;
  // Renders at the photo's full depth and writes `file` with the original metadata,
  // atomically (replacing an existing `file`). Throws std::exception naming the file.
  void save(const QString& file, const std::vector<double>& deltas) const;

 private:
  PhotoDocument();
  struct Impl;
  std::unique_ptr<Impl> impl_;  // mutable through the pointer: render() keeps its buffers
};

}  // namespace emotune::studio
