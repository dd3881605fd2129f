#include "photo_document.h"

#include <QFileInfo>
#include <opencv2/imgproc.hpp>

#include "emotune/face/face_editor.h"
#include "emotune/face/flow_warp.h"
#include "reading_order.h"

namespace emotune::studio {

namespace {

// The display format of photo_io pixels: 8-bit BGRA bytes, which is QImage's (A)RGB32 on a
// little-endian machine, so the view draws it without converting.
QImage::Format display_format(const cv::Mat& pixels) {
  return pixels.channels() == 4 ? QImage::Format_ARGB32 : QImage::Format_RGB32;
}

// Converts `region` of `pixels` (any depth, 1, 3 or 4 channels) into the same region of
// `image` (display_format, the size of `pixels`).
void convert_region(const cv::Mat& pixels, const cv::Rect& region, QImage& image) {
  const cv::Mat bgr8 = detection_image(pixels(region));
  cv::Mat target(region.height, region.width, CV_8UC4, image.scanLine(region.y) + 4 * region.x, size_t(image.bytesPerLine()));
  static_assert(Q_BYTE_ORDER == Q_LITTLE_ENDIAN, "QImage RGB32 is BGRA bytes only on little-endian machines");
  switch (bgr8.channels()) {
    case 1: cv::cvtColor(bgr8, target, cv::COLOR_GRAY2BGRA); break;
    case 4: bgr8.copyTo(target); break;
    default: cv::cvtColor(bgr8, target, cv::COLOR_BGR2BGRA); break;
  }
}

QImage to_qimage(const cv::Mat& pixels) {
  QImage image(pixels.cols, pixels.rows, display_format(pixels));
  convert_region(pixels, cv::Rect(0, 0, pixels.cols, pixels.rows), image);
  return image;
}

}  // namespace

struct PhotoDocument::Impl {
  QString file;
  std::unique_ptr<FaceEditor> editor;
  QImage original;
  std::vector<cv::Rect> regions;  // what an edit of each face may change (with a margin)
  std::vector<int> editor_face;   // face i in reading order is the editor's face editor_face[i]
  // Per-face values in reading order -> in the editor's order.
  std::vector<double> to_editor(const std::vector<double>& deltas) const {
    std::vector<double> out(deltas.size());
    for (size_t i = 0; i < deltas.size() && i < editor_face.size(); ++i) out[size_t(editor_face[i])] = deltas[i];
    return out;
  }
  // The last render, reused by the next one: only face regions are rewritten.
  cv::Mat buffer;
  // Two display images used in turn: the one on screen is shared with the view, the other
  // is free to rewrite in place (outside the faces both hold the photo), so no render
  // copies the whole photo.
  QImage previews[2];
  int next_preview = 0;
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
  const cv::Mat& pixels = d.editor->photo().pixels;
  d.original = to_qimage(pixels);
  d.previews[0] = d.original.copy();
  d.previews[1] = d.original.copy();
  std::vector<QRectF> boxes;
  for (const EditorFace& face : d.editor->faces()) {
    const std::vector<cv::Point2f> points(face.detected.landmarks.begin(), face.detected.landmarks.end());
    // landmark_warp changes face_warp_region(points) at most; the wider margin is for safety.
    d.regions.push_back(face_warp_region(points, pixels.size(), 0.35));
    const cv::Rect& box = face.detected.box;
    boxes.emplace_back(box.x, box.y, box.width, box.height);
  }
  d.editor_face = reading_order(boxes);
  return document;
}

QString PhotoDocument::file() const { return impl_->file; }
const QImage& PhotoDocument::original() const { return impl_->original; }
int PhotoDocument::face_count() const { return impl_->editor->face_count(); }
bool PhotoDocument::can_edit() const { return impl_->editor->has_model() && face_count() > 0; }
double PhotoDocument::strength(int face) const {
  return impl_->editor->has_model() ? impl_->editor->faces().at(size_t(impl_->editor_face.at(size_t(face)))).score.strength : 0.0;
}

std::optional<double> PhotoDocument::reached_strength(int face, double delta) const {
  if (!can_edit()) return std::nullopt;
  return impl_->editor->reached_strength(impl_->editor_face.at(size_t(face)), delta);
}

QImage PhotoDocument::thumbnail(int face, int size) const {
  const QRectF box = faces().at(face).box;
  const double margin = box.width() / 5;
  const QRect area = box.adjusted(-margin, -margin, margin, margin).toAlignedRect() & impl_->original.rect();
  return impl_->original.copy(area).scaled(size, size, Qt::KeepAspectRatio, Qt::SmoothTransformation);
}

QRect PhotoDocument::editable_region() const {
  QRect all;
  for (const cv::Rect& r : impl_->regions) all |= QRect(r.x, r.y, r.width, r.height);
  return all;
}

QVector<FaceOverlay> PhotoDocument::faces() const {
  QVector<FaceOverlay> out;
  for (int index : impl_->editor_face) {
    const DetectedFace& f = impl_->editor->faces()[size_t(index)].detected;
    FaceOverlay overlay;
    overlay.box = QRectF(f.box.x, f.box.y, f.box.width, f.box.height);
    for (const cv::Point2f& p : f.landmarks) overlay.landmarks.push_back(QPointF(p.x, p.y));
    out.push_back(overlay);
  }
  return out;
}

QImage PhotoDocument::render(const std::vector<double>& deltas, bool draft) const {
  Impl& d = *impl_;
  if (!can_edit()) return d.original;
  d.editor->render_into(d.to_editor(deltas), d.buffer, draft);
  QImage& preview = d.previews[d.next_preview];
  d.next_preview ^= 1;
  for (const cv::Rect& region : d.regions) convert_region(d.buffer, region, preview);
  return preview;
}

void PhotoDocument::save(const QString& file, const std::vector<double>& deltas) const {
  const Photo out = can_edit() ? impl_->editor->edited_photo(impl_->to_editor(deltas)) : impl_->editor->photo();
  PhotoWriteSettings settings;
  settings.overwrite = true;  // the Save As dialog has asked already
  write_photo(file.toStdString(), out, settings);
}

}  // namespace emotune::studio
