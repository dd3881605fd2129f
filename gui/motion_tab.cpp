#include "motion_tab.h"

#include <QAction>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSettings>
#include <QSlider>
#include <QVBoxLayout>
#include <QtConcurrent>
#include <cmath>

#include "emotune/motion/emotion_scale.h"
#include "emotune/motion/motion_library.h"
#include "emotune/motion/motion_metrics.h"
#include "latest_only_runner.h"
#include "message_bar.h"
#include "skeleton_view.h"
#include "strength_control.h"

namespace emotune::studio {

namespace {

// Index of the left or right hand (or wrist) joint by name, -1 if none looks like one.
int find_hand(const std::vector<std::string>& names, bool left) {
  for (const char* part : {"hand", "wrist"}) {
    for (size_t j = 0; j < names.size(); ++j) {
      const QString n = QString::fromStdString(names[j]).toLower();
      if (!n.contains(QLatin1String(part))) continue;
      const bool is_left = n.startsWith('l') || n.contains("left") || n.endsWith("_l") || n.endsWith(".l");
      const bool is_right = n.startsWith('r') || n.contains("right") || n.endsWith("_r") || n.endsWith(".r");
      if (left ? (is_left && !is_right) : (is_right && !is_left)) return int(j);
    }
  }
  return -1;
}

double clip_fps(const std::vector<SkeletonClip>& clips) { return clips.empty() ? 30.0 : clips.front().fps; }

}  // namespace

SkeletonClip skeleton_clip(const motion::Motion& motion, const QString& label) {
  SkeletonClip clip;
  clip.label = label;
  clip.fps = motion.frame_rate;
  clip.parents = motion.skeleton.parents();
  // A BVH "reference" root stays on the floor while the hips move: no bone to it.
  const std::vector<bool> rigid = motion::rigid_bones(motion);
  for (size_t j = 0; j < clip.parents.size(); ++j)
    if (clip.parents[j] >= 0 && !rigid[j]) clip.parents[j] = -1;
  clip.root = motion::moving_root(motion);
  const auto names = motion.skeleton.names();
  clip.left_hand = find_hand(names, true);
  clip.right_hand = find_hand(names, false);
  clip.frames.resize(motion.frame_count());
  for (int f = 0; f < motion.frame_count(); ++f) {
    clip.frames[f].resize(motion.joint_count());
    for (int j = 0; j < motion.joint_count(); ++j) {
      const Eigen::Vector3d p = motion.position(f, j) * motion.metres_per_unit;
      clip.frames[f][j] = QVector3D(float(p.x()), float(p.y()), float(p.z()));
    }
  }
  return clip;
}

struct MotionTab::Loaded {
  std::shared_ptr<const motion::MotionLibrary> library;
  QString directory, error;
};

MotionTab::MotionTab(QWidget* parent) : QWidget(parent) {
  synthesizer_ = new LatestOnlyRunner(this);
  view_ = new SkeletonView(this);
  message_ = new MessageBar(view_);
  QSettings settings;

  action_ = new QComboBox(this);
  emotion_ = new QComboBox(this);
  strength_ = new StrengthControl(motion::kMinStrength, motion::kMaxStrength, 0.05, 2, 0.05, this);
  strength_->set_value(settings.value("motion/strength", 1.0).toDouble());
  strength_->setToolTip(tr("0 = the neutral takes, 1 = the strongest style the model was trained on"));
  range_label_ = new QLabel(this);
  range_label_->setToolTip(tr("The strengths this model was trained on; beyond them it would only hold the motion at the nearest end"));
  hand_speed_label_ = new QLabel(this);
  hand_speed_label_->setObjectName("handSpeedLabel");
  hand_speed_label_->setWordWrap(true);  // the class means do not fit the panel's width on one line
  hand_speed_label_->setToolTip(tr("Mean hand speed of the motion at the first strength, and of the training takes of "
                                   "the neutral and the strongest class"));
  compare_ = new QCheckBox(tr("Compare with a second strength"), this);
  compare_strength_ = new StrengthControl(motion::kMinStrength, motion::kMaxStrength, 0.05, 2, 0.05, this);
  compare_strength_->set_value(settings.value("motion/compare_strength", 0.0).toDouble());
  compare_strength_->setEnabled(false);
  trajectories_ = new QCheckBox(tr("Hand trajectories"), this);
  trajectories_->setChecked(settings.value("motion/trajectories", true).toBool());
  view_->set_trajectories_visible(trajectories_->isChecked());
  trajectories_->setToolTip(tr("Left and right hand paths as spheres coloured by speed (blue slow, red fast)"));
  export_ = new QPushButton(tr("Export…"), this);
  export_->setToolTip(tr("Write the motion at the first strength as BVH (rotations) or CSV (joint positions)"));
  reset_view_ = new QPushButton(tr("Reset View"), this);
  reset_view_->setToolTip(tr("Frame both skeletons from the default direction (or double-click the view)"));

  play_ = new QPushButton(tr("Play"), this);
  play_->setToolTip(tr("Play / pause (P)"));
  // The shortcut is an action of its own: a button's shortcut is reset by setText
  // (Play/Pause), so P on the button worked only once.
  play_action_ = new QAction(tr("Play / Pause"), this);
  play_action_->setShortcut(Qt::Key_P);
  play_action_->setEnabled(false);  // while the tab is shown (showEvent)
  addAction(play_action_);
  auto* back = new QPushButton(QStringLiteral("◀"), this);
  auto* forward = new QPushButton(QStringLiteral("▶"), this);
  back->setToolTip(tr("Previous frame (Left)"));
  forward->setToolTip(tr("Next frame (Right)"));
  back->setShortcut(Qt::Key_Left);
  forward->setShortcut(Qt::Key_Right);
  for (QPushButton* b : {back, forward}) b->setFixedWidth(36);
  scrubber_ = new QSlider(Qt::Horizontal, this);
  scrubber_->setMinimumWidth(160);
  scrubber_->setToolTip(tr("Frame"));
  frame_label_ = new QLabel(this);
  frame_label_->setMinimumWidth(frame_label_->fontMetrics().horizontalAdvance(QStringLiteral("0000 / 0000")));
  loop_ = new QCheckBox(tr("Loop"), this);
  loop_->setChecked(settings.value("motion/loop", true).toBool());
  speed_ = new QComboBox(this);
  for (double s : {0.25, 0.5, 1.0, 1.5, 2.0}) speed_->addItem(tr("%1×").arg(s), s);
  speed_->setCurrentIndex(std::max(0, speed_->findData(settings.value("motion/speed", 1.0).toDouble())));

  auto* form = new QFormLayout;
  form->addRow(tr("Action"), action_);
  form->addRow(tr("Emotion"), emotion_);
  form->addRow(tr("Strength"), strength_);
  form->addRow(QString(), range_label_);
  form->addRow(QString(), hand_speed_label_);
  form->addRow(compare_);
  form->addRow(tr("Second"), compare_strength_);
  auto* side = new QVBoxLayout;
  side->setContentsMargins(0, 0, 0, 0);
  side->addLayout(form);
  side->addWidget(trajectories_);
  side->addWidget(reset_view_);
  side->addWidget(export_);
  side->addStretch(1);
  auto* side_widget = new QWidget(this);
  side_widget->setLayout(side);
  side_widget->setMinimumWidth(240);
  side_widget->setMaximumWidth(340);

  // The transport spans the whole tab, so the scrubber keeps its width in small windows.
  auto* transport = new QHBoxLayout;
  transport->addWidget(play_);
  transport->addWidget(back);
  transport->addWidget(forward);
  transport->addWidget(scrubber_, 1);
  transport->addWidget(frame_label_);
  transport->addWidget(loop_);
  transport->addWidget(new QLabel(tr("Speed"), this));
  transport->addWidget(speed_);
  auto* body = new QHBoxLayout;
  body->addWidget(side_widget, 1);
  body->addWidget(view_, 3);
  auto* layout = new QVBoxLayout(this);
  layout->addLayout(body, 1);
  layout->addLayout(transport);

  for (QWidget* w : std::initializer_list<QWidget*>{action_, emotion_, strength_, compare_, export_, play_, scrubber_})
    w->setEnabled(false);
  connect(action_, &QComboBox::currentTextChanged, this, [this] { fill_emotions(); });
  connect(emotion_, &QComboBox::currentTextChanged, this, &MotionTab::on_model_chosen);
  connect(strength_, &StrengthControl::changed, this, &MotionTab::resynthesize);
  connect(compare_strength_, &StrengthControl::changed, this, &MotionTab::resynthesize);
  connect(compare_, &QCheckBox::toggled, this, [this](bool on) {
    QSettings().setValue("motion/compare", on);
    compare_strength_->setEnabled(on);
    view_->set_auto_framing(true);  // one skeleton or two: frame what is new
    resynthesize();
  });
  connect(trajectories_, &QCheckBox::toggled, view_, &SkeletonView::set_trajectories_visible);
  connect(trajectories_, &QCheckBox::toggled, this, [](bool on) { QSettings().setValue("motion/trajectories", on); });
  connect(loop_, &QCheckBox::toggled, this, [](bool on) { QSettings().setValue("motion/loop", on); });
  connect(speed_, &QComboBox::currentIndexChanged, this,
          [this] { QSettings().setValue("motion/speed", speed_->currentData().toDouble()); });
  connect(play_, &QPushButton::clicked, this, &MotionTab::toggle_play);
  connect(play_action_, &QAction::triggered, this, &MotionTab::toggle_play);
  connect(reset_view_, &QPushButton::clicked, view_, &SkeletonView::reset_view);
  connect(back, &QPushButton::clicked, this, [this] { step(-1); });
  connect(forward, &QPushButton::clicked, this, [this] { step(1); });
  connect(scrubber_, &QSlider::valueChanged, this, &MotionTab::set_frame);
  connect(export_, &QPushButton::clicked, this, [this] {
    QSettings settings;
    const QString folder = settings.value("motion/export_folder").toString();
    const QString name = QString("%1_%2_%3.bvh").arg(action_->currentText(), emotion_->currentText()).arg(strength_->value(), 0, 'f', 2);
    const QString chosen = QFileDialog::getSaveFileName(this, tr("Export motion"), folder.isEmpty() ? name : folder + "/" + name,
                                                        tr("BVH motion (*.bvh);;CSV joint positions (*.csv)"));
    if (chosen.isEmpty()) return;
    settings.setValue("motion/export_folder", QFileInfo(chosen).absolutePath());
    export_to(chosen);
  });

  timer_.setInterval(16);
  connect(&timer_, &QTimer::timeout, this, &MotionTab::tick);
  connect(&loader_, &QFutureWatcher<std::shared_ptr<Loaded>>::finished, this, [this] {
    const auto loaded = loader_.result();
    loading_finished_ = true;
    if (!loaded->library) {
      message_->show_error(tr("No motion models: %1").arg(loaded->error));
      emit library_loaded();
      return;
    }
    library_ = loaded->library;
    {
      const QSignalBlocker block(action_);
      for (const std::string& a : library_->actions()) action_->addItem(QString::fromStdString(a));
    }
    for (QWidget* w : std::initializer_list<QWidget*>{action_, emotion_, strength_, compare_, export_, play_, scrubber_})
      w->setEnabled(true);
    {
      const QSignalBlocker block(compare_);
      compare_->setChecked(QSettings().value("motion/compare", false).toBool());
      compare_strength_->setEnabled(compare_->isChecked());
    }
    const int saved = action_->findText(QSettings().value("motion/action", "walk").toString());
    const int walk = action_->findText("walk");
    {
      const QSignalBlocker block(action_);
      action_->setCurrentIndex(saved >= 0 ? saved : walk >= 0 ? walk : 0);
    }
    fill_emotions();
    emit library_loaded();
  });
}

MotionTab::~MotionTab() { loader_.waitForFinished(); }

void MotionTab::start_loading() {
  loader_.setFuture(QtConcurrent::run([] {
    auto loaded = std::make_shared<Loaded>();
    loaded->directory = QString::fromStdString(motion::MotionLibrary::default_directory());
    try {
      loaded->library = std::make_shared<const motion::MotionLibrary>(motion::MotionLibrary::load(loaded->directory.toStdString()));
    } catch (const std::exception& e) {
      loaded->error = QString::fromLocal8Bit(e.what());
    }
    return loaded;
  }));
}

void MotionTab::fill_emotions() {
  if (!library_) return;
  // The emotion shown stays when the new action has it; the first time, the remembered one.
  const QString previous =
      emotion_->currentText().isEmpty() ? QSettings().value("motion/emotion", "happiness").toString() : emotion_->currentText();
  {
    const QSignalBlocker block(emotion_);
    emotion_->clear();
    for (const std::string& e : library_->emotions(action_->currentText().toStdString()))
      emotion_->addItem(QString::fromStdString(e));
    const int keep = emotion_->findText(previous);
    emotion_->setCurrentIndex(keep >= 0 ? keep : 0);
  }
  on_model_chosen();
}

void MotionTab::on_model_chosen() {
  if (!library_ || action_->currentText().isEmpty() || emotion_->currentText().isEmpty()) return;
  QSettings settings;
  settings.setValue("motion/action", action_->currentText());
  settings.setValue("motion/emotion", emotion_->currentText());
  const motion::MotionModel& model = library_->model(action_->currentText().toStdString(), emotion_->currentText().toStdString());
  // The training strengths, within what synthesis accepts at all.
  const double min = std::max(motion::kMinStrength, model.min_training_strength);
  const double max = std::min(motion::kMaxStrength, model.max_training_strength);
  const auto [lo, hi] = strength_->set_range(min, max);
  compare_strength_->set_range(min, max);
  range_label_->setText(tr("trained %1 … %2").arg(lo, 0, 'f', 2).arg(hi, 0, 'f', 2));
  view_->set_auto_framing(true);  // another motion: frame it
  resynthesize();
}

void MotionTab::set_action(const QString& action) { action_->setCurrentText(action); }
void MotionTab::set_emotion(const QString& emotion) { emotion_->setCurrentText(emotion); }
void MotionTab::set_strength(double strength) {
  strength_->set_value(std::clamp(strength, minimum_strength(), maximum_strength()));
  resynthesize();
}
void MotionTab::set_compare(bool on, double strength) {
  compare_strength_->set_value(std::clamp(strength, minimum_strength(), maximum_strength()));
  if (compare_->isChecked() == on)
    resynthesize();
  else
    compare_->setChecked(on);
}
double MotionTab::minimum_strength() const { return strength_->minimum(); }
double MotionTab::maximum_strength() const { return strength_->maximum(); }

namespace {
// The hand-speed line: the motion's mean hand speed and the model's class means (which a
// model file before version 7 lacks); empty for a skeleton without hands.
QString hand_speed_line(const motion::Motion& synthesized, const motion::MotionModel& model) {
  const double speed = motion::motion_metrics(synthesized).group_speed(motion::JointGroup::Hands);
  if (std::isnan(speed)) return {};
  QString line = QCoreApplication::translate("MotionTab", "Hands %1 m/s").arg(speed, 0, 'f', 2);
  const motion::EmotionScale* scale = motion::find_emotion_scale(model.emotion);
  if (scale && model.neutral_hand_speed > 0 && model.strongest_hand_speed > 0)
    line += QCoreApplication::translate("MotionTab", "; the takes: %1 %2, %3 %4 m/s")
                .arg(QString::fromStdString(scale->neutral))
                .arg(model.neutral_hand_speed, 0, 'f', 2)
                .arg(QString::fromStdString(scale->strongest()))
                .arg(model.strongest_hand_speed, 0, 'f', 2);
  return line;
}
}  // namespace

void MotionTab::resynthesize() {
  if (!library_ || action_->currentText().isEmpty() || emotion_->currentText().isEmpty()) return;
  const std::string action = action_->currentText().toStdString(), emotion = emotion_->currentText().toStdString();
  std::vector<double> strengths = {strength_->value()};
  if (compare_->isChecked()) strengths.push_back(compare_strength_->value());
  QSettings settings;  // in memory; written out by Qt later, so a drag costs nothing here
  settings.setValue("motion/strength", strength_->value());
  settings.setValue("motion/compare_strength", compare_strength_->value());
  auto library = library_;
  synthesizer_->request([this, library, action, emotion, strengths]() -> std::function<void()> {
    std::vector<motion::Motion> motions;
    std::vector<SkeletonClip> clips;
    QString error, hand_speed;
    try {
      for (double s : strengths) {
        motions.push_back(library->synthesize(action, emotion, s));
        clips.push_back(skeleton_clip(motions.back(), tr("%1 %2").arg(QString::fromStdString(emotion)).arg(s, 0, 'f', 2)));
      }
      hand_speed = hand_speed_line(motions.front(), library->model(action, emotion));
    } catch (const std::exception& e) {
      error = QString::fromLocal8Bit(e.what());
    }
    return [this, motions = std::move(motions), clips = std::move(clips), error, hand_speed]() mutable {
      if (!error.isEmpty()) {
        message_->show_error(tr("Could not synthesize: %1").arg(error));
        return;
      }
      show_motions(std::move(motions), std::move(clips), hand_speed);
    };
  });
}

void MotionTab::show_motions(std::vector<motion::Motion> motions, std::vector<SkeletonClip> clips,
                             const QString& hand_speed) {
  message_->clear();  // what it said (a failed synthesis, an export) is about an earlier motion
  hand_speed_label_->setText(hand_speed);
  motions_ = std::move(motions);
  view_->set_clips(std::move(clips));
  {
    const QSignalBlocker block(scrubber_);
    scrubber_->setRange(0, std::max(0, frame_count() - 1));
  }
  set_frame(std::min(frame(), frame_count() - 1));
  emit motions_updated();
}

int MotionTab::frame_count() const {
  int count = 0;
  for (const SkeletonClip& c : view_->clips()) count = std::max(count, c.frame_count());
  return count;
}

int MotionTab::frame() const { return int(std::lround(time_ * clip_fps(view_->clips()))); }

void MotionTab::set_frame(int frame) {
  const int last = std::max(0, frame_count() - 1);
  frame = std::clamp(frame, 0, last);
  time_ = frame / clip_fps(view_->clips());
  view_->set_time(time_);
  {
    const QSignalBlocker block(scrubber_);
    scrubber_->setValue(frame);
  }
  frame_label_->setText(tr("%1 / %2").arg(frame + 1).arg(last + 1));
}

void MotionTab::step(int frames) {
  play(false);
  set_frame(frame() + frames);
}

void MotionTab::toggle_play() { play(!playing()); }

void MotionTab::play(bool on) {
  play_->setText(on && frame_count() > 1 ? tr("Pause") : tr("Play"));
  if (on && frame_count() > 1) {
    if (frame() >= frame_count() - 1) set_frame(0);
    clock_.start();
    timer_.start();
  } else {
    timer_.stop();
  }
}

void MotionTab::tick() {
  const double fps = clip_fps(view_->clips());
  const double duration = (frame_count() - 1) / fps;
  time_ += clock_.restart() / 1000.0 * speed_->currentData().toDouble();
  if (time_ > duration) {
    if (loop_->isChecked()) {
      time_ = std::fmod(time_, duration);
    } else {
      time_ = duration;
      play(false);
    }
  }
  view_->set_time(time_);
  const QSignalBlocker block(scrubber_);
  scrubber_->setValue(frame());
  frame_label_->setText(tr("%1 / %2").arg(frame() + 1).arg(frame_count()));
}

bool MotionTab::export_to(const QString& file) {
  if (motions_.empty()) return false;
  try {
    motion::save_motion(file.toStdString(), motions_.front());
  } catch (const std::exception& e) {
    message_->show_error(tr("Not exported: %1").arg(QString::fromLocal8Bit(e.what())));
    return false;
  }
  message_->show_info(tr("Exported %1").arg(file));
  return true;
}

QString MotionTab::message() const { return message_->shown_text(); }
QString MotionTab::hand_speed_text() const { return hand_speed_label_->text(); }
bool MotionTab::synthesis_busy() const { return synthesizer_->busy(); }

// P plays and pauses wherever the focus is in the window, while this tab is shown.
void MotionTab::showEvent(QShowEvent* event) {
  QWidget::showEvent(event);
  play_action_->setEnabled(true);
}

void MotionTab::hideEvent(QHideEvent* event) {
  QWidget::hideEvent(event);
  play_action_->setEnabled(false);
}


}  // namespace emotune::studio
