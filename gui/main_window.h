#pragma once
// Emotune Studio's main window: Photo, Batch and Motion tabs, menus, shortcuts, settings.
#include <QMainWindow>
#include <QStringList>

class QAction;
class QDialog;
class QMenu;
class QTabWidget;
class QLabel;

namespace emotune::studio {

class BatchTab;
class ModelStore;
class MotionTab;
class PhotoTab;

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  // Shows at once; models load in the background (status bar: "Loading models…", then
  // "Ready"). `photo`: opened when the models are ready (empty: the bundled sample).
  explicit MainWindow(const QString& photo = {}, QWidget* parent = nullptr);
  ~MainWindow() override;

  PhotoTab* photo_tab() const { return photo_tab_; }
  BatchTab* batch_tab() const { return batch_tab_; }
  MotionTab* motion_tab() const { return motion_tab_; }
  QTabWidget* tabs() const { return tabs_; }
  ModelStore* models() const { return models_; }
  QStringList recent_files() const;

  // Opens a photo in the Photo tab, switching to it; remembered in Open Recent.
  void open_photo(const QString& file);
  // What Help › Keyboard Shortcuts lists: (keys, what they do), the menus' commands
  // first, then the keys and mouse actions that are not menu commands.
  QList<QPair<QString, QString>> shortcuts() const;
  void show_shortcuts();  // modal
  QDialog* shortcuts_dialog() const { return shortcuts_dialog_; }  // while shown

 protected:
  void closeEvent(QCloseEvent* event) override;
  void dragEnterEvent(QDragEnterEvent* event) override;
  void dropEvent(QDropEvent* event) override;

 private:
  void build_menus();
  void update_recent_menu();
  void add_recent(const QString& file);
  void show_about();
  void update_actions();
  void update_status();

  ModelStore* models_;
  QTabWidget* tabs_;
  PhotoTab* photo_tab_;
  BatchTab* batch_tab_;
  MotionTab* motion_tab_;
  QLabel* status_;
  QMenu* recent_menu_ = nullptr;
  QAction *save_ = nullptr, *save_as_ = nullptr, *reset_ = nullptr, *reset_face_ = nullptr;
  QDialog* shortcuts_dialog_ = nullptr;
  QList<QAction*> view_actions_;
};

}  // namespace emotune::studio
