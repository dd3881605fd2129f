#pragma once
// The Batch tab: edit every photo of a folder (optionally its subfolders) at one strength,
// on a worker thread, with progress, time left, cancel, and a table of the photos not
// edited (failed or skipped) with the reason.
#include <QElapsedTimer>
#include <QString>
#include <QWidget>
#include <atomic>
#include <memory>

class QCheckBox;
class QLabel;
class QLineEdit;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QTableWidget;
class QThread;

namespace emotune::studio {

class MessageBar;
class ModelStore;
class StrengthControl;

class BatchTab : public QWidget {
  Q_OBJECT
 public:
  explicit BatchTab(ModelStore* models, QWidget* parent = nullptr);
  ~BatchTab() override;  // cancels and waits for a running batch

  void set_input_folder(const QString& folder);
  void set_output_folder(const QString& folder);
  void set_strength(double delta);
  void set_jobs(int jobs);
  void set_recursive(bool on);
  // Starts the batch with the settings shown; false (with a message) when they are not
  // valid or the models are not loaded.
  bool start();
  // Asks the running batch to stop after the photos in progress; finished() follows.
  void cancel();
  void cancel_and_wait();
  bool running() const { return running_; }

  QProgressBar* progress_bar() const { return progress_; }
  QLabel* counts_label() const { return counts_; }
  // The photos not edited: photo, result (failed / skipped), why.
  QTableWidget* failures() const { return failures_; }
  QPushButton* open_report_button() const { return open_report_; }
  QPushButton* open_output_button() const { return open_output_; }
  QLineEdit* input_edit() const { return input_; }
  QString message() const;
  QString report_file() const { return report_; }

 signals:
  void progressed(int done, int total);
  // skipped: the photos whose output existed and those a cancel left unstarted.
  void finished(int succeeded, int failed, int skipped, bool cancelled);

 private:
  struct Run;
  void on_progress(int done, int total);
  void on_not_edited(const QString& file, const QString& result, const QString& reason);
  // Opens `path` with the desktop's application for it; says so when there is none.
  bool open_file(const QString& path);
  void on_finished(std::shared_ptr<Run> run);
  void set_running(bool on);

  ModelStore* models_;
  QLineEdit *input_, *output_;
  QCheckBox *recursive_, *overwrite_;
  StrengthControl* strength_;
  QSpinBox* jobs_;
  QPushButton *start_, *cancel_, *open_report_, *open_output_;
  QProgressBar* progress_;
  QLabel* counts_;
  QTableWidget* failures_;
  MessageBar* message_;
  QThread* thread_ = nullptr;  // the running batch, deleted when it ends
  std::shared_ptr<Run> run_;
  QElapsedTimer clock_;
  bool running_ = false;
  QString report_;
};

}  // namespace emotune::studio
