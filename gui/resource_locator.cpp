#include "resource_locator.h"

#include <QCoreApplication>
#include <QDir>
#include <QFileInfo>

namespace emotune::studio {

QString resources_dir() {
  const QString env = qEnvironmentVariable("EMOTUNE_RESOURCES");
  if (!env.isEmpty() && QFileInfo(env).isDir()) return QDir(env).absolutePath();
  const QDir exe(QCoreApplication::applicationDirPath());
  for (const QString& candidate : {QStringLiteral("../../resources"), QStringLiteral("../share/emotune")}) {
    const QString path = exe.absoluteFilePath(candidate);
    if (QFileInfo(path).isDir()) return QDir(path).canonicalPath();
  }
  if (QFileInfo(EMOTUNE_SOURCE_RESOURCES).isDir()) return QStringLiteral(EMOTUNE_SOURCE_RESOURCES);
  return {};
}

QString resource_path(const QString& relative) {
  const QString dir = resources_dir();
  return dir.isEmpty() ? QString() : dir + QLatin1Char('/') + relative;
}

}  // namespace emotune::studio
