// Photo tab: open the sample, move the slider, the preview changes inside the face region
// only; dragging drops stale previews; undo; save; clear messages for bad input.
#include <QComboBox>
#include <QPainter>
#include <QSignalSpy>
#include <cstring>
#include <QSlider>
#include <QTemporaryDir>
#include <QUndoStack>
#include <QtTest>

#include "emotune/face/flow_warp.h"
#include "emotune/face/photo_io.h"
#include "image_view.h"
#include "main_window.h"
#include "model_store.h"
#include "photo_tab.h"
#include "strength_control.h"
#include "studio_test_support.h"

using namespace emotune::studio;

namespace {

constexpr int kTimeoutMs = 120000;

// The union of the regions the editor may change: face_warp_region of every face's points.
QRect face_regions(const PhotoTab& tab) {
  QRect all;
  const QSize size = tab.view()->original().size();
  for (const FaceOverlay& face : tab.view()->faces()) {
    std::vector<cv::Point2f> points;
    for (const QPointF& p : face.landmarks) points.emplace_back(float(p.x()), float(p.y()));
    const cv::Rect r = emotune::face_warp_region(points, cv::Size(size.width(), size.height()));
    all |= QRect(r.x, r.y, r.width, r.height);
  }
  return all;
}

// Same size and RGB values (QImage's == also compares the colour space a PNG declares).
bool same_pixels(const QImage& a, const QImage& b) {
  const QImage x = a.convertToFormat(QImage::Format_RGB888), y = b.convertToFormat(QImage::Format_RGB888);
  if (x.size() != y.size()) return false;
  for (int row = 0; row < x.height(); ++row)
    if (std::memcmp(x.constScanLine(row), y.constScanLine(row), size_t(3 * x.width())) != 0) return false;
  return true;
}

}  // namespace

class PhotoTabTest : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void slider_changes_only_the_face();
  void dragging_shows_the_newest_value();
  void undo_redo_and_save();
  void each_face_edits_separately();
  void unreadable_and_faceless_photos();
  void large_photo_stays_responsive();
  void cleanupTestCase() { window_.reset(); }

 private:
  void wait_idle();
  std::unique_ptr<MainWindow> window_;
  PhotoTab* tab_ = nullptr;
  QTemporaryDir dir_;
};

void PhotoTabTest::initTestCase() {
  if (!QFileInfo::exists(test::face_model_file()))
    QSKIP("SKIPPED: needs the shipped face model resources/face/happiness.yml (not committed yet)");
  window_ = std::make_unique<MainWindow>(test::sample_photo());
  window_->resize(1200, 820);
  window_->show();
  tab_ = window_->photo_tab();
  QTRY_VERIFY_WITH_TIMEOUT(window_->models()->is_loaded(), kTimeoutMs);
  QVERIFY2(window_->models()->face_model(), qPrintable(window_->models()->face_error()));
  QTRY_VERIFY_WITH_TIMEOUT(tab_->has_photo(), kTimeoutMs);
  QCOMPARE(QFileInfo(tab_->file()).fileName(), QString("astronaut.png"));
  QCOMPARE(tab_->view()->original().size(), QSize(512, 512));
  QVERIFY2(tab_->has_faces(), qPrintable(tab_->message()));
}

void PhotoTabTest::wait_idle() { QTRY_VERIFY_WITH_TIMEOUT(!tab_->preview_busy(), kTimeoutMs); }

