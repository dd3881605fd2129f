#pragma once
// Shared set-up of Studio's QTest programs.
#include <QApplication>
#include <QDir>
#include <QElapsedTimer>
#include <QEventLoop>
#include <QFileInfo>
#include <QSettings>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QString>
#include <QTimer>
#include <QWidget>
#include <algorithm>

#include "emotune/core/resources.h"

namespace emotune::studio::test {

inline QString source_path(const QString& relative) { return QStringLiteral(EMOTUNE_SOURCE_DIR "/") + relative; }
// The shipped files and models, found as Studio finds them (emotune/core/resources.h,
// honouring $EMOTUNE_FACE_MODEL / $EMOTUNE_MOTION_MODELS).
inline QString shipped(const QString& relative, const char* override_variable = nullptr) {
  return QString::fromStdString(emotune::shipped_resource(relative.toStdString(), override_variable).string());
}
inline QString sample_photo() { return shipped("samples/astronaut.png"); }
inline QString face_model_file() { return shipped("face/happiness.yml", "EMOTUNE_FACE_MODEL"); }
inline QString motion_models_dir() { return shipped("motion", "EMOTUNE_MOTION_MODELS"); }

// Before QApplication: a display (offscreen if none).
inline void prepare_environment() {
  if (qEnvironmentVariableIsEmpty("DISPLAY") && qEnvironmentVariableIsEmpty("WAYLAND_DISPLAY") &&
      qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM"))
    qputenv("QT_QPA_PLATFORM", "offscreen");
}

// After QApplication, before any QSettings: settings of this test run only, in a
// temporary folder (removed at exit), so no run sees another's or the user's.
inline void use_test_settings() {
  QStandardPaths::setTestModeEnabled(true);
  static QTemporaryDir settings_dir;
  QSettings::setPath(QSettings::NativeFormat, QSettings::UserScope, settings_dir.path());
  QSettings::setPath(QSettings::IniFormat, QSettings::UserScope, settings_dir.path());
  QApplication::setOrganizationName("EmotuneTests");
  QApplication::setApplicationName("Emotune Studio Tests");
}

// The widget's rectangle in `window` coordinates.
inline QRect geometry_in(const QWidget* widget, const QWidget* window) {
  return QRect(widget->mapTo(window, QPoint(0, 0)), widget->size());
}

// Saves a grab of `widget` to $EMOTUNE_SCREENSHOT_DIR/<name> when that variable is set
// (how docs/studio-*.png are made).
inline void screenshot(QWidget* widget, const QString& name) {
  const QString dir = qEnvironmentVariable("EMOTUNE_SCREENSHOT_DIR");
  if (dir.isEmpty()) return;
  QDir().mkpath(dir);
  widget->grab().save(QDir(dir).filePath(name));
}

// Runs the event loop as the application does (no sleeping in between, unlike QTest::qWait)
// until `done()` is true or `timeout_ms` passed; returns done().
template <typename Predicate>
bool run_until(Predicate done, int timeout_ms) {
  QEventLoop loop;
  QTimer poll;
  QObject::connect(&poll, &QTimer::timeout, &loop, [&] {
    if (done()) loop.quit();
  });
  poll.start(2);
  QTimer::singleShot(timeout_ms, &loop, &QEventLoop::quit);
  if (!done()) loop.exec();
  return done();
}

// Measures how long the UI thread's event loop goes without running a 5 ms timer: the
// longest gap between its ticks is the longest the UI was blocked (plus up to 5 ms).
class Heartbeat : public QObject {
 public:
  Heartbeat() {
    connect(&timer_, &QTimer::timeout, this, [this] {
      if (clock_.isValid()) max_gap_ms_ = std::max(max_gap_ms_, clock_.nsecsElapsed() / 1e6);
      clock_.start();
      ++ticks_;
    });
    timer_.start(5);
  }
  double max_gap_ms() const { return max_gap_ms_; }
  int ticks() const { return ticks_; }

 private:
  QTimer timer_;
  QElapsedTimer clock_;
  double max_gap_ms_ = 0;
  int ticks_ = 0;
};

}  // namespace emotune::studio::test

// main() for a test class: environment first, then the application.
#define EMOTUNE_STUDIO_TEST_MAIN(TestClass)                 \
  int main(int argc, char** argv) {                         \
    emotune::studio::test::prepare_environment();           \
    QApplication app(argc, argv);                           \
    emotune::studio::test::use_test_settings();             \
    TestClass test;                                         \
    return QTest::qExec(&test, argc, argv);                 \
  }
