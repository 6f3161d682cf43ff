// Force-included into the fuzz build (which compiles toml++ header-only): toml++'s internal
// assertions are compiled out, as in the Debian library that the real build links. toml++ 3.3.0
// asserts a precondition of its key parser on headers such as "[&" or "[[[1]]]" (upstream issue
// marzer/tomlplusplus#294); with the assertion compiled out under GCC it reports a syntax error,
// which tests/unit/test_case_reader.cpp checks. Defining TOML_ASSERT (rather than NDEBUG) also
// keeps clang from turning the precondition into __builtin_assume.
#pragma once
#define TOML_ASSERT(expr) static_assert(true)
