# emotune_motion: BVH/PTD I/O, skeleton, normalization, keyframes, features, MotionModel,
# synthesis, export. Needs no imaging library.
add_library(emotune_motion
)
target_include_directories(emotune_motion PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(emotune_motion PUBLIC emotune_core)
emotune_target_warnings(emotune_motion)
