// Photo tab: open the sample, move the slider, the preview changes inside the face region
// only; dragging drops stale previews; undo; save; clear messages for bad input.
#include <QComboBox>
#include <QPainter>
#include <QScreen>
#include <QSignalSpy>
#include <cstring>
#include <QSlider>
#include <QTemporaryDir>
#include <QUndoStack>
#include <QTableWidget>
#include <QToolButton>
#include <QDialog>
#include <QPushButton>
#include <QAbstractButton>
#include <QtTest>

#include "emotune/face/face_editor.h"
#include "emotune/face/flow_warp.h"
#include "emotune/face/photo_io.h"
#include "image_view.h"
#include "batch_tab.h"
#include "main_window.h"
#include "motion_tab.h"
#include "model_store.h"
#include "photo_tab.h"
#include "message_bar.h"
#include "reading_order.h"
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
  void label_shows_the_happiness_reached();
  void less_happy_end_is_the_library_render();
  void arrow_keys_step_a_tenth();
  void original_is_labelled_while_space_is_held();
  void unsaved_edit_is_marked_in_the_title();
  void save_as_suggests_the_pictures_folder();
  void each_face_edits_separately();
  void reset_resets_the_selected_face();
  void selected_face_is_outlined_without_landmarks();
  void end_goes_to_the_slider_after_the_face_list();
  void faces_are_numbered_in_reading_order();
  void unreadable_and_faceless_photos();
  void messages_do_not_move_controls();
  void fits_800_by_600();
  void shortcuts_are_listed();
  void large_photo_stays_responsive();
  void cleanupTestCase() { window_.reset(); }

 private:
  void wait_idle();
  // The library's own render of the sample photo at `delta` (`draft`: the drag's draft),
  // and how many pixels the Photo tab's preview differs from it in.
  cv::Mat library_render(double delta, bool draft = false) const;
  int pixels_unlike_preview(const cv::Mat& bgr) const;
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
  // Under a bare X server nothing activates a shown window; keys and shortcuts need it.
  window_->activateWindow();
  QVERIFY(QTest::qWaitForWindowActive(window_.get()));
  tab_ = window_->photo_tab();
  QTRY_VERIFY_WITH_TIMEOUT(window_->models()->is_loaded(), kTimeoutMs);
  QVERIFY2(window_->models()->face_model(), qPrintable(window_->models()->face_error()));
  QTRY_VERIFY_WITH_TIMEOUT(tab_->has_photo(), kTimeoutMs);
  QCOMPARE(QFileInfo(tab_->file()).fileName(), QString("astronaut.png"));
  QCOMPARE(tab_->view()->original().size(), QSize(512, 512));
  QVERIFY2(tab_->has_faces(), qPrintable(tab_->message()));
}

void PhotoTabTest::wait_idle() { QTRY_VERIFY_WITH_TIMEOUT(!tab_->preview_busy(), kTimeoutMs); }

cv::Mat PhotoTabTest::library_render(double delta, bool draft) const {
  emotune::LandmarkDetector detector = *window_->models()->landmark_detector();
  const emotune::FaceEditor editor =
      emotune::FaceEditor::open(test::sample_photo().toStdString(), window_->models()->face_model(), detector);
  cv::Mat out;
  editor.render_into({delta}, out, draft);
  return out;
}

int PhotoTabTest::pixels_unlike_preview(const cv::Mat& bgr) const {
  const QImage shown = tab_->view()->edited().convertToFormat(QImage::Format_RGB888);
  if (bgr.type() != CV_8UC3 || shown.size() != QSize(bgr.cols, bgr.rows)) return bgr.cols * bgr.rows + 1;
  int differing = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    const uchar* rgb = shown.constScanLine(y);
    const cv::Vec3b* p = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x)
      differing += rgb[3 * x] != p[x][2] || rgb[3 * x + 1] != p[x][1] || rgb[3 * x + 2] != p[x][0];
  }
  return differing;
}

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
  wait_idle();
  // While dragged the preview is the bilinear draft; let go, the photo as it will be saved.
  const cv::Mat draft = library_render(-1.0, true), full = library_render(-1.0);
  QVERIFY(cv::norm(draft, full, cv::NORM_INF) > 0);
  QCOMPARE(pixels_unlike_preview(draft), 0);
  slider->setSliderDown(false);  // release: one undo step for the whole drag
  wait_idle();
  QCOMPARE(pixels_unlike_preview(full), 0);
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

