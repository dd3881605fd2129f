#pragma once
// Studio's view of the one resource lookup (emotune/core/resources.h), in Qt strings.
#include <QString>

namespace emotune::studio {

// The shipped file `relative` (e.g. "samples/astronaut.png") in the resources folder, or
// empty when there is no such file.
QString resource_path(const QString& relative);

}  // namespace emotune::studio
