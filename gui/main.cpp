// emotune-studio: the Qt front end. Usage: emotune-studio [photo] [--tab photo|batch|motion]
#include <QApplication>
#include <QCommandLineParser>
#include <QElapsedTimer>
#include <QFileInfo>
#include <QIcon>
#include <QTabWidget>
#include <cstdio>

#include "emotune/core/process_memory.h"
#include "main_window.h"
#include "photo_tab.h"

int main(int argc, char** argv) {
  QElapsedTimer since_main;
  since_main.start();
  emotune::reuse_freed_memory();
  QApplication app(argc, argv);
  QApplication::setOrganizationName("Emotune");
  QApplication::setApplicationName("Emotune Studio");
  QApplication::setApplicationVersion(EMOTUNE_VERSION);
  QApplication::setDesktopFileName("emotune-studio");
  QApplication::setWindowIcon(QIcon(":/icons/emotune-studio.png"));

  QCommandLineParser parser;
  parser.setApplicationDescription(
      "Edit how happy a face looks in a photo, edit folders of photos, and synthesize body motions at "
      "a chosen emotion strength.");
  parser.addHelpOption();
  parser.addVersionOption();
  parser.addPositionalArgument("photo", "Photo to open (default: the bundled sample photo).", "[photo]");
  QCommandLineOption tab("tab", "Tab to show first: photo, batch or motion.", "name");
  parser.addOption(tab);
  QCommandLineOption exit_when_ready(
      "exit-when-ready",
      "Print the milliseconds from start to the photo shown ready to edit, then quit (exit code 1 if it "
      "cannot be edited): a start-up benchmark.");
  parser.addOption(exit_when_ready);
  parser.process(app);

  const QStringList args = parser.positionalArguments();
  if (args.size() > 1) parser.showHelp(2);
  emotune::studio::MainWindow window(args.isEmpty() ? QString() : args.first());
  if (parser.isSet(tab)) {
    const int index = QStringList{"photo", "batch", "motion"}.indexOf(parser.value(tab).toLower());
    if (index < 0) {
      fprintf(stderr, "emotune-studio: --tab must be photo, batch or motion, not '%s'\n", qPrintable(parser.value(tab)));
      return 2;
    }
    window.tabs()->setCurrentIndex(index);
  }
  if (parser.isSet(exit_when_ready)) {
    emotune::studio::PhotoTab* photo = window.photo_tab();
    QObject::connect(photo, &emotune::studio::PhotoTab::ready_to_edit, &app, [&](const QString& file) {
      std::printf("emotune-studio: %s ready after %lld ms\n", qPrintable(QFileInfo(file).fileName()),
                  static_cast<long long>(since_main.elapsed()));
      std::fflush(stdout);
      QApplication::exit(0);
    });
    // Opened but not editable, or not opened at all: not ready, and never will be.
    const auto not_ready = [photo] {
      std::fprintf(stderr, "emotune-studio: the photo cannot be edited: %s\n", qPrintable(photo->message()));
      QApplication::exit(1);
    };
    QObject::connect(photo, &emotune::studio::PhotoTab::photo_opened, &app, [photo, not_ready] {
      if (!photo->can_edit()) not_ready();
    });
    QObject::connect(photo, &emotune::studio::PhotoTab::photo_changed, &app, [photo, not_ready] {
      if (!photo->has_photo()) not_ready();
    });
  }
  window.show();
  return app.exec();
}
