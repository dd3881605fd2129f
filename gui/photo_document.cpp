#include "photo_document.h"

#include <QFileInfo>
#include <opencv2/imgproc.hpp>

#include "emotune/face/face_editor.h"

namespace emotune::studio {

namespace {

// An 8-bit RGB(A) QImage of photo_io pixels (any depth, 1, 3 or 4 channels).
QImage to_qimage(const cv::Mat& pixels) {
  const cv::Mat bgr8 = detection_image(pixels);
  cv::Mat rgb;
  QImage::Format format = QImage::Format_RGB888;
  switch (bgr8.channels()) {
    case 1: cv::cvtColor(bgr8, rgb, cv::COLOR_GRAY2RGB); break;
    case 4: cv::cvtColor(bgr8, rgb, cv::COLOR_BGRA2RGBA); format = QImage::Format_RGBA8888; break;
    default: cv::cvtColor(bgr8, rgb, cv::COLOR_BGR2RGB); break;
  }
  return QImage(rgb.data, rgb.cols, rgb.rows, int(rgb.step), format).copy();
}

}  // namespace

struct PhotoDocument::Impl {
  QString file;
  std::unique_ptr<FaceEditor> editor;
  QImage original;
};

PhotoDocument::PhotoDocument() : impl_(std::make_unique<Impl>()) {}
PhotoDocument::~PhotoDocument() = default;

std::shared_ptr<PhotoDocument> PhotoDocument::open(const QString& file, const LandmarkDetector& detector,
                                                   std::shared_ptr<const FaceModel> model) {
  std::shared_ptr<PhotoDocument> document(new PhotoDocument);
  Impl& d = *document->impl_;
  d.file = QFileInfo(file).absoluteFilePath();
  LandmarkDetector local = detector;  // detect() keeps scratch state: one per thread
  d.editor = std::make_unique<FaceEditor>(FaceEditor::open(file.toStdString(), std::move(model), local));
  d.original = to_qimage(d.editor->photo().pixels);
  return document;
}

QString PhotoDocument::file() const { return impl_->file; }
const QImage& PhotoDocument::original() const { return impl_->original; }
int PhotoDocument::face_count() const { return impl_->editor->face_count(); }
bool PhotoDocument::can_edit() const { return impl_->editor->has_model() && face_count() > 0; }
double PhotoDocument::strength(int face) const {
  return impl_->editor->has_model() ? impl_->editor->faces().at(face).score.strength : 0.0;
}

QVector<FaceOverlay> PhotoDocument::faces() const {
  QVector<FaceOverlay> out;
  for (const EditorFace& face : impl_->editor->faces()) {
    const DetectedFace& f = face.detected;
    FaceOverlay overlay;
    overlay.box = QRectF(f.box.x, f.box.y, f.box.width, f.box.height);
    for (const cv::Point2f& p : f.landmarks) overlay.landmarks.push_back(QPointF(p.x, p.y));
    out.push_back(overlay);
  }
  return out;
}

QImage PhotoDocument::render(const std::vector<double>& deltas) const {
  if (!can_edit()) return impl_->original;
  return to_qimage(impl_->editor->render(deltas));
}

void PhotoDocument::save(const QString& file, const std::vector<double>& deltas) const {
  const Photo out = can_edit() ? impl_->editor->edited_photo(deltas) : impl_->editor->photo();
  PhotoWriteSettings settings;
  settings.overwrite = true;  // the Save As dialog has asked already
  write_photo(file.toStdString(), out, settings);
}

}  // namespace emotune::studio
