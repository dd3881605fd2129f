#include "skeleton_view.h"

#include <QGuiApplication>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLWidget>
#include <QPainter>
#include <QVBoxLayout>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>

namespace emotune::studio {

namespace {

constexpr double kClipSpacing = 1.5;  // metres between side-by-side skeletons
constexpr int kTrajectorySpheres = 90;
constexpr double kHalfFov = 20.0 * M_PI / 180;  // vertical
constexpr double kDefaultYaw = 30, kDefaultPitch = 18;
constexpr double kMinDistance = 0.5, kMaxDistance = 60;
// The clips fill at most this fraction of the view's half width and height: room for the
// labels above the skeletons and the speed legend.
constexpr double kFill = 0.82;

// The camera's unit vectors: `back` from the target towards the eye, `right`, `up`.
struct CameraBasis {
  QVector3D back, right, up;
};
CameraBasis camera_basis(double yaw_degrees, double pitch_degrees) {
  const double yaw = yaw_degrees * M_PI / 180, pitch = pitch_degrees * M_PI / 180;
  CameraBasis b;
  b.back = QVector3D(float(std::cos(pitch) * std::sin(yaw)), float(std::sin(pitch)), float(std::cos(pitch) * std::cos(yaw)));
  b.right = QVector3D::crossProduct(-b.back, QVector3D(0, 1, 0)).normalized();
  b.up = QVector3D::crossProduct(b.right, -b.back);
  return b;
}

// Blue (slow) -> cyan -> yellow -> red (fast), as the paper's speed colouring.
QColor speed_colour(double t) {
  t = std::clamp(t, 0.0, 1.0);
  const QColor stops[] = {QColor(40, 60, 220), QColor(30, 200, 230), QColor(250, 220, 40), QColor(230, 40, 30)};
  const double x = t * 3.0;
  const int i = std::min(2, int(x));
  const double f = x - i;
  auto mix = [f](int a, int b) { return int(a + (b - a) * f); };
  return QColor(mix(stops[i].red(), stops[i + 1].red()), mix(stops[i].green(), stops[i + 1].green()),
                mix(stops[i].blue(), stops[i + 1].blue()));
}

// One thing to draw, sorted far to near.
struct Primitive {
  double depth;
  bool sphere;
  QPointF a, b;
  double radius;
  QColor colour;
};

// The two surfaces only forward their paint to the view; mouse events go through to it.
class GlSurface : public QOpenGLWidget {
 public:
  explicit GlSurface(SkeletonView* view) : QOpenGLWidget(view), view_(view) {
    QSurfaceFormat format = QSurfaceFormat::defaultFormat();
    format.setSamples(4);
    setFormat(format);
  }

 protected:
  // QPainter only, no fixed-function GL: it runs on any context Qt gets (Mesa llvmpipe
  // under Xvfb included).
  void paintGL() override {
    QPainter painter(this);
    view_->paint(painter);
  }

 private:
  SkeletonView* view_;
};

class RasterSurface : public QWidget {
 public:
  explicit RasterSurface(SkeletonView* view) : QWidget(view), view_(view) {}

 protected:
  void paintEvent(QPaintEvent*) override {
    QPainter painter(this);
    view_->paint(painter);
  }