// The label shows what the edit reaches (what the saved file scores), not the request,
// and says so when the face cannot get there.
void PhotoTabTest::label_shows_the_happiness_reached() {
  QCOMPARE(tab_->deltas().front(), 1.5);
  QTRY_VERIFY_WITH_TIMEOUT(!tab_->reach_busy() && tab_->shown_reached(), kTimeoutMs);
  const double reached = *tab_->shown_reached();
  const QString label = tab_->strength_text();
  qInfo("+1.5 on the sample: '%s'", qPrintable(label));
  // The file saved at +1.5, opened and scored from scratch as `emotune score` does.
  emotune::LandmarkDetector detector = *window_->models()->landmark_detector();
  const emotune::FaceEditor saved = emotune::FaceEditor::open(dir_.filePath("astronaut_happier.png").toStdString(),
                                                              window_->models()->face_model(), detector);
  QCOMPARE(saved.face_count(), 1);
  const double scored = saved.faces().front().score.strength;
  qInfo("label reaches %.2f, the saved file scores %.2f", reached, scored);
  QVERIFY(std::abs(reached - scored) < 0.15);
  QVERIFY(label.contains(QString::number(reached, 'f', 2)));
  const double requested = label.section(' ', 1, 1).toDouble() + 1.5;  // "happiness <now> → ..."

  if (reached < requested - 0.15)
    QVERIFY(label.contains("cannot get there") && label.contains(QString::number(requested, 'f', 2)));
  else
    QVERIFY(!label.contains("cannot"));
  // At no change the label shows the happiness the face has.
  tab_->set_delta(0, 0.0);
  QVERIFY(!tab_->strength_text().contains("→"));
  tab_->undo_stack()->undo();
  wait_idle();
  tab_->undo_stack()->setClean();
}

// At -3 the preview is the library's own render, the smile folds softened (relax_smile_folds,
// tests/face/test_smile_folds.cpp), not a cheaper stand-in for it.
void PhotoTabTest::less_happy_end_is_the_library_render() {
  const double before = tab_->deltas().front();
  tab_->strength_control()->slider()->setValue(-300);
  wait_idle();
  QCOMPARE(tab_->deltas().front(), -3.0);
  QCOMPARE(pixels_unlike_preview(library_render(-3.0)), 0);
  tab_->undo_stack()->undo();
  wait_idle();
  QCOMPARE(tab_->deltas().front(), before);
}

void PhotoTabTest::arrow_keys_step_a_tenth() {
  QSlider* slider = tab_->strength_control()->slider();
  slider->setFocus();
  const double before = tab_->deltas().front();
  QTest::keyClick(slider, Qt::Key_Right);
  QCOMPARE(tab_->deltas().front(), before + 0.1);
  QTest::keyClick(slider, Qt::Key_Left);
  QTest::keyClick(slider, Qt::Key_Left);
  QCOMPARE(tab_->deltas().front(), before - 0.1);
  wait_idle();
  tab_->undo_stack()->undo();
  tab_->undo_stack()->undo();
  tab_->undo_stack()->undo();
  wait_idle();
  QCOMPARE(tab_->deltas().front(), before);
}

// Space held shows the original with a caption saying so; the edit is all zero here, so
// the caption is the only difference between the two grabs.
void PhotoTabTest::original_is_labelled_while_space_is_held() {
  tab_->reset();
  wait_idle();
  QSlider* slider = tab_->strength_control()->slider();
  slider->setFocus();
  const QImage plain = tab_->view()->viewport()->grab().toImage();
  QTest::keyPress(slider, Qt::Key_Space);
  QVERIFY(tab_->view()->showing_original());
  const QImage held = tab_->view()->viewport()->grab().toImage();
  QTest::keyRelease(slider, Qt::Key_Space);
  QVERIFY(!tab_->view()->showing_original());
  QCOMPARE(held.size(), plain.size());
  int differing = 0;
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 120; ++x) differing += held.pixel(x, y) != plain.pixel(x, y);
  qInfo("Space held: %d pixels of the top-left corner differ (the caption)", differing);
  QVERIFY2(differing > 50, "holding Space should caption the view 'Original'");
  tab_->undo_stack()->undo();  // the reset
  wait_idle();
}

