# Tests for motion: see tests/CMakeLists.txt emotune_add_test().
emotune_add_test(emotune_motion_tests
  SOURCES
    test_bvh.cpp
    test_real_format_bvh.cpp
    test_kinematics.cpp
    test_motion_io.cpp
    test_keyframes.cpp
    test_floor_contact.cpp
    test_foot_plants.cpp
    test_motion_detail.cpp
    test_motion_exemplars.cpp
    test_motion_metrics.cpp
    test_motion_model.cpp
    test_motion_full_data.cpp
    test_shipped_models.cpp
  LIBS emotune_motion)