 private:
  SkeletonView* view_;
};

// Qt decides whether a QOpenGLWidget can be composited with a platform capability it
// does not make public; what it does make public is whether a context can be created.
// The offscreen and minimal platforms create one (through GLX when a display is near) but
// cannot composite the widget, so they draw raster. EMOTUNE_STUDIO_OPENGL=0 forces raster
// (remote displays whose GL is broken).
bool opengl_widget_works() {
  if (qEnvironmentVariable("EMOTUNE_STUDIO_OPENGL") == QLatin1String("0")) return false;
  const QString platform = QGuiApplication::platformName();
  if (platform == QLatin1String("offscreen") || platform == QLatin1String("minimal")) return false;
  QOpenGLContext context;
  return context.create();
}

}  // namespace

SkeletonView::SkeletonView(QWidget* parent) : QWidget(parent), uses_opengl_(opengl_widget_works()) {
  if (uses_opengl_)
    surface_ = new GlSurface(this);
  else
    surface_ = new RasterSurface(this);
  surface_->setAttribute(Qt::WA_TransparentForMouseEvents);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(surface_);
  setMinimumSize(320, 240);
  setFocusPolicy(Qt::StrongFocus);
}

QImage SkeletonView::rendered() const {
  if (uses_opengl_) return static_cast<GlSurface*>(surface_)->grabFramebuffer();
  return surface_->grab().toImage();
}

void SkeletonView::repaint_scene() { surface_->update(); }

void SkeletonView::set_clips(std::vector<SkeletonClip> clips) {
  const bool was_empty = clips_.empty();
  clips_ = std::move(clips);
  if (was_empty) yaw_ = kDefaultYaw, pitch_ = kDefaultPitch;
  hand_speeds_.clear();
  std::vector<double> all;
  for (const SkeletonClip& clip : clips_) {
    for (int joint : {clip.left_hand, clip.right_hand}) {
      hand_speeds_.push_back(joint_speeds(clip, joint));
      all.insert(all.end(), hand_speeds_.back().begin(), hand_speeds_.back().end());
    }
  }
  // The colour scale tops out at the 98th percentile over all shown clips (one scale, so
  // strengths compare), so that a few spikes do not turn everything else blue.
  max_speed_ = 1e-6;
  if (!all.empty()) {
    auto top = all.begin() + std::ptrdiff_t(0.98 * double(all.size() - 1));
    std::nth_element(all.begin(), top, all.end());
    max_speed_ = std::max(max_speed_, *top);
  }
  if (was_empty || auto_frame_) frame_clips();
  repaint_scene();
}

void SkeletonView::set_time(double seconds) {
  time_ = std::max(0.0, seconds);
  repaint_scene();
}

void SkeletonView::set_trajectories_visible(bool visible) {
  trajectories_ = visible;
  repaint_scene();
}

void SkeletonView::set_camera(double yaw, double pitch, double distance) {
  yaw_ = yaw;
  pitch_ = std::clamp(pitch, -5.0, 89.0);
  distance_ = std::clamp(distance, kMinDistance, kMaxDistance);
  repaint_scene();
  emit view_changed();
}

void SkeletonView::set_target(const QVector3D& target) {
  target_ = target;
  repaint_scene();
  emit view_changed();
}

void SkeletonView::frame_clips() {
  QVector3D lo(1e9f, 1e9f, 1e9f), hi(-1e9f, -1e9f, -1e9f);
  for (size_t c = 0; c < clips_.size(); ++c) {
    for (const auto& frame : clips_[c].frames) {
      for (const QVector3D& p : frame) {
        const QVector3D q = p + clip_offset(c);
        lo = QVector3D(std::min(lo.x(), q.x()), std::min(lo.y(), q.y()), std::min(lo.z(), q.z()));
        hi = QVector3D(std::max(hi.x(), q.x()), std::max(hi.y(), q.y()), std::max(hi.z(), q.z()));
      }
    }
  }
  if (lo.x() > hi.x()) lo = hi = QVector3D(0, 1, 0);
  const QVector3D centre = (lo + hi) / 2;
  // The nearest distance at which every point is inside kFill of the view: a point at
  // (x, y) across and z towards the camera from the centre needs distance >= z + |x| /
  // (kFill tan(half fov)) in each direction.
  const CameraBasis b = camera_basis(yaw_, pitch_);
  const double tan_v = kFill * std::tan(kHalfFov), tan_h = tan_v * double(width()) / std::max(1, height());
  double distance = kMinDistance;
  for (size_t c = 0; c < clips_.size(); ++c) {
    for (const auto& frame : clips_[c].frames) {
      for (const QVector3D& p : frame) {
        const QVector3D rel = p + clip_offset(c) - centre;
        const double z = QVector3D::dotProduct(rel, b.back);
        distance = std::max({distance, z + std::abs(QVector3D::dotProduct(rel, b.right)) / tan_h,
                             z + std::abs(QVector3D::dotProduct(rel, b.up)) / tan_v});
      }
    }
  }
  target_ = centre;
  set_camera(yaw_, pitch_, distance);
}

void SkeletonView::reset_view() {
  yaw_ = kDefaultYaw;
  pitch_ = kDefaultPitch;
  auto_frame_ = true;
  frame_clips();
}

QVector3D SkeletonView::clip_offset(size_t clip) const {
  // Side by side along X, centred on the origin.
  const double shift = (double(clip) - (double(clips_.size()) - 1) / 2) * kClipSpacing;
  return QVector3D(float(shift), 0, 0);
}

QVector3D SkeletonView::eye() const { return target_ + float(distance_) * camera_basis(yaw_, pitch_).back; }

QMatrix4x4 SkeletonView::view_projection() const {
  QMatrix4x4 projection, view;
  projection.perspective(float(2 * kHalfFov * 180 / M_PI), float(width()) / std::max(1, height()), 0.05f, 200.0f);
  view.lookAt(eye(), target_, QVector3D(0, 1, 0));
  return projection * view;
}

bool SkeletonView::to_screen(const QVector3D& p, QPointF* screen) const {
  const QVector4D c = view_projection() * QVector4D(p, 1);
  if (c.w() <= 0.05f) return false;
  *screen = QPointF(width() / 2.0 * (1 + c.x() / c.w()), height() / 2.0 * (1 - c.y() / c.w()));
  return true;
}

void SkeletonView::zoom_at(const QPointF& at, double factor) {
  factor = std::clamp(distance_ * factor, kMinDistance, kMaxDistance) / distance_;
  // The point under the pointer on the plane through the target facing the camera stays
  // under the pointer: eye and target move towards it by the same factor.
  const CameraBasis b = camera_basis(yaw_, pitch_);
  const double tan_v = std::tan(kHalfFov), tan_h = tan_v * double(width()) / std::max(1, height());
  const double x = 2 * at.x() / std::max(1, width()) - 1, y = 1 - 2 * at.y() / std::max(1, height());
  const QVector3D ray = -b.back + float(x * tan_h) * b.right + float(y * tan_v) * b.up;
  const QVector3D under = eye() + float(distance_) * ray;
  auto_frame_ = false;
  target_ = under + (target_ - under) * float(factor);
  set_camera(yaw_, pitch_, distance_ * factor);
}

void SkeletonView::pan_by(const QPoint& pixels) {
  const CameraBasis b = camera_basis(yaw_, pitch_);
  const double metres_per_pixel = 2 * distance_ * std::tan(kHalfFov) / std::max(1, height());
  auto_frame_ = false;
  set_target(target_ - float(pixels.x() * metres_per_pixel) * b.right + float(pixels.y() * metres_per_pixel) * b.up);
}

void SkeletonView::paint(QPainter& painter) const {
  painter.setRenderHint(QPainter::Antialiasing);
  painter.fillRect(rect(), QColor(28, 30, 36));
  const QMatrix4x4 mvp = view_projection();
  const double half_w = width() / 2.0, half_h = height() / 2.0;
  const double focal = half_h / std::tan(kHalfFov);
  // World point -> screen point and depth (clip w); false when behind the camera.
  auto project = [&](const QVector3D& p, QPointF* screen, double* depth) {
    const QVector4D c = mvp * QVector4D(p, 1);
    if (c.w() <= 0.05f) return false;
    *screen = QPointF(half_w * (1 + c.x() / c.w()), half_h * (1 - c.y() / c.w()));
    *depth = c.w();
    return true;
  };

  // Floor grid, 0.5 m squares, always behind the figures.
  painter.setPen(QPen(QColor(70, 74, 86), 1));
  const float extent = 6.0f;
  for (float v = -extent; v <= extent + 1e-3f; v += 0.5f) {
    for (const auto& [a, b] : {std::pair{QVector3D(v, 0, -extent), QVector3D(v, 0, extent)},
                               std::pair{QVector3D(-extent, 0, v), QVector3D(extent, 0, v)}}) {
      QPointF sa, sb;
      double da, db;
      const QVector3D ca = a + QVector3D(target_.x(), 0, target_.z()), cb = b + QVector3D(target_.x(), 0, target_.z());
      if (project(ca, &sa, &da) && project(cb, &sb, &db)) painter.drawLine(sa, sb);
    }
  }

  std::vector<Primitive> primitives;
  auto add_sphere = [&](const QVector3D& p, double radius, const QColor& colour) {
    QPointF s;
    double d;
    if (project(p, &s, &d)) primitives.push_back({d, true, s, s, radius * focal / d, colour});
  };
  for (size_t c = 0; c < clips_.size(); ++c) {
    const SkeletonClip& clip = clips_[c];
    if (clip.frames.empty()) continue;
    const QVector3D offset = clip_offset(c);
    const auto& pose = clip.frames[clip.frame_at(time_)];
    std::vector<bool> in_bone(pose.size(), false);  // joints without bones are not drawn
    for (size_t j = 0; j < pose.size() && j < clip.parents.size(); ++j)
      if (clip.parents[j] >= 0) in_bone[j] = in_bone[clip.parents[j]] = true;
    for (size_t j = 0; j < pose.size() && j < clip.parents.size(); ++j) {
      if (in_bone[j]) add_sphere(pose[j] + offset, 0.025, QColor(230, 230, 235));
      if (clip.parents[j] < 0) continue;
      QPointF sa, sb;
      double da, db;
      if (project(pose[j] + offset, &sa, &da) && project(pose[clip.parents[j]] + offset, &sb, &db))
        primitives.push_back({(da + db) / 2, false, sa, sb, 0.03 * focal / ((da + db) / 2), QColor(200, 205, 215)});
    }
    if (!trajectories_) continue;
    const int step = std::max(1, clip.frame_count() / kTrajectorySpheres);
    for (int side = 0; side < 2; ++side) {
      const int joint = side == 0 ? clip.left_hand : clip.right_hand;
      const auto& speeds = hand_speeds_[2 * c + side];
      if (joint < 0 || speeds.empty()) continue;
      for (int f = 0; f < clip.frame_count(); f += step)
        add_sphere(clip.frames[f][joint] + offset, 0.022, speed_colour(speeds[f] / max_speed_));
    }
  }
  std::sort(primitives.begin(), primitives.end(), [](const Primitive& x, const Primitive& y) { return x.depth > y.depth; });
  for (const Primitive& p : primitives) {
    if (p.sphere) {
      // Shaded disc: a radial gradient lit from the upper left reads as a sphere.
      QRadialGradient shade(p.a - QPointF(p.radius / 3, p.radius / 3), p.radius * 1.3);
      shade.setColorAt(0, p.colour.lighter(160));
      shade.setColorAt(1, p.colour.darker(170));
      painter.setPen(Qt::NoPen);
      painter.setBrush(shade);
      painter.drawEllipse(p.a, p.radius, p.radius);
    } else {
      painter.setPen(QPen(p.colour, std::max(1.5, p.radius), Qt::SolidLine, Qt::RoundCap));
      painter.drawLine(p.a, p.b);
    }
  }

  // Labels over each skeleton and the speed legend.
  painter.setPen(Qt::white);
  for (size_t c = 0; c < clips_.size(); ++c) {
    if (clips_[c].frames.empty()) continue;
    QPointF s;
    double d;
    const auto& pose = clips_[c].frames[clips_[c].frame_at(time_)];
    float head = 0;
    for (const QVector3D& p : pose) head = std::max(head, p.y());
    const QVector3D& root = pose[clips_[c].root];
    const QVector3D top = QVector3D(root.x(), head + 0.15f, root.z()) + clip_offset(c);  // above the figure
    if (project(top, &s, &d)) painter.drawText(QRectF(s.x() - 100, s.y() - 20, 200, 20), Qt::AlignHCenter | Qt::AlignBottom, clips_[c].label);
  }
  if (trajectories_ && !clips_.empty()) {
    const QRectF bar(width() - 190, height() - 30, 150, 10);
    QLinearGradient legend(bar.topLeft(), bar.topRight());
    for (int i = 0; i <= 10; ++i) legend.setColorAt(i / 10.0, speed_colour(i / 10.0));
    painter.fillRect(bar, legend);
    painter.drawText(QRectF(bar.left() - 110, bar.top() - 4, 104, 18), Qt::AlignRight, tr("hand speed"));
    painter.drawText(QRectF(bar.left(), bar.bottom() + 1, 40, 16), Qt::AlignLeft, QStringLiteral("0"));
    painter.drawText(QRectF(bar.right() - 80, bar.bottom() + 1, 80, 16), Qt::AlignRight,
                     tr("≥ %1 m/s").arg(max_speed_, 0, 'f', 1));
  }
}

void SkeletonView::mousePressEvent(QMouseEvent* event) { last_mouse_ = event->position().toPoint(); }

void SkeletonView::mouseMoveEvent(QMouseEvent* event) {
  const QPoint delta = event->position().toPoint() - last_mouse_;
  last_mouse_ = event->position().toPoint();
  const bool pan = (event->buttons() & (Qt::RightButton | Qt::MiddleButton)) ||
                   ((event->buttons() & Qt::LeftButton) && (event->modifiers() & Qt::ShiftModifier));
  if (pan)
    pan_by(delta);
  else if (event->buttons() & Qt::LeftButton)
    set_camera(yaw_ - delta.x() * 0.4, pitch_ + delta.y() * 0.3, distance_);
}

void SkeletonView::resizeEvent(QResizeEvent* event) {
  QWidget::resizeEvent(event);
  if (auto_frame_ && !clips_.empty()) frame_clips();
}

void SkeletonView::mouseDoubleClickEvent(QMouseEvent* event) {
  if (event->button() == Qt::LeftButton) reset_view();
}

void SkeletonView::wheelEvent(QWheelEvent* event) {
  zoom_at(event->position(), std::pow(0.9, event->angleDelta().y() / 120.0));
  event->accept();
}

}  // namespace emotune::studio