void PhotoTabTest::unsaved_edit_is_marked_in_the_title() {
  QVERIFY(window_->windowTitle().contains("[*]"));
  tab_->set_delta(0, 0.7);
  wait_idle();
  QVERIFY(tab_->has_unsaved_edit());
  QVERIFY(window_->isWindowModified());
  QVERIFY2(tab_->save_to(dir_.filePath("marked.png")), qPrintable(tab_->message()));
  QVERIFY(!window_->isWindowModified());
  tab_->undo_stack()->undo();
  QVERIFY(window_->isWindowModified());
  tab_->undo_stack()->redo();
  QVERIFY(!window_->isWindowModified());
}

void PhotoTabTest::save_as_suggests_the_pictures_folder() {
  QSettings().remove("photo/save_folder");
  const QString pictures = QStandardPaths::writableLocation(QStandardPaths::PicturesLocation);
  const QString expected = QFileInfo(pictures).isDir() ? pictures : QDir::homePath();
  const QFileInfo suggestion(tab_->suggested_save_path());
  qInfo("first Save As suggests %s", qPrintable(suggestion.filePath()));
  QCOMPARE(suggestion.absolutePath(), QDir(expected).absolutePath());
  QCOMPARE(suggestion.fileName(), QString("astronaut_edited.png"));
  QSettings().setValue("photo/save_folder", dir_.path());  // as Save As leaves it
  QCOMPARE(QFileInfo(tab_->suggested_save_path()).absolutePath(), QDir(dir_.path()).absolutePath());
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

void PhotoTabTest::reset_resets_the_selected_face() {
  tab_->set_delta(0, -1.0);
  tab_->set_delta(1, 1.0);
  tab_->select_face(0);
  QVERIFY(tab_->reset_all_button()->isVisible());
  QTest::mouseClick(tab_->reset_face_button(), Qt::LeftButton);
  QCOMPARE(tab_->deltas()[0], 0.0);
  QCOMPARE(tab_->deltas()[1], 1.0);  // the other face keeps its edit
  tab_->set_delta(0, -1.0);
  QTest::mouseClick(tab_->reset_all_button(), Qt::LeftButton);
  QCOMPARE(tab_->deltas()[0], 0.0);
  QCOMPARE(tab_->deltas()[1], 0.0);
  wait_idle();
  tab_->undo_stack()->setClean();
}

// With the landmarks off, the face the slider edits is still outlined (in yellow).
void PhotoTabTest::selected_face_is_outlined_without_landmarks() {
  tab_->view()->set_overlay_visible(false);
  tab_->view()->zoom_fit();
  for (int face : {0, 1}) {
    tab_->select_face(face);
    const QImage grab = tab_->view()->viewport()->grab().toImage();
    const QRect box = tab_->view()->mapFromScene(tab_->view()->faces()[face].box).boundingRect();
    int yellow_on_box = 0, yellow_elsewhere = 0;
    for (int y = 0; y < grab.height(); ++y)
      for (int x = 0; x < grab.width(); ++x) {
        const QColor c = grab.pixelColor(x, y);
        if (c.red() > 230 && c.green() > 170 && c.green() < 225 && c.blue() < 90)
          (box.adjusted(-3, -3, 3, 3).contains(x, y) && !box.adjusted(3, 3, -3, -3).contains(x, y) ? yellow_on_box : yellow_elsewhere)++;
      }
    qInfo("face %d selected: %d outline pixels on its box, %d yellow elsewhere", face, yellow_on_box, yellow_elsewhere);
    QVERIFY2(yellow_on_box > box.width(), "the selected face should be outlined");
  }
}

void PhotoTabTest::end_goes_to_the_slider_after_the_face_list() {
  QComboBox* picker = tab_->face_picker();
  tab_->select_face(0);
  picker->setFocus();
  QTest::keyClick(picker, Qt::Key_Down);  // choose the second face from the list by keyboard
  QCOMPARE(tab_->selected_face(), 1);
  QTest::keyClick(picker, Qt::Key_End);
  QCOMPARE(tab_->selected_face(), 1);  // the list stays
  QCOMPARE(tab_->deltas()[1], PhotoTab::kMaxDelta);  // and End moved the slider
  QTest::keyClick(picker, Qt::Key_Home);
  QCOMPARE(tab_->deltas()[1], -PhotoTab::kMaxDelta);
  wait_idle();
  tab_->reset();
  wait_idle();
  tab_->undo_stack()->setClean();
}

// Three faces: top left, a larger one top right, one below; the picker numbers them as
// people read, whatever order the detector found them in.
void PhotoTabTest::faces_are_numbered_in_reading_order() {
  const std::vector<int> order = reading_order({QRectF(600, 40, 300, 300), QRectF(500, 600, 300, 300),
                                                QRectF(40, 80, 200, 200), QRectF(60, 640, 220, 220)});
  QCOMPARE(order, (std::vector<int>{2, 0, 3, 1}));
  // The sample's upper part: its face without the suit's patches (a detector sees a
  // face in one when scaled up).
  const QImage head = QImage(test::sample_photo()).copy(0, 0, 512, 330);
  QImage group(1200, 830, QImage::Format_RGB888);
  group.fill(QColor(200, 200, 200));
  {
    QPainter painter(&group);
    painter.drawImage(QRect(0, 0, 512, 330), head);
    painter.drawImage(QRect(560, 0, 640, 412), head);
    painter.drawImage(QRect(0, 500, 512, 330), head);
  }
  const QString file = dir_.filePath("group.png");
  QVERIFY(group.save(file));
  window_->open_photo(file);
  QTRY_VERIFY_WITH_TIMEOUT(tab_->file().endsWith("group.png"), kTimeoutMs);
  const QVector<FaceOverlay> faces = tab_->view()->faces();
  QCOMPARE(faces.size(), 3);
  for (int i = 0; i < 3; ++i) qInfo("face %d: centre %.0f,%.0f, %.0f px wide", i + 1, faces[i].box.center().x(), faces[i].box.center().y(), faces[i].box.width());
  QVERIFY(faces[0].box.center().x() < 512 && faces[0].box.center().y() < 330);   // top left
  QVERIFY(faces[1].box.center().x() > 560 && faces[1].box.center().y() < 412);   // top right
  QVERIFY(faces[2].box.center().y() > 500);                                      // below
  QComboBox* picker = tab_->face_picker();
  QCOMPARE(picker->count(), 3);
  for (int i = 0; i < 3; ++i) QVERIFY(!picker->itemIcon(i).isNull());  // thumbnails
  QCOMPARE(picker->itemText(0), QString("Face 1 of 3"));
  // The edit goes to the face picked: the top-left one changes, the others do not.
  tab_->set_delta(0, 1.5);
  wait_idle();
  const QImage before = tab_->view()->original().convertToFormat(QImage::Format_RGB888);
  const QImage after = tab_->view()->edited().convertToFormat(QImage::Format_RGB888);
  int top_left = 0, elsewhere = 0;
  for (int y = 0; y < before.height(); ++y)
    for (int x = 0; x < before.width(); ++x)
      if (before.pixel(x, y) != after.pixel(x, y)) (x < 512 && y < 330 ? top_left : elsewhere)++;
  QVERIFY(top_left > 100);
  QCOMPARE(elsewhere, 0);
  test::screenshot(window_.get(), "studio-photo-faces.png");
  tab_->undo_stack()->setClean();
}

void PhotoTabTest::unreadable_and_faceless_photos() {
  const QString broken = dir_.filePath("broken.jpg");
  {
    QFile f(broken);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write("this is not a JPEG");
  }
  const QString open_before = tab_->file();
  window_->open_photo(broken);
  QTRY_VERIFY_WITH_TIMEOUT(tab_->message().contains("broken.jpg") && !tab_->message().contains("Opening"), kTimeoutMs);
  qInfo("unreadable: %s", qPrintable(tab_->message()));
  QCOMPARE(tab_->file(), open_before);  // the open photo stays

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

// A message floats over the photo: the view and the controls stay where they were; the
// close button hides it; opening a photo with a face clears it.
void PhotoTabTest::messages_do_not_move_controls() {
  QVERIFY(!tab_->message().isEmpty());  // "No face found" from the last test
  QTest::qWait(50);  // the layout settled after that photo (its controls hidden)
  const QRect view_with = test::geometry_in(tab_->view(), window_.get());
  const QRect slider_with = test::geometry_in(tab_->strength_control(), window_.get());
  QTest::mouseClick(tab_->message_bar()->close_button(), Qt::LeftButton);
  QVERIFY(tab_->message().isEmpty());
  QTest::qWait(50);
  QCOMPARE(test::geometry_in(tab_->view(), window_.get()), view_with);
  QCOMPARE(test::geometry_in(tab_->strength_control(), window_.get()), slider_with);
  window_->open_photo(dir_.filePath("broken.jpg"));
  QTRY_VERIFY_WITH_TIMEOUT(tab_->message().contains("broken.jpg") && !tab_->message().contains("Opening"), kTimeoutMs);
  QTest::qWait(50);
  QCOMPARE(test::geometry_in(tab_->view(), window_.get()), view_with);
  window_->open_photo(test::sample_photo());
  QTRY_VERIFY_WITH_TIMEOUT(tab_->file().endsWith("astronaut.png") && tab_->message().isEmpty(), kTimeoutMs);
}

// At 800 x 600 every tab's controls are on screen, none squeezed below its size hint.
void PhotoTabTest::fits_800_by_600() {
  {
    // A first start (no saved geometry) opens within the screen, whatever its size.
    QSettings().remove("window/geometry");
    MainWindow fresh;
    const QRect screen = fresh.screen()->availableGeometry();
    qInfo("first start on a %dx%d screen: %dx%d", screen.width(), screen.height(), fresh.width(), fresh.height());
    QVERIFY(fresh.width() <= screen.width() && fresh.height() <= screen.height());
  }
  const QSize minimum = window_->minimumSizeHint();
  qInfo("window minimum size %dx%d", minimum.width(), minimum.height());
  QVERIFY(minimum.width() <= 800 && minimum.height() <= 600);
  window_->resize(800, 600);
  QTRY_COMPARE(window_->size(), QSize(800, 600));
  for (QWidget* page : {static_cast<QWidget*>(tab_), static_cast<QWidget*>(window_->batch_tab()),
                        static_cast<QWidget*>(window_->motion_tab())}) {
    window_->tabs()->setCurrentWidget(page);
    QApplication::processEvents();
    for (QWidget* w : page->findChildren<QWidget*>()) {
      if (!w->isVisible() || (w->parentWidget() != page && !qobject_cast<QAbstractButton*>(w) && !qobject_cast<QSlider*>(w))) continue;
      const QRect r = test::geometry_in(w, window_.get());
      QVERIFY2(window_->rect().contains(r), qPrintable(QString("%1 at %2,%3 %4x%5").arg(w->metaObject()->className())
                                                          .arg(r.x()).arg(r.y()).arg(r.width()).arg(r.height())));
      if (qobject_cast<QAbstractButton*>(w) && w->minimumWidth() != w->maximumWidth())  // not the fixed ◀ ▶
        QVERIFY2(w->width() >= w->minimumSizeHint().width(), qPrintable(qobject_cast<QAbstractButton*>(w)->text()));
    }
  }
  const int scrubber = window_->motion_tab()->scrubber()->width();
  qInfo("at 800x600 the frame scrubber is %d px wide", scrubber);
  QVERIFY(scrubber >= 200);
  window_->tabs()->setCurrentWidget(tab_);
  test::screenshot(window_.get(), "studio-photo-800x600.png");
  window_->resize(1200, 820);
}

void PhotoTabTest::shortcuts_are_listed() {
  const auto list = window_->shortcuts();
  QStringList keys;
  for (const auto& [k, what] : list) keys << k + " = " + what;
  const QString all = keys.join('\n');
  qInfo("%s", qPrintable(all));
  for (const char* expected : {"Space", "P = Motion: play / pause", "Ctrl+R = Edit › Reset Face",
                               "Ctrl+Shift+R = Edit › Reset All Faces", "Ctrl+Z", "B = View › Before/After Split",
                               "F1 = Help › Keyboard Shortcuts", "Home / End"})
    QVERIFY2(all.contains(QString::fromUtf8(expected)), expected);
  // The dialog opens from the Help menu with F1 and lists the same rows.
  int rows = -1;
  QTimer::singleShot(0, this, [this, &rows] {
    if (!window_->shortcuts_dialog()) return;
    if (auto* table = window_->shortcuts_dialog()->findChild<QTableWidget*>()) rows = table->rowCount();
    window_->shortcuts_dialog()->reject();
  });
  QTest::keyClick(window_.get(), Qt::Key_F1);  // returns when the dialog has closed
  QCOMPARE(rows, int(window_->shortcuts().size()));
  QVERIFY(!window_->shortcuts_dialog());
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
  // Responsive: the renders run off the UI thread. On it, the drag's node calibrations
  // (75-85 ms each at 12 MP) would stall the heartbeat for seconds; the bound leaves room
  // for a busy test machine.
  QVERIFY2(heartbeat.max_gap_ms() < 1000.0, qPrintable(QString("UI stalled %1 ms").arg(heartbeat.max_gap_ms())));
  tab_->undo_stack()->setClean();
}

EMOTUNE_STUDIO_TEST_MAIN(PhotoTabTest)
#include "test_photo_tab.moc"
