#include "batch_tab.h"

#include <QCheckBox>
#include <QDesktopServices>
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QPointer>
#include <QProgressBar>
#include <QSaveFile>
#include <QPushButton>
#include <QSettings>
#include <QSpinBox>
#include <QTableWidget>
#include <QThread>
#include <QUrl>
#include <QVBoxLayout>

#ifdef __linux__
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

#include "emotune/face/batch_editor.h"
#include "message_bar.h"
#include "model_store.h"
#include "strength_control.h"

namespace emotune::studio {

namespace {

QString format_duration(double seconds) {
  const int s = int(seconds + 0.5);
  return s >= 3600 ? QString("%1:%2:%3").arg(s / 3600).arg(s / 60 % 60, 2, 10, QChar('0')).arg(s % 60, 2, 10, QChar('0'))
                   : QString("%1:%2").arg(s / 60).arg(s % 60, 2, 10, QChar('0'));
}

// A folder line edit with a Browse button that remembers its folder under `key`.
QWidget* folder_row(QLineEdit* edit, const QString& key, const QString& title, QWidget* parent) {
  auto* row = new QWidget(parent);
  auto* layout = new QHBoxLayout(row);
  layout->setContentsMargins(0, 0, 0, 0);
  auto* browse = new QPushButton(QObject::tr("Browse…"), row);
  layout->addWidget(edit, 1);
  layout->addWidget(browse);
  edit->setText(QSettings().value(key).toString());
  QObject::connect(browse, &QPushButton::clicked, row, [edit, key, title, row] {
    const QString chosen = QFileDialog::getExistingDirectory(row, title, edit->text());
    if (!chosen.isEmpty()) edit->setText(chosen);
  });
  QObject::connect(edit, &QLineEdit::textChanged, row, [key](const QString& text) { QSettings().setValue(key, text); });
  return row;
}

// The report beside the outputs, one row per photo (CSV: opens in any spreadsheet).
// Written atomically; returns the error, empty on success.
QString write_report(const QString& file, const BatchReport& report) {
  QSaveFile out(file);
  if (!out.open(QIODevice::WriteOnly | QIODevice::Text)) return out.errorString();
  auto quoted = [](QString text) { return '"' + text.replace('"', "\"\"") + '"'; };
  QByteArray text = "input,output,status,faces,reason\n";
  for (const BatchItem& item : report.items) {
    text += (QStringList{quoted(QString::fromStdString(item.input.string())), quoted(QString::fromStdString(item.output.string())),
                         to_string(item.status), QString::number(item.faces), quoted(QString::fromStdString(item.reason))}
                 .join(',') + '\n').toUtf8();
  }
  out.write(text);
  return out.commit() ? QString() : out.errorString();
}

// The engine's reasons for skipping a photo (batch_editor.cpp): its output exists, or a
// cancel came before it started.
bool output_existed(const BatchItem& item) {
  return item.status == BatchStatus::kSkipped && QString::fromStdString(item.reason).startsWith("output exists");
}
bool cancelled_before_start(const BatchItem& item) { return item.status == BatchStatus::kSkipped && item.reason == "cancelled"; }

// Why a photo was not edited, as Studio says it: the engine's "output exists" names the
// command line's --overwrite, which is the Replace existing outputs box here.
QString skip_reason(const BatchItem& item) {
  if (output_existed(item))
    return QObject::tr("output exists: %1 (Replace existing outputs is off)").arg(QString::fromStdString(item.output.string()));
  return QString::fromStdString(item.reason);
}

// A finished batch's photos by what became of them.
struct BatchCounts {
  int total = 0, done = 0, failed = 0;
  int existing = 0;     // skipped: the output exists
  int not_started = 0;  // skipped: cancelled before they started
  int other_skipped = 0;
};
BatchCounts batch_counts(const BatchReport& report) {
  BatchCounts n;
  n.total = int(report.items.size());
  for (const BatchItem& item : report.items) {
    if (item.status == BatchStatus::kDone) ++n.done;
    else if (item.status == BatchStatus::kFailed) ++n.failed;
    else if (cancelled_before_start(item)) ++n.not_started;
    else if (output_existed(item)) ++n.existing;
    else ++n.other_skipped;
  }
  return n;
}

// Lowers the calling thread's CPU priority (Linux nice 10; the engine's worker threads
// inherit it), so that on a busy machine the UI thread is scheduled first.
void lower_thread_priority() {
#ifdef __linux__
  setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 10);
#endif
}

}  // namespace

