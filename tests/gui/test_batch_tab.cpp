// Batch tab: 5 photos (one unreadable) through the batch engine on a worker thread; the
// failure is listed with its reason; a second run cancelled after the first photo reports
// every photo; the UI thread keeps running meanwhile (heartbeat gap measured and printed).
#include <QElapsedTimer>
#include <QLabel>
#include <QProgressBar>
#include <QPushButton>
#include <QRegularExpression>
#include <QSpinBox>
#include <QLineEdit>
#include <QSignalSpy>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTimer>
#include <QtTest>

#include "batch_tab.h"
#include "main_window.h"
#include "photo_tab.h"
#include "model_store.h"
#include "studio_test_support.h"

using namespace emotune::studio;

namespace {

constexpr int kTimeoutMs = 240000;

// The CSV report's data rows.
QStringList report_rows(const QString& file) {
  QFile f(file);
  if (!f.open(QIODevice::ReadOnly | QIODevice::Text)) return {};
  QStringList rows = QString::fromUtf8(f.readAll()).split('\n', Qt::SkipEmptyParts);
  if (!rows.isEmpty()) rows.removeFirst();
  return rows;
}

}  // namespace

class BatchTabTest : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void nothing_is_counted_before_a_run();
  void five_photos_one_failure();
  void a_rerun_says_why_it_skips();
  void cancel_reports_the_rest();
  void open_report_says_when_nothing_can_open_it();
  void bad_folders_are_refused();
  void remembers_the_job_count();

 private:
  std::unique_ptr<MainWindow> window_;
  BatchTab* tab_ = nullptr;
  QTemporaryDir dir_;
  QString input_;
};

void BatchTabTest::initTestCase() {
  if (!QFileInfo::exists(test::face_model_file()))
    QSKIP("SKIPPED: needs the shipped face model resources/face/happiness.yml (not committed yet)");
  input_ = dir_.filePath("in");
  QVERIFY(QDir().mkpath(input_));
  for (int i = 1; i <= 4; ++i) QVERIFY(QFile::copy(test::sample_photo(), QString("%1/photo_%2.png").arg(input_).arg(i)));
  QFile broken(input_ + "/photo_5.jpg");
  QVERIFY(broken.open(QIODevice::WriteOnly));
  broken.write("not a photo");
  broken.close();

  window_ = std::make_unique<MainWindow>(test::sample_photo());
  window_->resize(1200, 820);
  window_->show();
  window_->tabs()->setCurrentWidget(window_->batch_tab());
  tab_ = window_->batch_tab();
  QTRY_VERIFY_WITH_TIMEOUT(window_->models()->is_loaded(), kTimeoutMs);
  QVERIFY2(window_->models()->face_model(), qPrintable(window_->models()->face_error()));
  QTRY_VERIFY_WITH_TIMEOUT(window_->photo_tab()->has_photo(), kTimeoutMs);  // start-up work done
}

void BatchTabTest::nothing_is_counted_before_a_run() {
  qInfo("before a run the bar reads '%s'", qPrintable(tab_->progress_bar()->text()));
  QVERIFY(tab_->progress_bar()->text().isEmpty());
  QVERIFY(!tab_->counts_label()->text().contains(QRegularExpression("\\d")));
}

void BatchTabTest::five_photos_one_failure() {
  const QString output = dir_.filePath("out");
  tab_->set_input_folder(input_);
  tab_->set_output_folder(output);
  tab_->set_strength(1.0);
  tab_->set_jobs(2);
  QSignalSpy finished(tab_, &BatchTab::finished);
  QSignalSpy progressed(tab_, &BatchTab::progressed);
  test::Heartbeat heartbeat;
  QElapsedTimer clock;
  clock.start();
  QVERIFY2(tab_->start(), qPrintable(tab_->message()));
  QVERIFY(tab_->running());
  QVERIFY(test::run_until([this] { return !tab_->running(); }, kTimeoutMs));
  QCOMPARE(finished.count(), 1);
  qInfo("batch of 5 photos (jobs 2): %.2f s; UI heartbeat (5 ms timer): max gap %.1f ms over %d ticks",
        clock.elapsed() / 1000.0, heartbeat.max_gap_ms(), heartbeat.ticks());
  const QList<QVariant> result = finished.first();
  QCOMPARE(result[0].toInt(), 4);  // edited
  QCOMPARE(result[1].toInt(), 1);  // failed
  QCOMPARE(result[3].toBool(), false);
  QVERIFY(progressed.count() >= 5);
  QCOMPARE(tab_->progress_bar()->value(), 5);
  QCOMPARE(tab_->failures()->rowCount(), 1);
  QCOMPARE(tab_->failures()->item(0, 0)->text(), QString("photo_5.jpg"));
  QCOMPARE(tab_->failures()->item(0, 1)->text(), QString("failed"));
  const QString reason = tab_->failures()->item(0, 2)->text();
  qInfo("failure reason: %s", qPrintable(reason));
  QVERIFY(reason.contains("photo_5.jpg"));
  for (int i = 1; i <= 4; ++i) QVERIFY(QFileInfo::exists(QString("%1/photo_%2.png").arg(output).arg(i)));
  QVERIFY(!QFileInfo::exists(output + "/photo_5.jpg"));
  QCOMPARE(report_rows(tab_->report_file()).size(), 5);
  QCOMPARE(QFileInfo(input_ + "/photo_1.png").size(), QFileInfo(test::sample_photo()).size());  // inputs untouched
  QCOMPARE(tab_->progress_bar()->text(), QString("5 of 5"));
  QVERIFY(tab_->counts_label()->text().startsWith("4 edited · 1 failed"));
  test::screenshot(window_.get(), "studio-batch.png");
}

