# Tests for gui: see tests/CMakeLists.txt emotune_add_test().
