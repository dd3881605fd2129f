# Tests for face: see tests/CMakeLists.txt emotune_add_test().
