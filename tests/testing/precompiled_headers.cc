// The translation unit that compiles tests/testing/precompiled_headers.h for every test target.
