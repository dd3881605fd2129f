// Motion tab: the shipped models load, a motion is synthesized and drawn, frames step,
// playback advances, two strengths compare side by side, BVH and CSV export.
#include <QCheckBox>
#include <QComboBox>
#include <QLabel>
#include <QPushButton>
#include <QSignalSpy>
#include <QSlider>
#include <QTemporaryDir>
#include <QtTest>

#include "emotune/motion/motion.h"
#include "emotune/motion/motion_library.h"
#include "emotune/motion/motion_metrics.h"
#include <QDoubleSpinBox>
#include "main_window.h"
#include "model_store.h"
#include "motion_tab.h"
#include "skeleton_view.h"
#include "strength_control.h"
#include "studio_test_support.h"

using namespace emotune::studio;

namespace {
constexpr int kTimeoutMs = 120000;

// Number of distinct colours in an image (a blank GL view has one or two).
int colour_count(const QImage& image) {
  QSet<QRgb> colours;
  for (int y = 0; y < image.height(); y += 2)
    for (int x = 0; x < image.width(); x += 2) colours.insert(image.pixel(x, y));
  return int(colours.size());
}
}  // namespace

class MotionTabTest : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void steps_frames();
  void plays();
  void compares_two_strengths();
  void shows_the_hand_speed_beside_the_class_means();
  void exports_bvh_and_csv();
  void p_plays_and_pauses_every_time();
  void frames_both_clips_after_each_change();
  void zooms_to_the_pointer_pans_and_resets();
  void strength_stays_in_the_trained_range();
  void remembers_the_choices();

 private:
  std::unique_ptr<MainWindow> window_;
  MotionTab* tab_ = nullptr;
  QTemporaryDir dir_;
};

namespace {
// Under a bare X server nothing activates a shown window; window shortcuts need it.
bool activate(QWidget* window) {
  window->activateWindow();
  return QTest::qWaitForWindowActive(window);
}
}  // namespace

void MotionTabTest::initTestCase() {
  if (!QFileInfo(test::motion_models_dir()).isDir())
    QSKIP("SKIPPED: needs the shipped motion models in resources/motion (not committed yet)");
  window_ = std::make_unique<MainWindow>(test::sample_photo());
  window_->resize(1200, 820);
  window_->show();
  tab_ = window_->motion_tab();
  QSignalSpy loaded(tab_, &MotionTab::library_loaded);
  window_->tabs()->setCurrentWidget(tab_);
  QTRY_VERIFY_WITH_TIMEOUT(loaded.count() == 1 || tab_->is_loaded(), kTimeoutMs);
  QVERIFY2(tab_->is_loaded(), qPrintable(tab_->message()));
  QTRY_VERIFY_WITH_TIMEOUT(tab_->frame_count() > 1 && !tab_->synthesis_busy(), kTimeoutMs);
  QTRY_VERIFY_WITH_TIMEOUT(window_->models()->is_loaded(), kTimeoutMs);  // all start-up work done
}

void MotionTabTest::steps_frames() {
  tab_->step(1);
  QCOMPARE(tab_->frame(), 1);
  tab_->step(5);
  QCOMPARE(tab_->frame(), 6);
  tab_->step(-100);
  QCOMPARE(tab_->frame(), 0);
  tab_->step(1 << 20);
  QCOMPARE(tab_->frame(), tab_->frame_count() - 1);
  const QImage image = tab_->view()->rendered();
  qInfo("skeleton view on %s (%s): %dx%d, %d colours", qPrintable(QGuiApplication::platformName()),
        tab_->view()->uses_opengl() ? "OpenGL" : "raster", image.width(), image.height(), colour_count(image));
  QVERIFY2(colour_count(image) > 20, "the view should show the grid, skeleton and trajectories");
}

void MotionTabTest::plays() {
  tab_->step(-tab_->frame());
  tab_->play(true);
  QVERIFY(tab_->playing());
  QTRY_VERIFY_WITH_TIMEOUT(tab_->frame() >= 3, 10000);
  tab_->play(false);
  const int stopped_at = tab_->frame();
  QTest::qWait(100);
  QCOMPARE(tab_->frame(), stopped_at);
}

