// The translation unit that builds the test units' precompiled headers (tests/CMakeLists.txt).
