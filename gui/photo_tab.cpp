#include "photo_tab.h"

#include <QApplication>
#include <QComboBox>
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

  message_ = new MessageBar(this);

  face_picker_ = new QComboBox(this);
  face_picker_->setToolTip(tr("The face the slider edits (or click a face in the photo with the overlay on)"));
  face_picker_->setSizeAdjustPolicy(QComboBox::AdjustToContents);
  strength_ = new StrengthControl(-kMaxDelta, kMaxDelta, 0.01, 2, this);
  strength_->setToolTip(tr("Change of happiness, in standard deviations of the training faces' happiness"));
  strength_->spin_box()->setPrefix(QStringLiteral("Δ "));
  strength_label_ = new QLabel(this);
  reset_button_ = new QPushButton(tr("Reset"), this);
  reset_button_->setToolTip(tr("All faces back to the photo as taken (Ctrl+R)"));

  auto* controls = new QHBoxLayout;
  controls->addWidget(face_picker_);
  controls->addSpacing(8);
  controls->addWidget(new QLabel(tr("Sadder"), this));
  controls->addWidget(strength_, 1);
  controls->addWidget(new QLabel(tr("Happier"), this));
  controls->addSpacing(8);
  controls->addWidget(strength_label_);
  controls->addWidget(reset_button_);
  auto* layout = new QVBoxLayout(this);
  layout->addWidget(message_);
  layout->addWidget(view_, 1);
  layout->addLayout(controls);

  connect(strength_, &StrengthControl::changed, this, &PhotoTab::on_strength_changed);
  connect(strength_, &StrengthControl::committed, this, &PhotoTab::commit);
  connect(face_picker_, &QComboBox::currentIndexChanged, this, &PhotoTab::select_face);
  connect(view_, &ImageView::face_clicked, this, &PhotoTab::select_face);
  connect(reset_button_, &QPushButton::clicked, this, &PhotoTab::reset);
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
  opener_.waitForFinished();
}

bool PhotoTab::has_faces() const { return document_ && document_->face_count() > 0; }
QString PhotoTab::file() const { return document_ ? document_->file() : QString(); }
QString PhotoTab::message() const { return message_->shown_text(); }
bool PhotoTab::preview_busy() const { return renderer_->busy(); }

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
    for (int i = 0; i < document_->face_count(); ++i) face_picker_->addItem(tr("Face %1 of %2").arg(i + 1).arg(document_->face_count()));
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
  for (QWidget* w : std::initializer_list<QWidget*>{strength_, face_picker_, reset_button_}) w->setEnabled(editable);
  face_picker_->setVisible(document_ && document_->face_count() > 1);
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
  preview(deltas_);
}

void PhotoTab::show_strength() {
  const double detected = document_->strength(face_);
  strength_label_->setText(tr("happiness %1 → %2").arg(detected, 0, 'f', 2).arg(detected + deltas_[face_], 0, 'f', 2));
}

void PhotoTab::preview(const std::vector<double>& deltas) {
  if (!document_ || !document_->can_edit()) return;
  std::shared_ptr<const PhotoDocument> document = document_;
  renderer_->request([this, document, deltas]() -> std::function<void()> {
    QImage image = document->render(deltas);
    return [this, document, image = std::move(image)] {
      if (document != document_) return;  // a photo opened since
      // Shown even when newer requests are pending: it is closer than what is on screen.
      view_->set_edited(image, document->editable_region());
      emit preview_updated();
    };
  });
}

void PhotoTab::commit() {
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

bool PhotoTab::save() {
  if (save_target_.isEmpty()) return save_as();
  return save_to(save_target_);
}

bool PhotoTab::save_as() {
  if (!document_) return false;
  QSettings settings;
  const QFileInfo input(document_->file());
  const QString folder = settings.value("photo/save_folder", input.absolutePath()).toString();
  const QString suggestion = folder + "/" + input.completeBaseName() + "_edited." + input.suffix();
  const QString chosen = QFileDialog::getSaveFileName(this, tr("Save edited photo"), suggestion,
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
  if (!document_ || undo_->isClean() || std::all_of(deltas_.begin(), deltas_.end(), [](double d) { return d == 0; }))
    return true;
  const auto answer = QMessageBox::question(this, tr("Unsaved edit"),
                                            tr("Save the edit of %1 first?").arg(QFileInfo(document_->file()).fileName()),
                                            QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel);
  if (answer == QMessageBox::Save) return save();
  return answer == QMessageBox::Discard;
}

bool PhotoTab::eventFilter(QObject* watched, QEvent* event) {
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