void MotionTabTest::compares_two_strengths() {
  QSignalSpy updated(tab_, &MotionTab::motions_updated);
  tab_->set_strength(1.0);
  tab_->set_compare(true, 0.0);
  QTRY_VERIFY_WITH_TIMEOUT(tab_->view()->clips().size() == 2 && !tab_->synthesis_busy(), kTimeoutMs);
  const auto& clips = tab_->view()->clips();
  QCOMPARE(clips[0].frames.front().size(), clips[1].frames.front().size());
  QVERIFY(clips[0].left_hand >= 0 && clips[0].right_hand >= 0);
  // Different strengths give different motions.
  double difference = 0;
  const int frames = std::min(clips[0].frame_count(), clips[1].frame_count());
  for (int f = 0; f < frames; ++f)
    difference = std::max(difference, double((clips[0].frames[f][clips[0].right_hand] - clips[1].frames[f][clips[1].right_hand]).length()));
  qInfo("largest right-hand distance between strength 1.0 and 0.0: %.3f m", difference);
  QVERIFY(difference > 0.01);
  tab_->step(-tab_->frame() + tab_->frame_count() / 2);
  test::screenshot(window_.get(), "studio-motion.png");
  window_->resize(800, 600);
  QApplication::processEvents();
  test::screenshot(window_.get(), "studio-motion-800x600.png");
  window_->resize(1200, 820);
  QApplication::processEvents();
}

// The line beside the strength: the synthesized motion's hand speed, as motion_metrics
// measures the same synthesis, and the class means of the model's training takes.
void MotionTabTest::shows_the_hand_speed_beside_the_class_means() {
  tab_->set_action("wave-both-hands");
  tab_->set_emotion("energy");
  tab_->set_compare(false, 0.0);
  for (double asked : {0.0, 1.0}) {
    tab_->set_strength(asked);
    const double strength = std::clamp(asked, tab_->minimum_strength(), tab_->maximum_strength());
    const auto library = emotune::motion::MotionLibrary::load(test::motion_models_dir().toStdString());
    const auto& model = library.model("wave-both-hands", "energy");
    const double hands =
        emotune::motion::motion_metrics(model.synthesize(strength)).group_speed(emotune::motion::JointGroup::Hands);
    const QString expected = QString("Hands %1 m/s; the takes: normal %2, active %3 m/s")
                                 .arg(hands, 0, 'f', 2)
                                 .arg(model.neutral_hand_speed, 0, 'f', 2)
                                 .arg(model.strongest_hand_speed, 0, 'f', 2);
    QTRY_COMPARE_WITH_TIMEOUT(tab_->hand_speed_text(), expected, kTimeoutMs);
    QVERIFY(model.strongest_hand_speed > model.neutral_hand_speed);
  }
  // The whole line shows, at the default size and on an 800 x 600 screen: on one line
  // within the label's width, or wrapped within its height.
  const auto* label = tab_->findChild<QLabel*>("handSpeedLabel");
  QVERIFY(label != nullptr);
  for (const QSize size : {window_->size(), QSize(800, 600)}) {
    window_->resize(size);
    QApplication::processEvents();
    const QRect shown = label->visibleRegion().boundingRect();  // the panel may clip the label
    QVERIFY2(label->wordWrap() ? label->heightForWidth(shown.width()) <= shown.height()
                               : label->sizeHint().width() <= shown.width(),
             qPrintable(QString("%1 x %2 px shown for '%3' at %4 x %5").arg(shown.width()).arg(shown.height())
                            .arg(label->text()).arg(size.width()).arg(size.height())));
  }
  window_->resize(1200, 820);
  QApplication::processEvents();
}

void MotionTabTest::exports_bvh_and_csv() {
  const QString bvh = dir_.filePath("motion.bvh"), csv = dir_.filePath("motion.csv");
  QVERIFY2(tab_->export_to(bvh), qPrintable(tab_->message()));
  QVERIFY2(tab_->export_to(csv), qPrintable(tab_->message()));
  const emotune::motion::Motion read = emotune::motion::load_motion(bvh.toStdString());
  QCOMPARE(read.frame_count(), tab_->view()->clips().front().frame_count());
  QFile f(csv);
  QVERIFY(f.open(QIODevice::ReadOnly));
  QVERIFY(f.readLine().startsWith("frame,time,"));
  QVERIFY(!tab_->export_to(dir_.filePath("motion.txt")));  // unknown format: a message, no file
  QVERIFY(!tab_->message().isEmpty());
  QVERIFY(!QFileInfo::exists(dir_.filePath("motion.txt")));
}

