// Lets a test program run on its own (build/bin/nadir_apps_tests, a debugger), not only from
// ctest. CTest gives every test NADIR_BIN (the built `nadir`) and NADIR_SOURCE_DIR (the source
// tree) in its environment (tests/CMakeLists.txt); a program started by hand gets the same values,
// compiled in, unless its environment already names them (the install test and the sanitizer
// scripts point NADIR_BIN at another executable, and that choice wins). Linked into every test
// program; set during static initialisation, before main and before any test reads them.
#include <cstdlib>

namespace {

const bool kEnvironmentDefaults = [] {
  ::setenv("NADIR_BIN", NADIR_DEFAULT_BIN, /*overwrite=*/0);
  ::setenv("NADIR_SOURCE_DIR", NADIR_DEFAULT_SOURCE_DIR, /*overwrite=*/0);
  return true;
}();

}  // namespace
