#pragma once
// A zoomable, pannable photo view with a before/after split and a landmark overlay. With
// several faces the selected one is outlined, overlay or not.
#include <QGraphicsView>
#include <QImage>
#include <QPointF>
#include <QRectF>
#include <QVector>

namespace emotune::studio {

// What the overlay draws for one face, in image pixel coordinates.
struct FaceOverlay {
  QRectF box;
  QVector<QPointF> landmarks;
};

class ImageView : public QGraphicsView {
  Q_OBJECT
 public:
  explicit ImageView(QWidget* parent = nullptr);

  // The edited image (shown) and the original (shown when comparing). A new original
  // of a different size fits the view.
  void set_images(const QImage& original, const QImage& edited);
  // Replaces only the edited image (a new preview); same size as the original. `changed`
  // (image pixels) bounds what differs from the last one; empty: anything may have.
  void set_edited(const QImage& edited, const QRect& changed = {});
  void clear_images();
  const QImage& edited() const { return edited_; }
  const QImage& original() const { return original_; }

  void set_faces(const QVector<FaceOverlay>& faces, int selected);
  const QVector<FaceOverlay>& faces() const { return faces_; }
  void set_overlay_visible(bool visible);
  // Shows the original instead of the edit (held Space), labelled "Original".
  void set_showing_original(bool original);
  bool showing_original() const { return showing_original_; }
  // Left of the divider the original, right the edit.
  void set_split(bool split);
  bool split() const { return split_; }
  // Where the split divider is, as a fraction of the image width (0..1).
  void set_divider(double fraction);

  void zoom_in();
  void zoom_out();
  void zoom_fit();
  // Fits `area` (image pixels) with a margin of a fifth of its size around it.
  void zoom_to(const QRectF& area);
  double zoom() const;

 signals:
  // A click inside a face box (the topmost one under the pointer).
  void face_clicked(int index);

 protected:
  void wheelEvent(QWheelEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;
  void drawBackground(QPainter* painter, const QRectF& rect) override;
  void drawForeground(QPainter* painter, const QRectF& rect) override;

 private:
  void scale_by(double factor);
  bool smooth() const;
  bool near_divider(const QPoint& view_pos) const;

  QImage original_, edited_;
  QVector<FaceOverlay> faces_;
  int selected_ = -1;
  bool overlay_ = false, showing_original_ = false, split_ = false;
  bool fit_ = true, dragging_divider_ = false;
  double divider_ = 0.5;  // fraction of the image width
};

}  // namespace emotune::studio