struct BatchTab::Run {
  std::atomic<bool> cancel{false};
  BatchReport report;
  QString error;  // the batch could not start (bad folders, ...)
};

BatchTab::BatchTab(ModelStore* models, QWidget* parent) : QWidget(parent), models_(models) {
  input_ = new QLineEdit(this);
  input_->setPlaceholderText(tr("Folder of photos (drop one on the window)"));
  output_ = new QLineEdit(this);
  output_->setPlaceholderText(tr("Folder for the edited photos"));
  recursive_ = new QCheckBox(tr("Include subfolders (the output mirrors them)"), this);
  overwrite_ = new QCheckBox(tr("Replace existing outputs"), this);
  overwrite_->setToolTip(tr("Otherwise photos whose output already exists are skipped"));
  strength_ = new StrengthControl(-3.0, 3.0, 0.05, 2, 0.1, this);
  strength_->set_value(1.0);
  strength_->setToolTip(tr("Change of happiness for every face, in standard deviations of the training faces"));
  jobs_ = new QSpinBox(this);
  jobs_->setRange(1, std::max(1, QThread::idealThreadCount() * 2));
  jobs_->setValue(QSettings().value("batch/jobs", std::max(1, QThread::idealThreadCount())).toInt());
  jobs_->setToolTip(tr("Photos edited at once"));
  jobs_->setMaximumWidth(90);

  start_ = new QPushButton(tr("Start"), this);
  start_->setDefault(true);
  cancel_ = new QPushButton(tr("Cancel"), this);
  cancel_->setEnabled(false);
  open_report_ = new QPushButton(tr("Open Report"), this);
  open_report_->setEnabled(false);
  open_output_ = new QPushButton(tr("Open Output Folder"), this);
  open_output_->setEnabled(false);
  progress_ = new QProgressBar(this);
  progress_->setRange(0, 1);
  progress_->reset();  // empty, no text, until a batch runs
  counts_ = new QLabel(tr("Choose the folders and press Start."), this);
  counts_->setWordWrap(true);
  failures_ = new QTableWidget(0, 3, this);
  failures_->setHorizontalHeaderLabels({tr("Photo"), tr("Result"), tr("Why")});
  failures_->horizontalHeader()->setSectionResizeMode(0, QHeaderView::ResizeToContents);
  failures_->horizontalHeader()->setSectionResizeMode(1, QHeaderView::ResizeToContents);
  failures_->horizontalHeader()->setStretchLastSection(true);
  failures_->verticalHeader()->hide();
  failures_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  failures_->setSelectionBehavior(QAbstractItemView::SelectRows);
  failures_->setWordWrap(true);
  message_ = new MessageBar(failures_);

  auto* form = new QFormLayout;
  form->addRow(tr("Input folder"), folder_row(input_, "batch/input_folder", tr("Input folder"), this));
  form->addRow(tr("Output folder"), folder_row(output_, "batch/output_folder", tr("Output folder"), this));
  form->addRow(QString(), recursive_);
  form->addRow(QString(), overwrite_);
  form->addRow(tr("Happiness change"), strength_);
  form->addRow(tr("Jobs"), jobs_);
  auto* buttons = new QHBoxLayout;
  buttons->addWidget(start_);
  buttons->addWidget(cancel_);
  buttons->addStretch(1);
  buttons->addWidget(open_output_);
  buttons->addWidget(open_report_);
  auto* layout = new QVBoxLayout(this);
  layout->addWidget(message_);
  layout->addLayout(form);
  layout->addLayout(buttons);
  layout->addWidget(progress_);
  layout->addWidget(counts_);
  layout->addWidget(new QLabel(tr("Photos not edited"), this));
  layout->addWidget(failures_, 1);

  QSettings settings;
  recursive_->setChecked(settings.value("batch/recursive", false).toBool());
  strength_->set_value(settings.value("batch/strength", 1.0).toDouble());
  connect(start_, &QPushButton::clicked, this, &BatchTab::start);
  connect(cancel_, &QPushButton::clicked, this, &BatchTab::cancel);
  connect(open_report_, &QPushButton::clicked, this, [this] { open_file(report_); });
  connect(open_output_, &QPushButton::clicked, this, [this] { open_file(output_->text().trimmed()); });
  // A message about the settings (a missing folder, ...) goes once they change.
  for (QLineEdit* edit : {input_, output_})
    connect(edit, &QLineEdit::textChanged, this, [this] {
      if (message_->is_error() && !running_) message_->clear();
    });
  connect(jobs_, &QSpinBox::valueChanged, this, [](int jobs) { QSettings().setValue("batch/jobs", jobs); });
}

