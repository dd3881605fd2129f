#pragma once
// The models Studio works with, loaded once off the UI thread at start-up.
#include <QFutureWatcher>
#include <QObject>
#include <QString>
#include <memory>
#include <optional>

#include "emotune/face/face_model.h"
#include "emotune/face/landmark_detector.h"

namespace emotune::studio {

class ModelStore : public QObject {
  Q_OBJECT
 public:
  explicit ModelStore(QObject* parent = nullptr);
  ~ModelStore() override;

  // Starts loading the landmark detector and the shipped face model on a worker thread;
  // loaded() follows on the UI thread. Call once.
  void start_loading();
  bool is_loaded() const { return loaded_; }

  // After loaded(): the models, or null with the reason in face_error(). The detector is
  // a prototype: copy it for each thread that detects (LandmarkDetector's contract).
  std::shared_ptr<const LandmarkDetector> landmark_detector() const { return detector_; }
  std::shared_ptr<const FaceModel> face_model() const { return face_model_; }
  QString face_error() const { return face_error_; }
  QString face_model_path() const { return face_model_path_; }

 signals:
  void loaded();

 private:
  struct Loaded;
  QFutureWatcher<std::shared_ptr<Loaded>> watcher_;
  bool loaded_ = false;
  std::shared_ptr<const LandmarkDetector> detector_;
  std::shared_ptr<const FaceModel> face_model_;
  QString face_error_, face_model_path_;
};

}  // namespace emotune::studio
