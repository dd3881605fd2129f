#include "model_store.h"

#include <QtConcurrent>
#include <future>


namespace emotune::studio {

struct ModelStore::Loaded {
  std::shared_ptr<const LandmarkDetector> detector;
  std::shared_ptr<const FaceModel> face_model;
  QString face_error, face_model_path;
};

ModelStore::ModelStore(QObject* parent) : QObject(parent) {
  connect(&watcher_, &QFutureWatcher<std::shared_ptr<Loaded>>::finished, this, [this] {
    const std::shared_ptr<Loaded> result = watcher_.result();
    detector_ = result->detector;
    face_model_ = result->face_model;
    face_error_ = result->face_error;
    face_model_path_ = result->face_model_path;
    loaded_ = true;
    emit loaded();
  });
}

ModelStore::~ModelStore() { watcher_.waitForFinished(); }

void ModelStore::start_loading() {
  watcher_.setFuture(QtConcurrent::run([] {
    auto result = std::make_shared<Loaded>();
    const std::string path = default_face_model_path();
    result->face_model_path = QString::fromStdString(path);
    // The face model is read on another core while the landmark models load.
    std::future<std::shared_ptr<const FaceModel>> face_model;
    if (!path.empty())
      face_model = std::async(std::launch::async, [path] { return std::make_shared<const FaceModel>(load_face_model(path)); });
    try {
      result->detector = std::make_shared<const LandmarkDetector>();
      if (path.empty())
        result->face_error = QObject::tr("no face model found (resources/face/happiness.yml, or $EMOTUNE_FACE_MODEL)");
      else
        result->face_model = face_model.get();
    } catch (const std::exception& e) {
      result->face_error = QString::fromStdString(e.what());
    }
    return result;
  }));
}

}  // namespace emotune::studio