// The same folders again: the four outputs exist, so they are skipped, and the table and
// the summary say why.
void BatchTabTest::a_rerun_says_why_it_skips() {
  QSignalSpy finished(tab_, &BatchTab::finished);
  QVERIFY(tab_->start());
  QVERIFY(test::run_until([this] { return !tab_->running(); }, kTimeoutMs));
  QCOMPARE(finished.first()[2].toInt(), 4);  // skipped
  const QString summary = tab_->counts_label()->text();
  qInfo("rerun: %s", qPrintable(summary));
  QVERIFY(summary.contains("4 skipped (output exists"));
  QCOMPARE(tab_->failures()->rowCount(), 5);
  int skipped = 0;
  for (int row = 0; row < 5; ++row)
    if (tab_->failures()->item(row, 1)->text() == "skipped") {
      ++skipped;
      QVERIFY(tab_->failures()->item(row, 2)->text().startsWith("output exists"));
    }
  QCOMPARE(skipped, 4);
  test::screenshot(window_.get(), "studio-batch-rerun.png");
}

void BatchTabTest::cancel_reports_the_rest() {
  const QString output = dir_.filePath("out-cancelled");
  tab_->set_output_folder(output);
  tab_->set_jobs(1);
  QSignalSpy finished(tab_, &BatchTab::finished);
  // Cancel as soon as the first photo is done: the others are reported, not lost.
  connect(tab_, &BatchTab::progressed, tab_, [this](int done, int) {
    if (done >= 1) tab_->cancel();
  }, Qt::SingleShotConnection);
  QVERIFY(tab_->start());
  QVERIFY(test::run_until([this] { return !tab_->running(); }, kTimeoutMs));
  QCOMPARE(finished.count(), 1);
  const QList<QVariant> result = finished.first();
  QCOMPARE(result[3].toBool(), true);  // cancelled
  const int edited = result[0].toInt(), failed = result[1].toInt(), skipped = result[2].toInt();
  qInfo("cancelled run: %d edited, %d failed, %d skipped", edited, failed, skipped);
  QCOMPARE(edited + failed + skipped, 5);
  QVERIFY(skipped >= 1);
  QVERIFY(edited < 4);
  const QStringList rows = report_rows(tab_->report_file());
  QCOMPARE(rows.size(), 5);
  QVERIFY(rows.filter("skipped").size() == skipped);
  // The bar counts the photos worked on, not all of them, and says it was cancelled.
  const int worked = edited + failed;
  qInfo("after the cancel the bar reads '%s', the line '%s'", qPrintable(tab_->progress_bar()->text()),
        qPrintable(tab_->counts_label()->text()));
  QCOMPARE(tab_->progress_bar()->value(), worked);
  QVERIFY(tab_->progress_bar()->text().startsWith(QString("%1 of 5").arg(worked)));
  QVERIFY(tab_->counts_label()->text().startsWith(QString("Cancelled after %1 of 5 photos").arg(worked)));
  // Nothing half written: every file in the output is a finished photo or the report.
  for (const QFileInfo& f : QDir(output).entryInfoList(QDir::Files | QDir::Hidden))
    QVERIFY2(f.fileName() == "emotune-batch-report.csv" || f.fileName().startsWith("photo_"), qPrintable(f.fileName()));
}

// Without a desktop launcher (no xdg-open on the PATH) the buttons say where the file is.
void BatchTabTest::open_report_says_when_nothing_can_open_it() {
  const QByteArray path = qgetenv("PATH");
  QTemporaryDir empty;
  qputenv("PATH", empty.path().toUtf8());
  QVERIFY(tab_->open_report_button()->isEnabled());
  QTest::mouseClick(tab_->open_report_button(), Qt::LeftButton);
  qInfo("Open Report without a launcher: %s", qPrintable(tab_->message()));
  QVERIFY(tab_->message().contains(tab_->report_file()));
  QTest::mouseClick(tab_->open_output_button(), Qt::LeftButton);
  QVERIFY(tab_->message().contains("out-cancelled"));
  qputenv("PATH", path);
}

void BatchTabTest::bad_folders_are_refused() {
  tab_->set_input_folder(dir_.filePath("missing"));
  tab_->set_output_folder(dir_.filePath("out2"));
  const QRect input_at = test::geometry_in(tab_->input_edit(), window_.get());
  QVERIFY(!tab_->start());
  qInfo("missing input: %s", qPrintable(tab_->message()));
  QVERIFY(tab_->message().contains("missing"));
  QCOMPARE(test::geometry_in(tab_->input_edit(), window_.get()), input_at);  // the message moved nothing
  tab_->set_input_folder(input_);  // fixed: the message goes
  QVERIFY(tab_->message().isEmpty());
  tab_->set_input_folder(input_);
  tab_->set_output_folder(input_);
  QVERIFY(!tab_->start());
  qInfo("output = input: %s", qPrintable(tab_->message()));
  QVERIFY(!tab_->message().isEmpty());
}

void BatchTabTest::remembers_the_job_count() {
  tab_->set_jobs(3);
  window_.reset();
  window_ = std::make_unique<MainWindow>(test::sample_photo());
  QCOMPARE(window_->batch_tab()->findChild<QSpinBox*>()->value(), 3);
}

EMOTUNE_STUDIO_TEST_MAIN(BatchTabTest)
#include "test_batch_tab.moc"