bool BatchTab::open_file(const QString& path) {
  if (QDesktopServices::openUrl(QUrl::fromLocalFile(path))) return true;
  message_->show_info(tr("No application is set up on this system to open %1 (no desktop launcher such as "
                         "xdg-open was found). Open it yourself: %2").arg(QFileInfo(path).fileName(), QDir::toNativeSeparators(path)));
  return false;
}

BatchTab::~BatchTab() { cancel_and_wait(); }

void BatchTab::set_input_folder(const QString& folder) { input_->setText(folder); }
void BatchTab::set_output_folder(const QString& folder) { output_->setText(folder); }
void BatchTab::set_strength(double delta) { strength_->set_value(delta); }
void BatchTab::set_jobs(int jobs) { jobs_->setValue(jobs); }
void BatchTab::set_recursive(bool on) { recursive_->setChecked(on); }
QString BatchTab::message() const { return message_->shown_text(); }

void BatchTab::set_running(bool on) {
  running_ = on;
  for (QWidget* w : std::initializer_list<QWidget*>{input_, output_, recursive_, overwrite_, strength_, jobs_, start_})
    w->setEnabled(!on);
  cancel_->setEnabled(on);
  if (on) open_report_->setEnabled(false);
}

void BatchTab::on_progress(int done, int total) {
  // The engine's workers post their counts in turn; one finishing later may post a
  // smaller count: the bar and the line below it show the largest so far, alike.
  if (done < progress_->value() && progress_->maximum() == std::max(1, total)) return;
  progress_->setTextVisible(true);
  progress_->setFormat(tr("%v of %m"));
  progress_->setRange(0, std::max(1, total));
  progress_->setValue(done);
  const double elapsed = clock_.elapsed() / 1000.0;
  QString text = tr("%1 of %2 photos processed · %3 elapsed").arg(done).arg(total).arg(format_duration(elapsed));
  if (done > 0 && done < total) text += tr(" · about %1 left").arg(format_duration(elapsed / done * (total - done)));
  counts_->setText(text);
  emit progressed(done, total);
}

void BatchTab::on_not_edited(const QString& file, const QString& result, const QString& reason) {
  const int row = failures_->rowCount();
  failures_->insertRow(row);
  auto* name = new QTableWidgetItem(QDir(input_->text()).relativeFilePath(file));
  name->setToolTip(file);
  failures_->setItem(row, 0, name);
  failures_->setItem(row, 1, new QTableWidgetItem(result));
  auto* why = new QTableWidgetItem(reason);
  why->setToolTip(reason);
  failures_->setItem(row, 2, why);
}

