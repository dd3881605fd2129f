#pragma once
// The Motion tab: pick an action and an emotion model, set a strength (and optionally a
// second one to compare side by side), play the synthesized motion in 3D, export it.
#include <QElapsedTimer>
#include <QFutureWatcher>
#include <QTimer>
#include <QWidget>
#include <memory>

#include "emotune/motion/motion.h"
#include "skeleton_clip.h"

class QAction;
class QCheckBox;
class QComboBox;
class QLabel;
class QPushButton;
class QSlider;

namespace emotune::motion {
class MotionLibrary;
}

namespace emotune::studio {

class LatestOnlyRunner;
class MessageBar;
class SkeletonView;
class StrengthControl;

// The clip Studio draws for a motion: positions in metres, hands found by joint name.
SkeletonClip skeleton_clip(const motion::Motion& motion, const QString& label);

class MotionTab : public QWidget {
  Q_OBJECT
 public:
  explicit MotionTab(QWidget* parent = nullptr);
  ~MotionTab() override;

  // Loads the shipped motion models off the UI thread; library_loaded() follows.
  void start_loading();
  bool is_loaded() const { return library_ != nullptr; }
  bool loading_finished() const { return loading_finished_; }  // loaded or failed

  void set_action(const QString& action);
  void set_emotion(const QString& emotion);
  void set_strength(double strength);
  void set_compare(bool on, double strength);
  // The strengths the sliders allow: the chosen model's training strengths (beyond them
  // synthesis holds the poses at the nearest end, so the label would promise more than
  // plays), rounded inward to the slider's 0.05 steps.
  double minimum_strength() const;
  double maximum_strength() const;
  StrengthControl* strength_control() const { return strength_; }
  // Playback: frame index of the (first) motion shown.
  void play(bool on);
  void toggle_play();  // P
  QAction* play_action() const { return play_action_; }
  QPushButton* play_button() const { return play_; }
  QPushButton* reset_view_button() const { return reset_view_; }
  QSlider* scrubber() const { return scrubber_; }
  QComboBox* action_box() const { return action_; }
  bool playing() const { return timer_.isActive(); }
  void step(int frames);
  int frame() const;
  int frame_count() const;
  // Writes the (first) motion shown: .bvh or .csv by extension. False with a message on failure.
  bool export_to(const QString& file);

  SkeletonView* view() const { return view_; }
  // "Hands 1.84 m/s; the takes: normal 1.02, active 2.31 m/s": the synthesized motion's
  // mean hand speed at the (first) strength beside the class means the model aims at.
  QString hand_speed_text() const;
  QString message() const;
  bool synthesis_busy() const;

 signals:
  void library_loaded();
  void motions_updated();  // new motions are on screen

 private:
  void fill_emotions();
  void on_model_chosen();  // a new action or emotion: its range, framing, settings
  void resynthesize();
  void show_motions(std::vector<motion::Motion> motions, std::vector<SkeletonClip> clips, const QString& hand_speed);
  void set_frame(int frame);
  void tick();

  struct Loaded;
  QFutureWatcher<std::shared_ptr<Loaded>> loader_;
  std::shared_ptr<const motion::MotionLibrary> library_;
  LatestOnlyRunner* synthesizer_;
  std::vector<motion::Motion> motions_;

  QComboBox *action_, *emotion_, *speed_;
  QSlider* scrubber_;
  StrengthControl *strength_, *compare_strength_;
  QCheckBox *compare_, *loop_, *trajectories_;
  QPushButton *play_, *export_, *reset_view_;
  QAction* play_action_;
  MessageBar* message_;
  QLabel *frame_label_, *range_label_, *hand_speed_label_;
  SkeletonView* view_;
  QTimer timer_;
  QElapsedTimer clock_;
  double time_ = 0.0;
  bool loading_finished_ = false;

 protected:
  void showEvent(QShowEvent* event) override;
  void hideEvent(QHideEvent* event) override;
};

}  // namespace emotune::studio
