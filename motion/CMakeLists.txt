# emotune_motion: BVH/PTD I/O, skeleton, normalization, keyframes, features, MotionModel,
# synthesis, export. Needs no imaging library.
add_library(emotune_motion
  src/motion_error.cpp
  src/text_numbers.cpp
  src/skeleton.cpp
  src/skeleton_units.cpp
  src/reference_pose.cpp
  src/take_labels.cpp
  src/bvh.cpp
  src/kinematics.cpp
  src/motion.cpp
  src/ptd.cpp
  src/motion_csv.cpp
  src/normalization.cpp
  src/cubic_spline.cpp
  src/monotone_spline.cpp
  src/keyframes.cpp
  src/keyframe_registration.cpp
  src/floor_contact.cpp
  src/foot_plants.cpp
  src/motion_detail.cpp
  src/motion_exemplars.cpp
  src/motion_features.cpp
  src/motion_metrics.cpp
  src/emotion_scale.cpp
  src/motion_dataset.cpp
  src/action_scales.cpp
  src/motion_model.cpp
  src/motion_decoder.cpp
  src/motion_response.cpp
  src/motion_model_trainer.cpp
  src/motion_model_selection.cpp
  src/ranker_trials.cpp
  src/motion_model_io.cpp
  src/motion_library.cpp
  src/dynamic_time_warping.cpp
  src/motion_evaluation.cpp
  src/motion_training.cpp
)
target_include_directories(emotune_motion PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(emotune_motion PUBLIC emotune_core)
emotune_target_warnings(emotune_motion)
