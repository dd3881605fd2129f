#include "image_view.h"

#include <QMouseEvent>
#include <QPainter>
#include <QScrollBar>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>

namespace emotune::studio {

namespace {
constexpr double kZoomStep = 1.25;
constexpr double kMinZoom = 0.02, kMaxZoom = 32.0;
}  // namespace

ImageView::ImageView(QWidget* parent) : QGraphicsView(parent) {
  setScene(new QGraphicsScene(this));
  setDragMode(QGraphicsView::ScrollHandDrag);
  setTransformationAnchor(QGraphicsView::AnchorUnderMouse);
  setResizeAnchor(QGraphicsView::AnchorViewCenter);
  setBackgroundBrush(QColor(48, 48, 52));
  setAlignment(Qt::AlignCenter);
  setRenderHints(QPainter::Antialiasing | QPainter::SmoothPixmapTransform);
  // The split divider and overlay are drawn in drawForeground: repaint it all on scroll.
  setViewportUpdateMode(QGraphicsView::FullViewportUpdate);
  setFocusPolicy(Qt::StrongFocus);
}

void ImageView::set_images(const QImage& original, const QImage& edited) {
  const bool new_size = original.size() != original_.size();
  original_ = original;
  edited_ = edited;
  scene()->setSceneRect(QRectF(QPointF(0, 0), QSizeF(original_.size())));
  if (new_size) fit_ = true;
  if (fit_) zoom_fit();
  viewport()->update();
}

void ImageView::set_edited(const QImage& edited, const QRect& changed) {
  edited_ = edited;
  if (changed.isEmpty() || split_ || overlay_)
    viewport()->update();
  else  // repaint only the face: cheap on large photos
    viewport()->update(mapFromScene(QRectF(changed)).boundingRect().adjusted(-2, -2, 2, 2));
}

void ImageView::clear_images() {
  original_ = edited_ = QImage();
  faces_.clear();
  scene()->setSceneRect(QRectF());
  viewport()->update();
}

void ImageView::set_faces(const QVector<FaceOverlay>& faces, int selected) {
  faces_ = faces;
  selected_ = selected;
  viewport()->update();
}

void ImageView::set_overlay_visible(bool visible) {
  overlay_ = visible;
  viewport()->update();
}

void ImageView::set_showing_original(bool original) {
  if (showing_original_ == original) return;
  showing_original_ = original;
  viewport()->update();
}

void ImageView::set_split(bool split) {
  split_ = split;
  viewport()->update();
}

void ImageView::set_divider(double fraction) {
  divider_ = std::clamp(fraction, 0.0, 1.0);
  viewport()->update();
}

void ImageView::zoom_to(const QRectF& area) {
  if (original_.isNull() || area.isEmpty()) return;
  fit_ = false;
  const double margin = std::max(area.width(), area.height()) / 5;
  fitInView(area.adjusted(-margin, -margin, margin, margin), Qt::KeepAspectRatio);
}

void ImageView::zoom_in() { scale_by(kZoomStep); }
void ImageView::zoom_out() { scale_by(1.0 / kZoomStep); }

void ImageView::zoom_fit() {
  fit_ = true;
  if (original_.isNull()) return;
  fitInView(scene()->sceneRect(), Qt::KeepAspectRatio);
}

double ImageView::zoom() const { return transform().m11(); }

// Smooth up to 6x, then sharp pixels for close inspection.
bool ImageView::smooth() const { return zoom() < 6.0; }

void ImageView::scale_by(double factor) {
  const double target = std::clamp(zoom() * factor, kMinZoom, kMaxZoom);
  fit_ = false;
  scale(target / zoom(), target / zoom());
}

void ImageView::wheelEvent(QWheelEvent* event) {
  const double steps = event->angleDelta().y() / 120.0;
  if (steps != 0) scale_by(std::pow(kZoomStep, steps));
  event->accept();
}

bool ImageView::near_divider(const QPoint& view_pos) const {
  if (!split_ || original_.isNull()) return false;
  const QPoint divider = mapFromScene(QPointF(divider_ * original_.width(), 0));
  return std::abs(view_pos.x() - divider.x()) <= 6;
}

void ImageView::mousePressEvent(QMouseEvent* event) {
  if (event->button() == Qt::LeftButton && near_divider(event->position().toPoint())) {
    dragging_divider_ = true;
    event->accept();
    return;
  }
  if (event->button() == Qt::LeftButton) {
    const QPointF at = mapToScene(event->position().toPoint());
    for (int i = int(faces_.size()) - 1; i >= 0; --i) {
      if (faces_[i].box.contains(at)) {
        emit face_clicked(i);
        break;
      }
    }
  }
  QGraphicsView::mousePressEvent(event);
}

void ImageView::mouseMoveEvent(QMouseEvent* event) {
  if (dragging_divider_) {
    const QPointF at = mapToScene(event->position().toPoint());
    divider_ = std::clamp(at.x() / std::max(1, original_.width()), 0.0, 1.0);
    viewport()->update();
    event->accept();
    return;
  }
  viewport()->setCursor(near_divider(event->position().toPoint()) ? Qt::SplitHCursor : Qt::OpenHandCursor);
  QGraphicsView::mouseMoveEvent(event);
}

void ImageView::mouseReleaseEvent(QMouseEvent* event) {
  if (dragging_divider_) {
    dragging_divider_ = false;
    event->accept();
    return;
  }
  QGraphicsView::mouseReleaseEvent(event);
}

void ImageView::resizeEvent(QResizeEvent* event) {
  QGraphicsView::resizeEvent(event);
  if (fit_) zoom_fit();
}

void ImageView::drawBackground(QPainter* painter, const QRectF& rect) {
  QGraphicsView::drawBackground(painter, rect);
  if (original_.isNull()) return;
  // The image is drawn straight from the QImage: no QPixmap conversion of a large photo on
  // every preview, and the cost follows the pixels on screen, not the photo's size.
  painter->setRenderHint(QPainter::SmoothPixmapTransform, smooth());
  painter->drawImage(QRectF(QPointF(0, 0), QSizeF(original_.size())), showing_original_ ? original_ : edited_);
}

namespace {
// A caption in a dark box at the top left of the view, wherever the image is scrolled.
void draw_caption(QPainter* painter, const QString& text) {
  painter->save();
  painter->resetTransform();
  const QFontMetrics metrics(painter->font());
  const QRectF box(8, 8, metrics.horizontalAdvance(text) + 16, metrics.height() + 8);
  painter->setPen(Qt::NoPen);
  painter->setBrush(QColor(0, 0, 0, 170));
  painter->drawRoundedRect(box, 4, 4);
  painter->setPen(Qt::white);
  painter->drawText(box, Qt::AlignCenter, text);
  painter->restore();
}
}  // namespace

void ImageView::drawForeground(QPainter* painter, const QRectF&) {
  if (original_.isNull()) return;
  const double pixel = 1.0 / std::max(1e-6, zoom());  // one screen pixel in image units
  if (showing_original_) draw_caption(painter, tr("Original"));
  if (split_ && !showing_original_) {
    const double x = divider_ * original_.width();
    painter->setRenderHint(QPainter::SmoothPixmapTransform, smooth());
    painter->drawImage(QRectF(0, 0, x, original_.height()), original_, QRectF(0, 0, x, original_.height()));
    painter->setPen(QPen(Qt::white, 2 * pixel));
    painter->drawLine(QPointF(x, 0), QPointF(x, original_.height()));
    // Labels in screen coordinates: at the top of the view wherever the image is scrolled.
    painter->save();
    painter->resetTransform();
    const double at = mapFromScene(QPointF(x, 0)).x();
    const QRectF label(0, 8, 80, 22);
    painter->setPen(Qt::white);
    painter->drawText(label.translated(at - 86, 0), Qt::AlignRight | Qt::AlignVCenter, tr("Before"));
    painter->drawText(label.translated(at + 6, 0), Qt::AlignLeft | Qt::AlignVCenter, tr("After"));
    painter->restore();
  }
  if (!overlay_) {
    // Which face the slider edits, when there is a choice.
    if (faces_.size() > 1 && selected_ >= 0 && selected_ < faces_.size()) {
      painter->setPen(QPen(QColor(255, 200, 40), 2.5 * pixel));
      painter->setBrush(Qt::NoBrush);
      painter->drawRect(faces_[selected_].box);
    }
    return;
  }
  for (int i = 0; i < faces_.size(); ++i) {
    const bool selected = i == selected_;
    const QColor colour = selected ? QColor(255, 200, 40) : QColor(80, 200, 255);
    painter->setPen(QPen(colour, (selected ? 2.5 : 1.5) * pixel));
    painter->setBrush(Qt::NoBrush);
    painter->drawRect(faces_[i].box);
    painter->setPen(Qt::NoPen);
    painter->setBrush(colour);
    const double r = std::max(1.5 * pixel, faces_[i].box.width() / 150.0);
    for (const QPointF& p : faces_[i].landmarks) painter->drawEllipse(p, r, r);
  }
}

}  // namespace emotune::studio
