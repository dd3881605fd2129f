#pragma once
// Where Emotune Studio finds what it ships: models, the sample photo.
#include <QString>

namespace emotune::studio {

// The resources folder: $EMOTUNE_RESOURCES if set, else <exe>/../../resources (build
// tree: build/gui/emotune-studio), else <exe>/../share/emotune (installed), else the
// source tree's resources (a build directory elsewhere). Empty if none of them exists.
// Needs a QCoreApplication.
QString resources_dir();

// resources_dir() + "/" + relative, or empty when there is no resources folder.
QString resource_path(const QString& relative);

}  // namespace emotune::studio
