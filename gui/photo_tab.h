#pragma once
// The Photo tab: one photo, a happiness slider per face with a live preview, compare,
// overlay, undo/redo, save with metadata.
#include <QFutureWatcher>
#include <QString>
#include <QWidget>
#include <memory>
#include <optional>
#include <vector>

class QComboBox;
class QLabel;
class QPushButton;
class QUndoStack;

namespace emotune::studio {

class ImageView;
class ModelStore;
class PhotoDocument;
class StrengthControl;
class LatestOnlyRunner;
class MessageBar;

class PhotoTab : public QWidget {
  Q_OBJECT
 public:
  // Slider and spin box range of the happiness change, in z-score units.
  static constexpr double kMaxDelta = 3.0;

  explicit PhotoTab(ModelStore* models, QWidget* parent = nullptr);
  ~PhotoTab() override;

  // Opens `file` off the UI thread (after the models are loaded); photo_opened() or a
  // message in the tab follows.
  void open(const QString& file);
  bool has_photo() const { return document_ != nullptr; }
  bool has_faces() const;
  bool can_edit() const;  // faces, and the face model to edit them
  QString file() const;
  // Save: to the last Save As target, else asks (as Save As). Never over the opened photo.
  bool save();
  bool save_as();
  // Saves to `file` without asking (overwrites an existing file other than the input).
  bool save_to(const QString& file);
  // All faces back to their detected happiness (one undoable step).
  void reset();
  // The selected face back to its detected happiness (one undoable step).
  void reset_face();
  // An edit that is neither saved nor all zero (what confirm_discard asks about).
  bool has_unsaved_edit() const;
  // What Save As offers: <name>_edited.<ext> in the folder last saved to, else in the
  // user's pictures folder (else home).
  QString suggested_save_path() const;
  // Asks to save unsaved edits; false when the user cancels.
  bool confirm_discard();

  QUndoStack* undo_stack() const { return undo_; }
  ImageView* view() const { return view_; }
  StrengthControl* strength_control() const { return strength_; }
  // "happiness <now> → <reached>", and when the face falls short of the request, what was
  // asked and that this face cannot get there. The reached value follows the slider
  // shortly after each step (measured on a worker thread).
  QString strength_text() const;
  // The reached happiness the label shows, once measured for the selected face's change.
  std::optional<double> shown_reached() const { return shown_reached_; }
  bool reach_busy() const;
  QComboBox* face_picker() const { return face_picker_; }
  QPushButton* reset_face_button() const { return reset_button_; }
  QPushButton* reset_all_button() const { return reset_all_button_; }
  int selected_face() const { return face_; }
  QString message() const;  // the tab's current message (errors, no face)
  MessageBar* message_bar() const { return message_; }
  const std::vector<double>& deltas() const { return deltas_; }
  bool preview_busy() const;
  void select_face(int face);
  // Zooms the view onto the selected face.
  void zoom_to_face();
  // Sets face `face`'s change as an undoable step (what the slider does on release).
  void set_delta(int face, double delta);

 signals:
  void photo_opened(const QString& file);
  // After photo_opened, when the photo shown has faces and the face model to edit them.
  void ready_to_edit(const QString& file);
  void photo_changed();  // opened, edited (each undo step), saved, failed
  void preview_updated();  // a new render is on screen
  void preview_idle();     // and no render is pending
  void reach_shown();      // the label shows a newly measured reached happiness
  void status_message(const QString& text);

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  void start_open(const QString& file);
  void show_document(std::shared_ptr<PhotoDocument> document);
  // Renders `deltas` on the worker; `draft` (the slider being dragged) resamples bilinearly.
  void preview(const std::vector<double>& deltas, bool draft = false);
  void measure_reach();  // the selected face's reached happiness, then show_strength()
  void on_strength_changed(double delta);
  void show_strength();
  void commit();
  void apply(const std::vector<double>& deltas);  // from undo/redo: deltas and UI
  void sync_controls();

  ModelStore* models_;
  ImageView* view_;
  StrengthControl* strength_;
  QComboBox* face_picker_;
  MessageBar* message_;
  QLabel* strength_label_;
  QPushButton *reset_button_, *reset_all_button_;
  QUndoStack* undo_;
  LatestOnlyRunner* renderer_;
  LatestOnlyRunner* reach_;  // measures reached happiness beside the renders
  std::optional<double> shown_reached_;
  struct Reached {
    int face;
    double delta, strength;
    bool measured;
  };
  std::optional<Reached> reached_;  // the last measurement
  struct Opened;
  QFutureWatcher<std::shared_ptr<Opened>> opener_;
  QString opening_, waiting_for_models_, save_target_;
  std::shared_ptr<PhotoDocument> document_;
  std::vector<double> deltas_, committed_;
  int face_ = 0;
  bool draft_requested_ = false;  // the last render asked for was a drag's draft
};

}  // namespace emotune::studio
