#include "main_window.h"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QDialog>
#include <QDialogButtonBox>
#include <QHeaderView>
#include <QTableWidget>
#include <QVBoxLayout>
#include <functional>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QScreen>
#include <QSettings>
#include <QStatusBar>
#include <QTabWidget>
#include <QUndoStack>

#include "batch_tab.h"
#include "image_view.h"
#include "model_store.h"
#include "motion_tab.h"
#include "photo_tab.h"
#include "resource_locator.h"

namespace emotune::studio {

namespace {
constexpr int kMaxRecent = 10;
const char* kRecentKey = "photo/recent";
const char* kPhotoFilter =
    QT_TRANSLATE_NOOP("MainWindow", "Photos (*.jpg *.jpeg *.png *.tif *.tiff *.webp);;All files (*)");
}  // namespace

MainWindow::MainWindow(const QString& photo, QWidget* parent) : QMainWindow(parent) {
  setWindowTitle(tr("Emotune Studio"));
  setAcceptDrops(true);
  models_ = new ModelStore(this);
  tabs_ = new QTabWidget(this);
  photo_tab_ = new PhotoTab(models_, this);
  batch_tab_ = new BatchTab(models_, this);
  motion_tab_ = new MotionTab(this);
  tabs_->addTab(photo_tab_, tr("&Photo"));
  tabs_->addTab(batch_tab_, tr("&Batch"));
  tabs_->addTab(motion_tab_, tr("&Motion"));
  tabs_->setDocumentMode(true);
  setCentralWidget(tabs_);

  status_ = new QLabel(tr("Loading models…"), this);
  statusBar()->addWidget(status_, 1);
  build_menus();

  QSettings settings;
  if (!restoreGeometry(settings.value("window/geometry").toByteArray())) {
    // 1280 x 860, or less on a smaller screen (an 800 x 600 one included, with room for
    // the window's frame): the layouts fit 607 x 421.
    const QSize room = screen()->availableGeometry().size() * 0.95;
    resize(std::min(1280, room.width()), std::min(860, room.height()));
  }
  restoreState(settings.value("window/state").toByteArray());
  tabs_->setCurrentIndex(settings.value("window/tab", 0).toInt());

  connect(photo_tab_, &PhotoTab::status_message, this, [this](const QString& text) { statusBar()->showMessage(text, 6000); });
  connect(photo_tab_, &PhotoTab::photo_opened, this, [this](const QString& file) {
    if (QFileInfo(file) != QFileInfo(resource_path("samples/astronaut.png"))) add_recent(file);
    setWindowFilePath(file);
    // [*]: Qt shows "*" there while the edit is unsaved (setWindowModified).
    setWindowTitle(tr("%1[*] — Emotune Studio").arg(QFileInfo(file).fileName()));
    update_actions();
  });
  connect(photo_tab_, &PhotoTab::photo_changed, this, &MainWindow::update_actions);
  connect(tabs_, &QTabWidget::currentChanged, this, &MainWindow::update_actions);

  // Models load off the UI thread; the first photo opens once they are there.
  connect(models_, &ModelStore::loaded, this, &MainWindow::update_status);
  connect(motion_tab_, &MotionTab::library_loaded, this, &MainWindow::update_status);
  const QString first = photo.isEmpty() ? resource_path("samples/astronaut.png") : photo;
  if (!first.isEmpty()) photo_tab_->open(first);
  models_->start_loading();
  motion_tab_->start_loading();
  update_actions();
}

MainWindow::~MainWindow() = default;

void MainWindow::update_status() {
  if (!models_->is_loaded() || !motion_tab_->loading_finished()) {
    status_->setText(tr("Loading models…"));
    return;
  }
  QStringList missing;
  if (!models_->face_model()) missing << tr("photo editing unavailable: %1").arg(models_->face_error());
  if (!motion_tab_->is_loaded()) missing << tr("no motion models");
  status_->setText(missing.isEmpty() ? tr("Ready") : tr("Ready — %1").arg(missing.join("; ")));
}

void MainWindow::build_menus() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  QAction* open = file->addAction(QIcon::fromTheme("document-open"), tr("&Open…"), this, [this] {
    QSettings settings;
    const QString start = settings.value("photo/open_folder").toString();
    const QString chosen = QFileDialog::getOpenFileName(this, tr("Open photo"), start, tr(kPhotoFilter));
    if (chosen.isEmpty()) return;
    settings.setValue("photo/open_folder", QFileInfo(chosen).absolutePath());
    open_photo(chosen);
  });
  open->setShortcut(QKeySequence::Open);
  recent_menu_ = file->addMenu(tr("Open &Recent"));
  update_recent_menu();
  file->addSeparator();
  save_ = file->addAction(QIcon::fromTheme("document-save"), tr("&Save"), photo_tab_, [this] { photo_tab_->save(); });
  save_->setShortcut(QKeySequence::Save);
  save_as_ = file->addAction(tr("Save &As…"), photo_tab_, [this] { photo_tab_->save_as(); });
  save_as_->setShortcut(QKeySequence::SaveAs);
  file->addSeparator();
  QAction* quit = file->addAction(tr("&Quit"), this, &QWidget::close);
  quit->setShortcut(QKeySequence::Quit);

