#include "resource_locator.h"

#include "emotune/core/resources.h"

namespace emotune::studio {

QString resource_path(const QString& relative) {
  return QString::fromStdString(shipped_resource(relative.toStdString(), nullptr).string());
}

}  // namespace emotune::studio
