#include "photo_tab.h"

#include <QApplication>
#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QKeyEvent>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QPushButton>
#include <QSettings>
#include <QStandardPaths>
#include <QUndoStack>
#include <QVBoxLayout>
#include <QtConcurrent>
#include <cmath>

#include "image_view.h"
#include "model_store.h"
#include "photo_document.h"
#include "strength_control.h"
#include "latest_only_runner.h"
#include "message_bar.h"

namespace emotune::studio {

namespace {

constexpr int kThumbnail = 40;  // face picker icons, pixels

// One committed change of the per-face happiness changes; undo restores the previous set.
class EditCommand : public QUndoCommand {
 public:
  EditCommand(const QString& text, std::vector<double> before, std::vector<double> after,
              std::function<void(const std::vector<double>&)> apply)
      : QUndoCommand(text), before_(std::move(before)), after_(std::move(after)), apply_(std::move(apply)) {}
  void undo() override { apply_(before_); }
  void redo() override { apply_(after_); }

 private:
  std::vector<double> before_, after_;
  std::function<void(const std::vector<double>&)> apply_;
};

}  // namespace

struct PhotoTab::Opened {
  std::shared_ptr<PhotoDocument> document;
  QString error;
};

PhotoTab::PhotoTab(ModelStore* models, QWidget* parent) : QWidget(parent), models_(models) {
  view_ = new ImageView(this);
  undo_ = new QUndoStack(this);
  renderer_ = new LatestOnlyRunner(this);
  reach_ = new LatestOnlyRunner(this);

  message_ = new MessageBar(view_);

  face_picker_ = new QComboBox(this);
  face_picker_->setToolTip(tr("The face the slider edits, numbered in reading order (or click a face in the photo)"));
  face_picker_->setSizeAdjustPolicy(QComboBox::AdjustToContents);
  face_picker_->setIconSize(QSize(kThumbnail, kThumbnail));
  strength_ = new StrengthControl(-kMaxDelta, kMaxDelta, 0.01, 2, 0.1, this);
  strength_->setToolTip(tr("Change of happiness, in standard deviations of the training faces' happiness"));
  strength_->spin_box()->setPrefix(QStringLiteral("Δ "));
  strength_label_ = new QLabel(this);
  strength_label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  reset_button_ = new QPushButton(tr("Reset Face"), this);
  reset_button_->setToolTip(tr("The selected face back to the photo as taken (Ctrl+R)"));
  reset_all_button_ = new QPushButton(tr("Reset All Faces"), this);
  reset_all_button_->setToolTip(tr("Every face back to the photo as taken (Ctrl+Shift+R)"));

  // Two rows, so that the tab fits an 800 pixel wide window: the slider with the face it
  // edits, then what it does and the resets.
  auto* slider_row = new QHBoxLayout;
  slider_row->addWidget(face_picker_);
  slider_row->addSpacing(8);
  slider_row->addWidget(new QLabel(tr("Sadder"), this));
  slider_row->addWidget(strength_, 1);
  slider_row->addWidget(new QLabel(tr("Happier"), this));
  auto* status_row = new QHBoxLayout;
  status_row->addWidget(strength_label_, 1);
  status_row->addWidget(reset_button_);
  status_row->addWidget(reset_all_button_);
  auto* layout = new QVBoxLayout(this);
  layout->addWidget(view_, 1);
  layout->addLayout(slider_row);
  layout->addLayout(status_row);

  connect(strength_, &StrengthControl::changed, this, &PhotoTab::on_strength_changed);
  connect(strength_, &StrengthControl::committed, this, &PhotoTab::commit);
  connect(face_picker_, &QComboBox::currentIndexChanged, this, &PhotoTab::select_face);
  connect(view_, &ImageView::face_clicked, this, &PhotoTab::select_face);
  connect(reset_button_, &QPushButton::clicked, this, &PhotoTab::reset_face);
  connect(reset_all_button_, &QPushButton::clicked, this, &PhotoTab::reset);
  connect(undo_, &QUndoStack::indexChanged, this, &PhotoTab::photo_changed);
  connect(undo_, &QUndoStack::cleanChanged, this, &PhotoTab::photo_changed);
  connect(renderer_, &LatestOnlyRunner::idle, this, &PhotoTab::preview_idle);
  connect(&opener_, &QFutureWatcher<std::shared_ptr<Opened>>::finished, this, [this] {
    const std::shared_ptr<Opened> opened = opener_.result();
    const QString file = opening_;
    opening_.clear();
    if (!opened->document) {
      message_->show_error(opened->error);
      emit status_message(tr("Could not open %1").arg(QFileInfo(file).fileName()));
      emit photo_changed();
      return;
    }
    show_document(opened->document);
    emit photo_opened(file);
    if (can_edit()) emit ready_to_edit(file);
  });
  connect(models_, &ModelStore::loaded, this, [this] {
    if (!waiting_for_models_.isEmpty()) start_open(std::exchange(waiting_for_models_, QString()));
  });
  qApp->installEventFilter(this);
  sync_controls();
  message_->show_info(tr("Open a photo (Ctrl+O) or drop one here."));
}

PhotoTab::~PhotoTab() {
  qApp->removeEventFilter(this);
  undo_->disconnect(this);  // its clear() while it is destroyed is no edit
  opener_.waitForFinished();
}

bool PhotoTab::has_faces() const { return document_ && document_->face_count() > 0; }
bool PhotoTab::can_edit() const { return document_ && document_->can_edit(); }
QString PhotoTab::file() const { return document_ ? document_->file() : QString(); }
QString PhotoTab::message() const { return message_->shown_text(); }
bool PhotoTab::preview_busy() const { return renderer_->busy(); }
bool PhotoTab::reach_busy() const { return reach_->busy(); }
QString PhotoTab::strength_text() const { return strength_label_->text(); }

void PhotoTab::open(const QString& file) {
  if (!confirm_discard()) return;
  if (!models_->is_loaded()) {
    waiting_for_models_ = file;
    message_->show_info(tr("Loading models… %1 opens when they are ready.").arg(QFileInfo(file).fileName()));
    return;
  }
  start_open(file);
}

void PhotoTab::start_open(const QString& file) {
  if (opener_.isRunning()) opener_.waitForFinished();
  const auto detector = models_->landmark_detector();
  if (!detector) {
    message_->show_error(tr("Cannot look for faces: %1").arg(models_->face_error()));
    return;
  }
  opening_ = file;
  message_->show_info(tr("Opening %1 and looking for faces…").arg(QFileInfo(file).fileName()));
  const auto model = models_->face_model();
  opener_.setFuture(QtConcurrent::run([file, detector, model] {
    auto opened = std::make_shared<Opened>();
    try {
      opened->document = PhotoDocument::open(file, *detector, model);
    } catch (const std::exception& e) {
      opened->error = QString::fromLocal8Bit(e.what());
    }
    return opened;
  }));
}

void PhotoTab::show_document(std::shared_ptr<PhotoDocument> document) {
  renderer_->drop_pending();
  reach_->drop_pending();
  reached_.reset();
  document_ = std::move(document);
  deltas_.assign(document_->face_count(), 0.0);
  committed_ = deltas_;
  face_ = 0;
  save_target_.clear();
  undo_->clear();
  view_->set_images(document_->original(), document_->original());
  {
    const QSignalBlocker block(face_picker_);
    face_picker_->clear();
    for (int i = 0; i < document_->face_count(); ++i)
      face_picker_->addItem(QPixmap::fromImage(document_->thumbnail(i, kThumbnail)),
                            tr("Face %1 of %2").arg(i + 1).arg(document_->face_count()));
  }
  view_->set_faces(document_->faces(), 0);
  const QString name = QFileInfo(document_->file()).fileName();
  if (document_->face_count() == 0)
    message_->show_error(tr("No face found in %1. Emotune needs a face seen roughly from the front, at least "
                            "about 80 pixels wide; the photo is shown unedited.").arg(name));
  else if (!document_->can_edit())
    message_->show_error(tr("%1: faces found, but editing is unavailable: %2").arg(name, models_->face_error()));
  else
    message_->show_info(QString());
  sync_controls();
  emit status_message(tr("Opened %1: %n face(s)", nullptr, document_->face_count()).arg(name));
  emit photo_changed();
}

void PhotoTab::sync_controls() {
  const bool editable = document_ && document_->can_edit();
  for (QWidget* w : std::initializer_list<QWidget*>{strength_, face_picker_, reset_button_, reset_all_button_}) w->setEnabled(editable);
  face_picker_->setVisible(document_ && document_->face_count() > 1);
  reset_all_button_->setVisible(document_ && document_->face_count() > 1);
  if (!editable || face_ >= int(deltas_.size())) {
    strength_label_->clear();
    strength_->set_value(0);
    return;
  }
  {
    const QSignalBlocker block(face_picker_);
    strength_->set_value(deltas_[face_]);
    face_picker_->setCurrentIndex(face_);
  }
  show_strength();
}

void PhotoTab::select_face(int face) {
  if (!document_ || face < 0 || face >= document_->face_count()) return;
  face_ = face;
  view_->set_faces(document_->faces(), face_);
  sync_controls();
}

void PhotoTab::zoom_to_face() {
  if (document_ && face_ < document_->face_count()) view_->zoom_to(view_->faces()[face_].box);
}

void PhotoTab::on_strength_changed(double delta) {
  if (face_ >= int(deltas_.size())) return;
  deltas_[face_] = delta;
  show_strength();
  preview(deltas_, strength_->dragging());
}

void PhotoTab::show_strength() {
  const double detected = document_->strength(face_), delta = deltas_[size_t(face_)], asked = detected + delta;
  // A change counts as reached within a tenth of it (and 0.1): the closed loop's tolerance.
  const double tolerance = std::max(0.1, 0.1 * std::abs(delta));
  shown_reached_.reset();
  QString text;
  if (delta == 0) {
    text = tr("happiness %1").arg(detected, 0, 'f', 2);
  } else if (reached_ && reached_->face == face_ && reached_->delta == delta) {
    if (!reached_->measured) {
      text = tr("happiness %1 → %2 asked (not measurable on this face)").arg(detected, 0, 'f', 2).arg(asked, 0, 'f', 2);
    } else {
      shown_reached_ = reached_->strength;
      const bool short_of_it = delta > 0 ? reached_->strength < asked - tolerance : reached_->strength > asked + tolerance;
      text = short_of_it ? tr("happiness %1 → %2 · asked %3: this face cannot get there")
                               .arg(detected, 0, 'f', 2).arg(reached_->strength, 0, 'f', 2).arg(asked, 0, 'f', 2)
                         : tr("happiness %1 → %2").arg(detected, 0, 'f', 2).arg(reached_->strength, 0, 'f', 2);
    }
  } else {
    text = tr("happiness %1 → %2 asked, measuring…").arg(detected, 0, 'f', 2).arg(asked, 0, 'f', 2);
    measure_reach();
  }
  strength_label_->setText(text);
}

void PhotoTab::measure_reach() {
  if (!document_ || !document_->can_edit()) return;
  std::shared_ptr<const PhotoDocument> document = document_;
  const int face = face_;
  const double delta = deltas_[size_t(face)];
  reach_->request([this, document, face, delta]() -> std::function<void()> {
    std::optional<double> strength;
    try {
      strength = document->reached_strength(face, delta);
    } catch (const std::exception&) {
      // Not measurable: said so in the label.
    }
    return [this, document, face, delta, strength] {
      if (document != document_) return;
      reached_ = Reached{face, delta, strength.value_or(0.0), strength.has_value()};
      if (face == face_ && face_ < int(deltas_.size()) && deltas_[size_t(face)] == delta) {
        show_strength();
        emit reach_shown();
      }
    };
  });
}

void PhotoTab::preview(const std::vector<double>& deltas, bool draft) {
  if (!document_ || !document_->can_edit()) return;
  draft_requested_ = draft;
  std::shared_ptr<const PhotoDocument> document = document_;
  renderer_->request([this, document, deltas, draft]() -> std::function<void()> {
    QImage image = document->render(deltas, draft);
    return [this, document, image = std::move(image)] {
      if (document != document_) return;  // a photo opened since
      // Shown even when newer requests are pending: it is closer than what is on screen.
      view_->set_edited(image, document->editable_region());
      emit preview_updated();
    };
  });
}

void PhotoTab::commit() {
  if (draft_requested_) preview(deltas_);  // the slider let go: the photo as it will be saved
  if (deltas_ == committed_) return;
  undo_->push(new EditCommand(tr("Happiness of face %1 to %2").arg(face_ + 1).arg(deltas_[face_], 0, 'f', 2), committed_,
                              deltas_, [this](const std::vector<double>& d) { apply(d); }));
}

void PhotoTab::set_delta(int face, double delta) {
  if (face < 0 || face >= int(deltas_.size())) return;
  select_face(face);
  deltas_[face] = std::clamp(delta, -kMaxDelta, kMaxDelta);
  preview(deltas_);
  commit();
}

void PhotoTab::apply(const std::vector<double>& deltas) {
  const bool changed = deltas != deltas_;
  deltas_ = committed_ = deltas;
  sync_controls();
  if (changed) preview(deltas_);
}

void PhotoTab::reset() {
  if (!document_) return;
  const std::vector<double> zero(deltas_.size(), 0.0);
  if (committed_ == zero && deltas_ == zero) return;
  undo_->push(new EditCommand(tr("Reset all faces"), committed_, zero, [this](const std::vector<double>& d) { apply(d); }));
}

void PhotoTab::reset_face() {
  if (!document_ || face_ >= int(deltas_.size())) return;
  std::vector<double> reset = committed_;
  reset[size_t(face_)] = 0.0;
  if (committed_ == reset && deltas_ == reset) return;
  undo_->push(new EditCommand(tr("Reset face %1").arg(face_ + 1), committed_, reset, [this](const std::vector<double>& d) { apply(d); }));
}

bool PhotoTab::has_unsaved_edit() const {
  return document_ && !undo_->isClean() && std::any_of(deltas_.begin(), deltas_.end(), [](double d) { return d != 0; });
}

bool PhotoTab::save() {
  if (save_target_.isEmpty()) return save_as();
  return save_to(save_target_);
}

QString PhotoTab::suggested_save_path() const {
  if (!document_) return {};
  // The folder last saved to, else the user's pictures folder (not the folder of the
  // photo: that may be the application's own samples).
  QString folder = QSettings().value("photo/save_folder").toString();
  if (folder.isEmpty() || !QFileInfo(folder).isDir()) {
    folder = QStandardPaths::writableLocation(QStandardPaths::PicturesLocation);
    if (folder.isEmpty() || !QFileInfo(folder).isDir()) folder = QDir::homePath();
  }
  const QFileInfo input(document_->file());
  return QDir(folder).filePath(input.completeBaseName() + "_edited." + input.suffix());
}

bool PhotoTab::save_as() {
  if (!document_) return false;
  QSettings settings;
  const QString chosen = QFileDialog::getSaveFileName(this, tr("Save edited photo"), suggested_save_path(),
                                                      tr("Photos (*.jpg *.jpeg *.png *.tif *.tiff *.webp)"));
  if (chosen.isEmpty()) return false;
  settings.setValue("photo/save_folder", QFileInfo(chosen).absolutePath());
  return save_to(chosen);
}

bool PhotoTab::save_to(const QString& file) {
  if (!document_) return false;
  if (QFileInfo(file).absoluteFilePath() == QFileInfo(document_->file()).absoluteFilePath()) {
    message_->show_error(tr("Save under a new name: Emotune never overwrites the photo it edits (%1).").arg(file));
    return false;
  }
  QApplication::setOverrideCursor(Qt::WaitCursor);
  QString error;
  try {
    document_->save(file, deltas_);
  } catch (const std::exception& e) {
    error = QString::fromLocal8Bit(e.what());
  }
  QApplication::restoreOverrideCursor();
  if (!error.isEmpty()) {
    message_->show_error(tr("Not saved: %1").arg(error));
    return false;
  }
  save_target_ = file;
  undo_->setClean();
  message_->show_info(QString());
  emit status_message(tr("Saved %1").arg(file));
  emit photo_changed();
  return true;
}

bool PhotoTab::confirm_discard() {
  if (!has_unsaved_edit()) return true;
  const auto answer = QMessageBox::question(this, tr("Unsaved edit"),
                                            tr("Save the edit of %1 first?").arg(QFileInfo(document_->file()).fileName()),
                                            QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel);
  if (answer == QMessageBox::Save) return save();
  return answer == QMessageBox::Discard;
}

bool PhotoTab::eventFilter(QObject* watched, QEvent* event) {
  // On the face list Up and Down choose a face; the slider's other keys (Home, End, Page
  // Up/Down, Left, Right) edit the face chosen, as they would on the slider.
  if (watched == face_picker_ && event->type() == QEvent::KeyPress) {
    static const int kSliderKeys[] = {Qt::Key_Home, Qt::Key_End, Qt::Key_PageUp, Qt::Key_PageDown, Qt::Key_Left, Qt::Key_Right};
    const int key = static_cast<QKeyEvent*>(event)->key();
    if (std::find(std::begin(kSliderKeys), std::end(kSliderKeys), key) != std::end(kSliderKeys)) {
      QApplication::sendEvent(strength_->slider(), event);
      return true;
    }
  }
  // Hold Space anywhere in the tab (but in a text field or on a button) to see the original.
  if ((event->type() == QEvent::KeyPress || event->type() == QEvent::KeyRelease) && isVisible()) {
    auto* key = static_cast<QKeyEvent*>(event);
    QWidget* focus = QApplication::focusWidget();
    const bool typing = qobject_cast<QLineEdit*>(focus) || qobject_cast<QAbstractSpinBox*>(focus) ||
                        qobject_cast<QAbstractButton*>(focus);
    if (key->key() == Qt::Key_Space && !typing && focus && isAncestorOf(focus) && document_) {
      if (!key->isAutoRepeat()) view_->set_showing_original(event->type() == QEvent::KeyPress);
      return true;
    }
  }
  return QWidget::eventFilter(watched, event);
}

}  // namespace emotune::studio
