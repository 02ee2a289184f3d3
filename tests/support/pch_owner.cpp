// The owner of the tests' precompiled header (tests/CMakeLists.txt): it has nothing of its own.
