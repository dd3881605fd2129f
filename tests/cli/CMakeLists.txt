# Tests for cli: see tests/CMakeLists.txt emotune_add_test().