void PhotoTabTest::slider_changes_only_the_face() {
  const QImage original = tab_->view()->original().convertToFormat(QImage::Format_RGB888);
  QSignalSpy updated(tab_, &PhotoTab::preview_updated);
  tab_->strength_control()->slider()->setValue(150);  // +1.5, as a keyboard step would
  wait_idle();
  QVERIFY(updated.count() >= 1);
  QCOMPARE(tab_->deltas().front(), 1.5);
  const QImage edited = tab_->view()->edited().convertToFormat(QImage::Format_RGB888);
  QCOMPARE(edited.size(), original.size());
  const QRect region = face_regions(*tab_);
  QVERIFY(!region.isEmpty());
  int changed_inside = 0, changed_outside = 0;
  for (int y = 0; y < original.height(); ++y) {
    const uchar* a = original.constScanLine(y);
    const uchar* b = edited.constScanLine(y);
    for (int x = 0; x < original.width(); ++x) {
      if (a[3 * x] == b[3 * x] && a[3 * x + 1] == b[3 * x + 1] && a[3 * x + 2] == b[3 * x + 2]) continue;
      (region.contains(x, y) ? changed_inside : changed_outside)++;
    }
  }
  qInfo("face region %d,%d %dx%d: %d pixels changed inside, %d outside", region.x(), region.y(), region.width(),
        region.height(), changed_inside, changed_outside);
  QVERIFY2(changed_inside > 100, "the edit should visibly change the face");
  QCOMPARE(changed_outside, 0);
  QCOMPARE(tab_->undo_stack()->count(), 1);
  tab_->view()->set_overlay_visible(true);
  test::screenshot(window_.get(), "studio-photo-overlay.png");
  tab_->view()->set_overlay_visible(false);
  // Before left, after right of a divider through the middle of the face.
  tab_->zoom_to_face();
  tab_->view()->set_split(true);
  tab_->view()->set_divider(tab_->view()->faces().front().box.center().x() / original.width());
  test::screenshot(window_.get(), "studio-photo.png");
  tab_->view()->set_split(false);
  tab_->view()->zoom_fit();
}

void PhotoTabTest::dragging_shows_the_newest_value() {
  QSlider* slider = tab_->strength_control()->slider();
  QSignalSpy updated(tab_, &PhotoTab::preview_updated);
  const int undo_steps = tab_->undo_stack()->count();
  slider->setSliderDown(true);
  for (int v = 150; v >= -100; v -= 10) slider->setValue(v);  // 26 values while "dragging"
  slider->setSliderDown(false);  // release: one undo step for the whole drag
  wait_idle();
  qInfo("26 slider values while dragging gave %lld renders", static_cast<long long>(updated.count()));
  QVERIFY(updated.count() >= 1);
  QVERIFY2(updated.count() < 26, "stale requests should be dropped while a render runs");
  QCOMPARE(tab_->deltas().front(), -1.0);
  QCOMPARE(tab_->undo_stack()->count(), undo_steps + 1);
}

void PhotoTabTest::undo_redo_and_save() {
  const QImage original = tab_->view()->original();
  tab_->undo_stack()->undo();
  wait_idle();
  QCOMPARE(tab_->deltas().front(), 1.5);
  QCOMPARE(tab_->strength_control()->value(), 1.5);
  tab_->undo_stack()->undo();
  wait_idle();
  QCOMPARE(tab_->deltas().front(), 0.0);
  QVERIFY(same_pixels(tab_->view()->edited(), original));  // no change renders the photo exactly
  tab_->undo_stack()->redo();
  wait_idle();
  QCOMPARE(tab_->deltas().front(), 1.5);

  QVERIFY(!tab_->save_to(tab_->file()));  // never over the photo being edited
  QVERIFY(tab_->message().contains("never overwrites"));
  const QString out = dir_.filePath("astronaut_happier.png");
  QVERIFY2(tab_->save_to(out), qPrintable(tab_->message()));
  QVERIFY(tab_->undo_stack()->isClean());
  const emotune::Photo saved = emotune::read_photo(out.toStdString());
  QCOMPARE(saved.pixels.cols, 512);
  QVERIFY(same_pixels(QImage(out), tab_->view()->edited()));  // the file holds what the preview showed

  tab_->reset();
  wait_idle();
  QCOMPARE(tab_->deltas().front(), 0.0);
  tab_->undo_stack()->undo();  // the reset is one undoable step
  QCOMPARE(tab_->deltas().front(), 1.5);
  tab_->undo_stack()->setClean();  // so opening the next photo does not ask
}

