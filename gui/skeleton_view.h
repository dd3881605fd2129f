#pragma once
// 3D view of one or more skeleton clips side by side: floor grid, bones, joints, and the
// hand trajectories as spheres coloured by speed (the paper's Figures 9-11). Drag to orbit,
// right- or middle-drag (or Shift+drag) to pan, wheel to zoom about the pointer,
// double-click to reset the view.
#include <QImage>
#include <QMatrix4x4>
#include <QPoint>
#include <QWidget>
#include <vector>

#include "skeleton_clip.h"

namespace emotune::studio {

// The scene is drawn with QPainter on a surface that fills the view: an OpenGL widget
// (multisampled) where Qt can show one, a plain widget where it cannot (Qt's offscreen
// platform, X servers without GLX, or EMOTUNE_STUDIO_OPENGL=0), because a QOpenGLWidget
// there draws nothing or, on Qt 6.4's offscreen platform, crashes the application.
class SkeletonView : public QWidget {
  Q_OBJECT
 public:
  explicit SkeletonView(QWidget* parent = nullptr);

  bool uses_opengl() const { return uses_opengl_; }
  // What the view shows now, drawn into an image of its size.
  QImage rendered() const;
  // Draws the scene into `painter`, whose device has the view's size.
  void paint(QPainter& painter) const;

  // Shows these clips left to right, 1.5 m apart; frames them (frame_clips) unless the
  // user has zoomed or panned since the view was last reset.
  void set_clips(std::vector<SkeletonClip> clips);
  const std::vector<SkeletonClip>& clips() const { return clips_; }
  // The time shown, in seconds from the start; each clip shows its frame at that time,
  // its last frame once it has ended.
  void set_time(double seconds);
  double time() const { return time_; }
  void set_trajectories_visible(bool visible);
  // Orbit camera: yaw and pitch in degrees, distance in metres from `target`.
  void set_camera(double yaw, double pitch, double distance);
  void set_target(const QVector3D& target);
  QVector3D target() const { return target_; }
  double distance() const { return distance_; }
  // Keeps the camera's direction and moves it so that every joint of every clip, over
  // all their frames (the hand paths included), is in view with a margin.
  void frame_clips();
  // The default direction, framed; set_clips frames again from now on ("Reset view").
  void reset_view();
  // Whether set_clips frames the clips: true until the user zooms or pans.
  bool auto_framing() const { return auto_frame_; }
  void set_auto_framing(bool on) { auto_frame_ = on; }

  // Where the world point `p` (metres) is drawn, in view pixels; false behind the camera.
  bool to_screen(const QVector3D& p, QPointF* screen) const;
  // Where clip `clip`'s joints are shifted to stand beside the others.
  QVector3D clip_offset(size_t clip) const;

 signals:
  void view_changed();  // the camera moved (orbit, zoom, pan, reset)

 protected:
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseDoubleClickEvent(QMouseEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;

 private:
  QMatrix4x4 view_projection() const;
  QVector3D eye() const;
  void repaint_scene();
  // Zooms by `factor` (< 1 closer) about the point under view pixel `at`.
  void zoom_at(const QPointF& at, double factor);
  void pan_by(const QPoint& pixels);

  QWidget* surface_;
  bool uses_opengl_;

  std::vector<SkeletonClip> clips_;
  std::vector<std::vector<double>> hand_speeds_;  // per clip: left speeds, right speeds
  double max_speed_ = 1.0;
  double time_ = 0.0;
  bool trajectories_ = true;
  double yaw_ = 30, pitch_ = 18, distance_ = 5;
  bool auto_frame_ = true;
  QVector3D target_;
  QPoint last_mouse_;
};

}  // namespace emotune::studio
