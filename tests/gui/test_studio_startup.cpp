// Start-up: the sample photo is signalled ready to edit once it is shown with its faces and
// the face model, and `emotune-studio --exit-when-ready` reports that moment and quits
// (tests/bench/startup.sh times it), or fails when the photo cannot be edited.
#include <QProcess>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QtTest>

#include "main_window.h"
#include "photo_tab.h"
#include "studio_test_support.h"

using namespace emotune::studio;

namespace {
constexpr int kTimeoutMs = 120000;

// emotune-studio run with `arguments` (and --exit-when-ready) to its end.
struct StudioRun {
  int exit_code = -1;
  QString output, errors;
};
StudioRun run_studio(const QStringList& arguments) {
  QProcess studio;
  studio.start(QStringLiteral(EMOTUNE_STUDIO_BINARY), QStringList{"--exit-when-ready"} + arguments);
  StudioRun run;
  if (!studio.waitForFinished(kTimeoutMs)) {
    studio.kill();
    studio.waitForFinished();
    return run;
  }
  run.exit_code = studio.exitStatus() == QProcess::NormalExit ? studio.exitCode() : -1;
  run.output = QString::fromLocal8Bit(studio.readAllStandardOutput());
  run.errors = QString::fromLocal8Bit(studio.readAllStandardError());
  return run;
}
}  // namespace

class StudioStartupTest : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void the_sample_is_signalled_ready_to_edit();
  void exit_when_ready_reports_the_time_and_quits();
  void exit_when_ready_fails_for_a_photo_without_faces();
};

void StudioStartupTest::initTestCase() {
  if (!QFileInfo::exists(test::face_model_file()))
    QSKIP("SKIPPED: needs the shipped face model resources/face/happiness.yml");
}

void StudioStartupTest::the_sample_is_signalled_ready_to_edit() {
  MainWindow window(test::sample_photo());
  QSignalSpy opened(window.photo_tab(), &PhotoTab::photo_opened);
  QSignalSpy ready(window.photo_tab(), &PhotoTab::ready_to_edit);
  QVERIFY(ready.wait(kTimeoutMs));
  QCOMPARE(ready.count(), 1);
  QCOMPARE(opened.count(), 1);  // photo_opened came first
  QCOMPARE(QFileInfo(ready.front().front().toString()).fileName(), QString("astronaut.png"));
  QVERIFY(window.photo_tab()->can_edit());
}

void StudioStartupTest::exit_when_ready_reports_the_time_and_quits() {
  const StudioRun run = run_studio({});
  QVERIFY2(run.exit_code == 0, qPrintable(run.errors));
  const QRegularExpressionMatch m = QRegularExpression("astronaut.png ready after (\\d+) ms").match(run.output);
  QVERIFY2(m.hasMatch(), qPrintable(run.output));
  QVERIFY(m.captured(1).toLongLong() > 0);
}

void StudioStartupTest::exit_when_ready_fails_for_a_photo_without_faces() {
  const StudioRun run = run_studio({test::source_path("tests/data/face/no_face.png")});
  QCOMPARE(run.exit_code, 1);
  QVERIFY2(run.errors.contains("cannot be edited"), qPrintable(run.errors));
  QVERIFY(!run.output.contains("ready after"));
}

EMOTUNE_STUDIO_TEST_MAIN(StudioStartupTest)
#include "test_studio_startup.moc"