void MotionTabTest::p_plays_and_pauses_every_time() {
  QVERIFY(activate(window_.get()));
  tab_->play(false);
  for (int i = 0; i < 3; ++i) {
    QTest::keyClick(window_.get(), Qt::Key_P);
    QVERIFY2(tab_->playing(), qPrintable(QString("P number %1 should play").arg(2 * i + 1)));
    QTest::keyClick(window_.get(), Qt::Key_P);
    QVERIFY2(!tab_->playing(), qPrintable(QString("P number %1 should pause").arg(2 * i + 2)));
  }
  // After the Play button (it has the focus then), P still pauses and plays.
  QTest::mouseClick(tab_->play_button(), Qt::LeftButton);
  QVERIFY(tab_->playing());
  QTest::keyClick(QApplication::focusWidget() ? QApplication::focusWidget() : window_.get(), Qt::Key_P);
  QVERIFY(!tab_->playing());
  QTest::mouseClick(tab_->play_button(), Qt::LeftButton);
  QVERIFY(tab_->playing());
  QTest::mouseClick(tab_->play_button(), Qt::LeftButton);
  QVERIFY(!tab_->playing());
  // With the action list focused, too.
  tab_->action_box()->setFocus();
  QTest::keyClick(tab_->action_box(), Qt::Key_P);
  QVERIFY(tab_->playing());
  tab_->play(false);
}

namespace {
// How many joint positions of the shown clips, over all their frames, are drawn outside
// the view (or behind the camera), and how many there are.
std::pair<int, int> points_outside(const SkeletonView& view) {
  int outside = 0, all = 0;
  const QRectF area(0, 0, view.width(), view.height());
  for (size_t c = 0; c < view.clips().size(); ++c)
    for (const auto& frame : view.clips()[c].frames)
      for (const QVector3D& p : frame) {
        QPointF s;
        ++all;
        if (!view.to_screen(p + view.clip_offset(c), &s) || !area.contains(s)) ++outside;
      }
  return {outside, all};
}
}  // namespace

// After each change of action, emotion or compare, every joint of both clips over all
// their frames (the hand paths included) is inside the view.
void MotionTabTest::frames_both_clips_after_each_change() {
  const auto wait = [this] { QTRY_VERIFY_WITH_TIMEOUT(!tab_->synthesis_busy(), kTimeoutMs); };
  tab_->set_compare(true, 0.0);
  wait();
  for (const char* action : {"run", "walk", "raise-up", "bow", "walk"}) {
    if (tab_->action_box()->findText(action) < 0) continue;
    QSignalSpy updated(tab_, &MotionTab::motions_updated);
    tab_->set_action(action);
    QTRY_VERIFY_WITH_TIMEOUT(updated.count() >= 1 && !tab_->synthesis_busy(), kTimeoutMs);
    const auto [outside, all] = points_outside(*tab_->view());
    qInfo("%s, two strengths: %d of %d joint positions outside the view", action, outside, all);
    QCOMPARE(outside, 0);
  }
  tab_->set_compare(false, 0.0);
  wait();
  QCOMPARE(points_outside(*tab_->view()).first, 0);
}

void MotionTabTest::zooms_to_the_pointer_pans_and_resets() {
  SkeletonView* view = tab_->view();
  const auto& clip = view->clips().front();
  const QVector3D hand = clip.frames.front()[clip.right_hand] + view->clip_offset(0);
  QPointF before, after;
  QVERIFY(view->to_screen(hand, &before));
  const double distance = view->distance();
  // Three wheel steps in with the pointer on the hand: the hand stays under the pointer.
  for (int i = 0; i < 3; ++i) {
    QWheelEvent wheel(before, view->mapToGlobal(before), QPoint(), QPoint(0, 120), Qt::NoButton, Qt::NoModifier,
                      Qt::NoScrollPhase, false);
    QApplication::sendEvent(view, &wheel);
  }
  QVERIFY(view->distance() < distance * 0.8);
  QVERIFY(view->to_screen(hand, &after));
  qInfo("zoom about the pointer at %.0f,%.0f: the hand moved %.2f px on screen, distance %.2f -> %.2f m", before.x(),
        before.y(), QLineF(before, after).length(), distance, view->distance());
  QVERIFY(QLineF(before, after).length() < 2.0);
  // A right-drag pans: the centre the view orbits follows the pointer.
  QVERIFY(view->to_screen(view->target(), &after));
  const QPoint from = after.toPoint(), to = from + QPoint(60, 30);
  const QVector3D target_before = view->target();
  QTest::mousePress(view, Qt::RightButton, Qt::NoModifier, from);
  QMouseEvent move(QEvent::MouseMove, QPointF(to), view->mapToGlobal(QPointF(to)), Qt::NoButton, Qt::RightButton, Qt::NoModifier);
  QApplication::sendEvent(view, &move);
  QTest::mouseRelease(view, Qt::RightButton, Qt::NoModifier, to);
  QPointF panned;
  QVERIFY(view->to_screen(target_before, &panned));
  qInfo("right-drag by 60,30 px moved the orbit centre by %.1f,%.1f px", panned.x() - after.x(), panned.y() - after.y());
  QVERIFY(std::abs(panned.x() - after.x() - 60) < 3 && std::abs(panned.y() - after.y() - 30) < 3);
  QVERIFY(!view->auto_framing());
  QTest::mouseClick(tab_->reset_view_button(), Qt::LeftButton);
  QVERIFY(view->auto_framing());
  QCOMPARE(points_outside(*view).first, 0);
  QVERIFY(std::abs(view->distance() - distance) < 1e-3);
}

