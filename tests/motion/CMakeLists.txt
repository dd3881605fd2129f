# Tests for motion: see tests/CMakeLists.txt emotune_add_test().