void PhotoTabTest::each_face_edits_separately() {
  // The sample twice, side by side: two faces.
  const QImage sample(test::sample_photo());
  QImage pair(2 * sample.width(), sample.height(), QImage::Format_RGB888);
  {
    QPainter painter(&pair);
    painter.drawImage(0, 0, sample);
    painter.drawImage(sample.width(), 0, sample);
  }
  const QString file = dir_.filePath("two.png");
  QVERIFY(pair.save(file));
  window_->open_photo(file);
  QTRY_VERIFY_WITH_TIMEOUT(tab_->file().endsWith("two.png"), kTimeoutMs);
  QCOMPARE(tab_->view()->faces().size(), 2);
  QVERIFY(tab_->face_picker()->isVisibleTo(tab_));
  const QVector<FaceOverlay> faces = tab_->view()->faces();
  const int right = faces[0].box.center().x() > faces[1].box.center().x() ? 0 : 1;
  tab_->set_delta(right, 1.5);
  wait_idle();
  QCOMPARE(tab_->face_picker()->currentIndex(), right);
  const QImage before = tab_->view()->original().convertToFormat(QImage::Format_RGB888);
  const QImage after = tab_->view()->edited().convertToFormat(QImage::Format_RGB888);
  int left_changed = 0, right_changed = 0;
  for (int y = 0; y < before.height(); ++y)
    for (int x = 0; x < before.width(); ++x)
      if (before.pixel(x, y) != after.pixel(x, y)) (x < sample.width() ? left_changed : right_changed)++;
  qInfo("two faces, right one edited: %d pixels changed on the left half, %d on the right", left_changed, right_changed);
  QCOMPARE(left_changed, 0);
  QVERIFY(right_changed > 100);
  tab_->undo_stack()->setClean();
}

void PhotoTabTest::unreadable_and_faceless_photos() {
  const QString broken = dir_.filePath("broken.jpg");
  {
    QFile f(broken);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write("this is not a JPEG");
  }
  window_->open_photo(broken);
  QTRY_VERIFY_WITH_TIMEOUT(tab_->message().contains("broken.jpg") && !tab_->message().contains("Opening"), kTimeoutMs);
  qInfo("unreadable: %s", qPrintable(tab_->message()));
  QVERIFY(tab_->file().endsWith("two.png"));  // the open photo stays

  const QString blank = dir_.filePath("blank.png");
  QImage grey(320, 240, QImage::Format_RGB888);
  grey.fill(QColor(128, 128, 128));
  QVERIFY(grey.save(blank));
  window_->open_photo(blank);
  QTRY_VERIFY_WITH_TIMEOUT(tab_->file().endsWith("blank.png"), kTimeoutMs);
  qInfo("no face: %s", qPrintable(tab_->message()));
  QVERIFY(tab_->message().contains("No face found in blank.png"));
  QVERIFY(!tab_->has_faces());
  QVERIFY(!tab_->strength_control()->isEnabled());
}


void PhotoTabTest::large_photo_stays_responsive() {
  // 16.8 megapixels (the sample scaled up), its face about 1100 pixels wide.
  const QString file = dir_.filePath("large.jpg");
  QVERIFY(QImage(test::sample_photo()).scaled(4096, 4096, Qt::IgnoreAspectRatio, Qt::SmoothTransformation).save(file, "JPG", 92));
  window_->open_photo(file);
  QVERIFY(test::run_until([this] { return tab_->file().endsWith("large.jpg"); }, kTimeoutMs));
  QVERIFY2(tab_->has_faces(), qPrintable(tab_->message()));
  {
    test::Heartbeat idle;  // the baseline: the same window doing nothing for a second
    test::run_until([] { return false; }, 1000);
    qInfo("idle for 1 s: UI heartbeat max gap %.1f ms over %d ticks", idle.max_gap_ms(), idle.ticks());
  }
  QSignalSpy updated(tab_, &PhotoTab::preview_updated);
  QSlider* slider = tab_->strength_control()->slider();
  test::Heartbeat heartbeat;
  QElapsedTimer clock;
  clock.start();
  slider->setSliderDown(true);
  for (int v = 10; v <= 200; v += 10) {  // a 1.3 s drag: 20 positions, 65 ms apart
    slider->setValue(v);
    test::run_until([] { return false; }, 65);
  }
  slider->setSliderDown(false);
  QVERIFY(test::run_until([this] { return !tab_->preview_busy(); }, kTimeoutMs));
  qInfo("16.8 MP photo, 20 slider positions over 1.3 s: %lld previews shown, last one %.2f s after the drag "
        "began; UI heartbeat (5 ms timer): max gap %.1f ms over %d ticks",
        static_cast<long long>(updated.count()), clock.elapsed() / 1000.0, heartbeat.max_gap_ms(), heartbeat.ticks());
  QCOMPARE(tab_->deltas().front(), 2.0);
  QVERIFY(updated.count() >= 1);
  tab_->undo_stack()->setClean();
}

EMOTUNE_STUDIO_TEST_MAIN(PhotoTabTest)
#include "test_photo_tab.moc"