  QMenu* edit = menuBar()->addMenu(tr("&Edit"));
  QAction* undo = photo_tab_->undo_stack()->createUndoAction(this, tr("&Undo"));
  undo->setShortcut(QKeySequence::Undo);
  QAction* redo = photo_tab_->undo_stack()->createRedoAction(this, tr("&Redo"));
  redo->setShortcuts({QKeySequence::Redo, QKeySequence(Qt::CTRL | Qt::Key_Y)});
  edit->addAction(undo);
  edit->addAction(redo);
  edit->addSeparator();
  reset_face_ = edit->addAction(tr("&Reset Face"), photo_tab_, [this] { photo_tab_->reset_face(); });
  reset_face_->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_R));
  reset_ = edit->addAction(tr("Reset &All Faces"), photo_tab_, [this] { photo_tab_->reset(); });
  reset_->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_R));

  QMenu* view = menuBar()->addMenu(tr("&View"));
  QAction* zoom_in = view->addAction(tr("Zoom &In"), photo_tab_, [this] { photo_tab_->view()->zoom_in(); });
  zoom_in->setShortcuts({QKeySequence::ZoomIn, QKeySequence(Qt::CTRL | Qt::Key_Equal)});
  QAction* zoom_out = view->addAction(tr("Zoom &Out"), photo_tab_, [this] { photo_tab_->view()->zoom_out(); });
  zoom_out->setShortcut(QKeySequence::ZoomOut);
  QAction* fit = view->addAction(tr("&Fit to Window"), photo_tab_, [this] { photo_tab_->view()->zoom_fit(); });
  fit->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_0));
  QAction* face = view->addAction(tr("Zoom to &Face"), photo_tab_, [this] { photo_tab_->zoom_to_face(); });
  face->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_9));
  view->addSeparator();
  QAction* split = view->addAction(tr("&Before/After Split"));
  split->setCheckable(true);
  split->setShortcut(QKeySequence(Qt::Key_B));
  split->setToolTip(tr("Original left of the divider, edit right; drag the divider. Hold Space to see the whole original."));
  connect(split, &QAction::toggled, photo_tab_, [this](bool on) { photo_tab_->view()->set_split(on); });
  QAction* overlay = view->addAction(tr("&Landmarks and Face Boxes"));
  overlay->setCheckable(true);
  overlay->setShortcut(QKeySequence(Qt::Key_L));
  connect(overlay, &QAction::toggled, photo_tab_, [this](bool on) { photo_tab_->view()->set_overlay_visible(on); });
  view_actions_ = {zoom_in, zoom_out, fit, face, split, overlay};
  view->addSeparator();
  const QStringList names = {tr("&Photo"), tr("&Batch"), tr("&Motion")};
  for (int i = 0; i < names.size(); ++i) {
    QAction* go = view->addAction(tr("%1 Tab").arg(names[i]), this, [this, i] { tabs_->setCurrentIndex(i); });
    go->setShortcut(QKeySequence(Qt::ALT | Qt::Key(Qt::Key_1 + i)));
  }

  QMenu* help = menuBar()->addMenu(tr("&Help"));
  help->addAction(tr("&Keyboard Shortcuts"), this, &MainWindow::show_shortcuts)->setShortcut(QKeySequence::HelpContents);
  help->addAction(tr("&About Emotune Studio"), this, &MainWindow::show_about);
  help->addAction(tr("About &Qt"), qApp, &QApplication::aboutQt);
}