// The slider offers the chosen model's training strengths only: what the label says is
// what plays (beyond them synthesis would hold the motion at the nearest end).
void MotionTabTest::strength_stays_in_the_trained_range() {
  const auto library = emotune::motion::MotionLibrary::load(test::motion_models_dir().toStdString());
  for (const QString& emotion : {QString("anger"), QString("happiness")}) {
    tab_->set_action("walk");
    tab_->set_emotion(emotion);
    QTRY_VERIFY_WITH_TIMEOUT(!tab_->synthesis_busy(), kTimeoutMs);
    const auto& model = library.model("walk", emotion.toStdString());
    const double lo = tab_->minimum_strength(), hi = tab_->maximum_strength();
    qInfo("walk %s: trained %.3f .. %.3f, slider %.2f .. %.2f", qPrintable(emotion), model.min_training_strength,
          model.max_training_strength, lo, hi);
    const double min = std::max(emotune::motion::kMinStrength, model.min_training_strength);
    const double max = std::min(emotune::motion::kMaxStrength, model.max_training_strength);
    QVERIFY(lo >= min - 1e-9 && lo < min + 0.05);
    QVERIFY(hi <= max + 1e-9 && hi > max - 0.05);
    // Typed beyond the range, the value stops at its end and the label says what plays.
    for (double typed : {-5.0, 5.0}) {
      tab_->strength_control()->spin_box()->setValue(typed);
      QTRY_VERIFY_WITH_TIMEOUT(!tab_->synthesis_busy() && tab_->view()->clips().size() == 1, kTimeoutMs);
      const double end = typed < 0 ? lo : hi;
      QCOMPARE(tab_->strength_control()->value(), end);
      QCOMPARE(tab_->view()->clips().front().label, QString("%1 %2").arg(emotion).arg(end, 0, 'f', 2));
      QVERIFY(model.beyond_training_note(end).empty());
      QVERIFY2(tab_->message().isEmpty(), qPrintable(tab_->message()));
    }
  }
  tab_->set_strength(1.0);
  QTRY_VERIFY_WITH_TIMEOUT(!tab_->synthesis_busy(), kTimeoutMs);
}

// The choices come back in the next window (QSettings, this test's own folder).
void MotionTabTest::remembers_the_choices() {
  tab_->set_action("walk");
  tab_->set_emotion("anger");
  tab_->strength_control()->slider()->setValue(14);  // 0.70, a committed step
  tab_->set_compare(true, 0.2);
  QTRY_VERIFY_WITH_TIMEOUT(!tab_->synthesis_busy(), kTimeoutMs);
  window_.reset();
  window_ = std::make_unique<MainWindow>(test::sample_photo());
  window_->show();
  tab_ = window_->motion_tab();
  QTRY_VERIFY_WITH_TIMEOUT(tab_->is_loaded() && !tab_->synthesis_busy() && tab_->view()->clips().size() == 2, kTimeoutMs);
  QCOMPARE(tab_->action_box()->currentText(), QString("walk"));
  QCOMPARE(tab_->view()->clips()[0].label, QString("anger 0.70"));
  QCOMPARE(tab_->view()->clips()[1].label, QString("anger 0.20"));
  QTRY_VERIFY_WITH_TIMEOUT(window_->models()->is_loaded(), kTimeoutMs);
}

EMOTUNE_STUDIO_TEST_MAIN(MotionTabTest)
#include "test_motion_tab.moc"
