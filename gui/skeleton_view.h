#pragma once
// 3D view of one or more skeleton clips side by side: floor grid, bones, joints, and the
// hand trajectories as spheres coloured by speed (the paper's Figures 9-11).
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

  // Shows these clips left to right, 1.5 m apart or more; resets the camera when the set
  // of clips changes from empty.
  void set_clips(std::vector<SkeletonClip> clips);
  const std::vector<SkeletonClip>& clips() const { return clips_; }
  // The time shown, in seconds from the start; each clip shows its frame at that time,
  // its last frame once it has ended.
  void set_time(double seconds);
  double time() const { return time_; }
  void set_trajectories_visible(bool visible);
  // Orbit camera: yaw and pitch in degrees, distance in metres from the clips' centre.
  void set_camera(double yaw, double pitch, double distance);
  void reset_camera();

 protected:
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;

 private:
  QMatrix4x4 view_projection() const;
  QVector3D clip_offset(size_t clip) const;
  void repaint_scene();

  QWidget* surface_;
  bool uses_opengl_;

  std::vector<SkeletonClip> clips_;
  std::vector<std::vector<double>> hand_speeds_;  // per clip: left speeds, right speeds
  double max_speed_ = 1.0;
  double time_ = 0.0;
  bool trajectories_ = true;
  double yaw_ = 30, pitch_ = 15, distance_ = 5;
  QVector3D target_;
  QPoint last_mouse_;
};

}  // namespace emotune::studio