void MainWindow::update_actions() {
  const bool photo = tabs_->currentWidget() == photo_tab_;
  const bool has = photo_tab_->has_photo();
  save_->setEnabled(has && photo_tab_->has_faces());
  save_as_->setEnabled(has && photo_tab_->has_faces());
  reset_->setEnabled(photo && has);
  reset_face_->setEnabled(photo && has);
  for (QAction* a : view_actions_) a->setEnabled(photo);
  setWindowModified(photo_tab_->has_unsaved_edit());
}

QList<QPair<QString, QString>> MainWindow::shortcuts() const {
  QList<QPair<QString, QString>> list;
  auto name = [](const QAction* a) { return a->text().remove('&').remove(QStringLiteral("…")); };
  // Every menu command with a key, read from the menus so the list cannot drift from them.
  std::function<void(const QMenu*, const QString&)> add_menu = [&](const QMenu* menu, const QString& path) {
    for (const QAction* a : menu->actions()) {
      if (a->menu()) {
        add_menu(a->menu(), path + " › " + name(a));
        continue;
      }
      if (a->isSeparator() || a->shortcuts().isEmpty()) continue;
      QStringList keys;
      for (const QKeySequence& k : a->shortcuts()) keys << k.toString(QKeySequence::NativeText);
      list.append({keys.join(tr(" or ")), path + " › " + name(a)});
    }
  };
  for (const QAction* a : menuBar()->actions())
    if (a->menu()) add_menu(a->menu(), name(a));
  // Keys that are not menu commands.
  list.append({tr("Space (hold)"), tr("Photo: show the original while held")});
  list.append({tr("Left / Right, Down / Up"), tr("Photo and Batch sliders: a step of 0.1 (Motion: 0.05)")});
  list.append({tr("Page Down / Page Up"), tr("Sliders: a step of 0.5")});
  list.append({tr("Home / End"), tr("Sliders: the lowest / highest value")});
  list.append({motion_tab_->play_action()->shortcut().toString(QKeySequence::NativeText), tr("Motion: play / pause")});
  list.append({tr("Left / Right"), tr("Motion, when no slider has the focus: previous / next frame")});
  list.append({tr("Drag; Shift+drag or right-drag; wheel"), tr("Motion view: orbit; pan; zoom about the pointer")});
  list.append({tr("Double-click"), tr("Motion view: reset the view")});
  list.append({tr("Wheel; drag"), tr("Photo: zoom; pan")});
  return list;
}

void MainWindow::show_shortcuts() {
  QDialog dialog(this);
  dialog.setWindowTitle(tr("Keyboard Shortcuts"));
  auto* table = new QTableWidget(0, 2, &dialog);
  table->setHorizontalHeaderLabels({tr("Keys"), tr("What they do")});
  table->verticalHeader()->hide();
  table->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table->horizontalHeader()->setStretchLastSection(true);
  for (const auto& [keys, what] : shortcuts()) {
    const int row = table->rowCount();
    table->insertRow(row);
    table->setItem(row, 0, new QTableWidgetItem(keys));
    table->setItem(row, 1, new QTableWidgetItem(what));
  }
  table->resizeColumnToContents(0);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Close, &dialog);
  connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
  auto* layout = new QVBoxLayout(&dialog);
  layout->addWidget(table);
  layout->addWidget(buttons);
  dialog.resize(620, 520);
  shortcuts_dialog_ = &dialog;
  dialog.exec();
  shortcuts_dialog_ = nullptr;
}

