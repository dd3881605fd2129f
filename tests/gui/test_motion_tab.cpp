// Motion tab: the shipped models load, a motion is synthesized and drawn, frames step,
// playback advances, two strengths compare side by side, BVH and CSV export.
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QtTest>

#include "emotune/motion/motion.h"
#include "main_window.h"
#include "model_store.h"
#include "motion_tab.h"
#include "skeleton_view.h"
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
  void exports_bvh_and_csv();
  void says_what_is_held_beyond_the_training_strengths();

 private:
  std::unique_ptr<MainWindow> window_;
  MotionTab* tab_ = nullptr;
  QTemporaryDir dir_;
};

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

// A strength past the model's training takes shows what synthesis holds there.
void MotionTabTest::says_what_is_held_beyond_the_training_strengths() {
  tab_->set_compare(false, 0.0);
  tab_->set_strength(1.5);
  QTRY_VERIFY_WITH_TIMEOUT(tab_->message().contains("beyond the training strengths"), kTimeoutMs);
  qInfo("at 1.5: %s", qPrintable(tab_->message()));
  tab_->set_strength(0.5);
  QTRY_VERIFY_WITH_TIMEOUT(!tab_->synthesis_busy() && tab_->message().isEmpty(), kTimeoutMs);
}

EMOTUNE_STUDIO_TEST_MAIN(MotionTabTest)
#include "test_motion_tab.moc"
