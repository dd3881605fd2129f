emotune_add_test(emotune_core_tests
  SOURCES
    test_pairs.cpp
    test_rank_svm.cpp
    test_pca.cpp
    test_strength_regressor.cpp
    test_metrics.cpp
    test_model_io.cpp
    test_parallel.cpp
    test_safe_file.cpp
    test_resources.cpp
  LIBS emotune_core)

# Cross-check against dlib.
emotune_add_test(emotune_core_dlib_tests
  SOURCES test_rank_svm_dlib.cpp
  LIBS emotune_core dlib::dlib)