bool BatchTab::start() {
  if (running_) return false;
  const auto detector = models_->landmark_detector();
  if (!models_->is_loaded() || !detector || !models_->face_model()) {
    message_->show_error(models_->is_loaded() ? tr("Cannot edit photos: %1").arg(models_->face_error())
                                              : tr("The models are still loading; start again in a moment."));
    return false;
  }
  const QString input = input_->text().trimmed(), output = output_->text().trimmed();
  if (input.isEmpty() || output.isEmpty()) {
    message_->show_error(tr("Choose an input folder and an output folder."));
    return false;
  }
  BatchSettings settings;
  settings.delta = strength_->value();
  settings.recursive = recursive_->isChecked();
  settings.jobs = jobs_->value();
  settings.overwrite = overwrite_->isChecked();
  try {
    check_batch(input.toStdString(), output.toStdString(), settings);
  } catch (const std::exception& e) {
    message_->show_error(QString::fromLocal8Bit(e.what()));
    return false;
  }
  QSettings().setValue("batch/recursive", settings.recursive);
  QSettings().setValue("batch/strength", settings.delta);

  failures_->setRowCount(0);
  message_->show_info(QString());
  report_.clear();
  counts_->setText(tr("Looking for photos…"));
  progress_->setTextVisible(false);
  progress_->setRange(0, 0);  // busy until the first count arrives
  set_running(true);
  clock_.start();
  auto run = std::make_shared<Run>();
  run_ = run;
  const auto model = models_->face_model();
  QPointer<BatchTab> self(this);
  thread_ = QThread::create([run, input, output, settings, model, detector, self] {
    lower_thread_priority();
    try {
      run->report = run_batch(input.toStdString(), output.toStdString(), settings, model, *detector,
                              [run, self](std::size_t done, std::size_t total) {
                                // Called on the engine's workers: hand the counts to the UI thread.
                                QMetaObject::invokeMethod(self, [self, done, total] {
                                  if (self) self->on_progress(int(done), int(total));
                                }, Qt::QueuedConnection);
                              },
                              &run->cancel,
                              [self](const BatchItem& item) {
                                // Photos not edited are listed as they happen, not when the batch ends.
                                if (item.status == BatchStatus::kDone) return;
                                const QString file = QString::fromStdString(item.input.string());
                                const QString result = item.status == BatchStatus::kFailed ? tr("failed") : tr("skipped");
                                const QString reason = skip_reason(item);
                                QMetaObject::invokeMethod(self, [self, file, result, reason] {
                                  if (self) self->on_not_edited(file, result, reason);
                                }, Qt::QueuedConnection);
                              });
    } catch (const std::exception& e) {
      run->error = QString::fromLocal8Bit(e.what());
    }
    QMetaObject::invokeMethod(self, [self, run] {
      if (self) self->on_finished(run);
    }, Qt::QueuedConnection);
  });
  connect(thread_, &QThread::finished, thread_, &QObject::deleteLater);
  thread_->start();
  return true;
}

void BatchTab::cancel() {
  if (!running_ || !run_) return;
  run_->cancel = true;
  cancel_->setEnabled(false);
  counts_->setText(counts_->text() + tr(" · cancelling after the photos in progress…"));
}

void BatchTab::cancel_and_wait() {
  if (!thread_) return;
  if (run_) run_->cancel = true;
  thread_->wait();
}

void BatchTab::on_finished(std::shared_ptr<Run> run) {
  if (run != run_) return;
  thread_->wait();  // it has only its return left
  thread_ = nullptr;  // deletes itself
  set_running(false);
  if (!run->error.isEmpty()) {
    progress_->setRange(0, 1);
    progress_->reset();
    counts_->clear();
    message_->show_error(run->error);
    emit finished(0, 0, 0, false);
    return;
  }
  const BatchReport& report = run->report;  // its photos not edited are listed already (queued before this call)
  const BatchCounts n = batch_counts(report);
  // The bar shows the photos the batch worked on: after a cancel, fewer than all.
  progress_->setTextVisible(true);
  progress_->setRange(0, std::max(1, n.total));
  progress_->setValue(n.total - n.not_started);
  progress_->setFormat(report.cancelled ? tr("%v of %m · cancelled") : tr("%v of %m"));
  QString summary = tr("%1 edited · %2 failed").arg(n.done).arg(n.failed);
  if (n.existing > 0) summary += tr(" · %1 skipped (output exists; turn on Replace existing outputs to redo them)").arg(n.existing);
  if (n.other_skipped > 0) summary += tr(" · %1 skipped (why: in the table)").arg(n.other_skipped);
  if (n.not_started > 0) summary += tr(" · %1 not started (cancelled)").arg(n.not_started);
  summary += tr(" · %1").arg(format_duration(clock_.elapsed() / 1000.0));
  counts_->setText(report.cancelled ? tr("Cancelled after %1 of %2 photos: %3").arg(n.total - n.not_started).arg(n.total).arg(summary)
                                    : summary);
  const QString report_file = QDir(output_->text().trimmed()).filePath("emotune-batch-report.csv");
  const QString error = write_report(report_file, report);
  if (error.isEmpty()) {
    report_ = report_file;
    open_report_->setEnabled(true);
  } else {
    message_->show_error(tr("Could not write the report %1: %2").arg(report_file, error));
  }
  open_output_->setEnabled(true);
  if (report.items.empty()) message_->show_info(tr("No photos found in %1.").arg(input_->text()));
  emit finished(n.done, n.failed, n.existing + n.other_skipped + n.not_started, report.cancelled);
}

}  // namespace emotune::studio