QStringList MainWindow::recent_files() const { return QSettings().value(kRecentKey).toStringList(); }

void MainWindow::add_recent(const QString& file) {
  const QString path = QFileInfo(file).absoluteFilePath();
  QStringList recent = recent_files();
  recent.removeAll(path);
  recent.prepend(path);
  while (recent.size() > kMaxRecent) recent.removeLast();
  QSettings().setValue(kRecentKey, recent);
  update_recent_menu();
}

void MainWindow::update_recent_menu() {
  recent_menu_->clear();
  const QStringList recent = recent_files();
  for (int i = 0; i < recent.size(); ++i) {
    const QString file = recent[i];
    QAction* a = recent_menu_->addAction(tr("&%1 %2").arg(i + 1 < 10 ? QString::number(i + 1) : QString("0"), QFileInfo(file).fileName()),
                                         this, [this, file] { open_photo(file); });
    a->setToolTip(file);
    a->setStatusTip(file);
  }
  if (recent.isEmpty()) recent_menu_->addAction(tr("No recent photos"))->setEnabled(false);
  recent_menu_->addSeparator();
  recent_menu_->addAction(tr("&Clear List"), this, [this] {
    QSettings().remove(kRecentKey);
    update_recent_menu();
  })->setEnabled(!recent.isEmpty());
}

void MainWindow::open_photo(const QString& file) {
  tabs_->setCurrentWidget(photo_tab_);
  photo_tab_->open(file);
}

void MainWindow::show_about() {
  QMessageBox box(this);
  box.setWindowTitle(tr("About Emotune Studio"));
  box.setIconPixmap(windowIcon().pixmap(96, 96));
  box.setTextFormat(Qt::RichText);
  box.setText(tr("<h3>Emotune Studio %1</h3>"
                 "<p>Edit how happy a face looks, and synthesize body motions at a chosen emotion strength.</p>")
                  .arg(QApplication::applicationVersion()));
  box.setInformativeText(tr(
      "<p>Implements and extends: Chan, J. C. P., Shum, H. P. H., Wang, H., Yi, L., Wei, W. &amp; Ho, E. S. L., "
      "<i>A generic framework for editing and synthesizing multimodal data with relative emotion strength</i>, "
      "Computer Animation and Virtual Worlds 30(6), 2019.</p>"
      "<p><b>Data and models</b></p><ul>"
      "<li>Face model trained on Labeled Faces in the Wild (a research data set without an explicit licence; "
      "Huang, Ramesh, Berg &amp; Learned-Miller, 2007).</li>"
      "<li>dlib 68-point landmark model, trained on iBUG 300-W: not for commercial use.</li>"
      "<li>Motion models trained on the Bandai-Namco Research Motion datasets 1 and 2: CC BY-NC 4.0.</li>"
      "<li>Sample photo: astronaut Eileen Collins, NASA, public domain.</li></ul>"));
  box.exec();
}

void MainWindow::closeEvent(QCloseEvent* event) {
  if (!photo_tab_->confirm_discard()) {
    event->ignore();
    return;
  }
  batch_tab_->cancel_and_wait();
  QSettings settings;
  settings.setValue("window/geometry", saveGeometry());
  settings.setValue("window/state", saveState());
  settings.setValue("window/tab", tabs_->currentIndex());
  event->accept();
}

void MainWindow::dragEnterEvent(QDragEnterEvent* event) {
  if (event->mimeData()->hasUrls() && event->mimeData()->urls().first().isLocalFile()) event->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* event) {
  const QList<QUrl> urls = event->mimeData()->urls();
  if (urls.isEmpty() || !urls.first().isLocalFile()) return;
  const QString path = urls.first().toLocalFile();
  if (QFileInfo(path).isDir()) {
    tabs_->setCurrentWidget(batch_tab_);
    batch_tab_->set_input_folder(path);
  } else {
    open_photo(path);
  }
  event->acceptProposedAction();
}

}  // namespace emotune::studio
