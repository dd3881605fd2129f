// emotune-studio: the Qt front end. Usage: emotune-studio [photo] [--tab photo|batch|motion]
#include <QApplication>
#include <QCommandLineParser>
#include <QIcon>
#include <QTabWidget>

#include "main_window.h"

int main(int argc, char** argv) {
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
  window.show();
  return app.exec();
}
