# Tests: tests/<folder>/test_*.cpp -> nadir_<folder>_tests (label `unit`),
#        tests/<folder>/slow_*.cpp -> nadir_<folder>_slow  (label `slow`).
include(GoogleTest)
set(NADIR_TEST_ENV "NADIR_BIN=$<TARGET_FILE:nadir>;NADIR_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
# The same two values compiled into every test program, for one run by hand (tests/test_env.cpp);
# on that file only, so that the other test files' flags, and their compiler-cache entries, stay.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/test_env.cpp PROPERTIES COMPILE_DEFINITIONS
                            "NADIR_DEFAULT_BIN=\"$<TARGET_FILE:nadir>\";NADIR_DEFAULT_SOURCE_DIR=\"${CMAKE_SOURCE_DIR}\"")
# Unity builds (NADIR_UNITY_BUILD, top-level CMakeLists.txt) batch each test program's files; these
# define file-local helpers or constants under a name another file of the same program also uses
# (kSignals, kDt, kEps, error_of, expect_input_error, message_of, ...), so each is compiled on
# its own.
set_source_files_properties(
  stl/test_monitor.cpp stl/test_parser.cpp stl/test_presets.cpp
  sim/test_cvode_cases.cpp sim/test_exp_euler.cpp sim/test_model.cpp sim/test_nominal_frequency.cpp
  sim/test_output_file.cpp sim/test_profile_file.cpp sim/test_psse.cpp sim/test_psse_dyr.cpp
  sim/test_scenarios.cpp sim/test_scenarios_io.cpp
  engine/test_bisect_shard.cpp
  apps/test_golden.cpp apps/test_reliability_cli.cpp
  PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
foreach(folder core stl sim engine plot report apps)
  foreach(kind unit slow)
    if(kind STREQUAL "unit")
      file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/test_*.cpp)
      set(_name nadir_${folder}_tests)
    else()
      file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/slow_*.cpp)
      set(_name nadir_${folder}_slow)
    endif()
    if(_srcs)
      add_executable(${_name} ${_srcs} ${CMAKE_CURRENT_SOURCE_DIR}/test_env.cpp)
      target_include_directories(${_name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
      # Test data shipped in the repository (tests/test_data.hpp).
      target_compile_definitions(${_name} PRIVATE NADIR_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
      target_link_libraries(${_name} PRIVATE nadir::report nadir::engine nadir::sim nadir::stl nadir::plot nadir::core GTest::gtest_main
                            nlohmann_json::nlohmann_json TBB::tbb)
      if(NADIR_SANITIZE MATCHES "address")
        # The ASan+UBSan build instruments the product (the libraries and `nadir`), not the test
        # files: they are linked with the sanitizer runtimes and drive instrumented code, and
        # leaving them plain saves ~40 % of the build that CI's 30 minutes must hold
        # (docs/reliability.md).
        target_compile_options(${_name} PRIVATE -fno-sanitize=all)
      endif()
      # The test files only drive the product (the libraries and `nadir`, built with the build
      # type's optimisation): at -O1 they compile ~25 % faster than at -O3 (37 → 28 s for
      # test_model.cpp), which CI's 30 minutes need, and their own arithmetic is IEEE either way
      # (-ffp-contract=off, no fast-math). At -O1 GCC 12 reports its own avx512fintrin.h
      # (`__Y` used uninitialized, the _mm512_undefined idiom, through Eigen's AVX-512 packets), the
      # false positive the sanitizer builds silence too (top-level CMakeLists.txt).
      target_compile_options(${_name} PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O1 -Wno-uninitialized>)
      if(NADIR_SANITIZE)
        # tests/alloc_counter.hpp leaves operator new to the sanitizer runtime.
        target_compile_definitions(${_name} PRIVATE NADIR_SANITIZER_BUILD=1)
      endif()
      if(folder STREQUAL "apps")
        add_dependencies(${_name} nadir)
      endif()
      gtest_discover_tests(${_name} PROPERTIES LABELS ${kind} ENVIRONMENT "${NADIR_TEST_ENV}"
                           DISCOVERY_TIMEOUT 60)
      # CMake 3.25's gtest_discover_tests splits a list-valued PROPERTIES entry, so only the first
      # variable above survives; set the whole ENVIRONMENT from a ctest-time include instead.
      file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/${_name}_env.cmake CONTENT
           "if(${_name}_TESTS)\n  set_tests_properties(\${${_name}_TESTS} PROPERTIES ENVIRONMENT [==[${NADIR_TEST_ENV}]==])\nendif()\n")
      set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/${_name}_env.cmake)
    endif()
  endforeach()
endforeach()

# ThreadSanitizer build only: the thread-safety tests in one small program (scripts/sanitize.sh,
# docs/reliability.md), so the TSan stage compiles three test files instead of every sim and
# engine test.
if(NADIR_SANITIZE MATCHES "thread")
  add_executable(nadir_tsan_tests ${CMAKE_CURRENT_SOURCE_DIR}/engine/test_edge_cases_concurrency.cpp
                 ${CMAKE_CURRENT_SOURCE_DIR}/sim/test_cvode.cpp ${CMAKE_CURRENT_SOURCE_DIR}/sim/test_scenarios.cpp
                 ${CMAKE_CURRENT_SOURCE_DIR}/test_env.cpp)
  # Its files come from two folders and were never checked for colliding file-local names.
  set_target_properties(nadir_tsan_tests PROPERTIES UNITY_BUILD OFF)
  target_include_directories(nadir_tsan_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
  target_compile_definitions(nadir_tsan_tests PRIVATE NADIR_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  # Only the libraries these files call (engine, sim, stl, core): report and plot would be
  # compiled under TSan for nothing (no function of theirs runs in these tests).
  target_link_libraries(nadir_tsan_tests PRIVATE nadir::engine nadir::sim nadir::stl nadir::core GTest::gtest_main
                        nlohmann_json::nlohmann_json TBB::tbb)
  gtest_discover_tests(nadir_tsan_tests PROPERTIES LABELS tsan DISCOVERY_TIMEOUT 60)
  file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/nadir_tsan_tests_env.cmake CONTENT
       "if(nadir_tsan_tests_TESTS)\n  set_tests_properties(\${nadir_tsan_tests_TESTS} PROPERTIES ENVIRONMENT [==[${NADIR_TEST_ENV}]==])\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/nadir_tsan_tests_env.cmake)
endif()

# The HTML study reports (`--report`, docs/report.md) in a real browser: Debian's headless chromium
# driven by tests/browser/report_pages.py (standard library only). Label `browser`, run by the
# whole-suite command (scripts/test.sh); it fails when chromium is missing (exit 77 = skipped only
# with NADIR_SKIP_BROWSER_TESTS=1). Pages and screenshots stay in build/tests/report-pages/.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME BrowserReports.PagesRenderMatchTheirJsonAndShowMarkupAsText
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/report_pages.py
                 ${CMAKE_CURRENT_BINARY_DIR}/report-pages)
set_tests_properties(BrowserReports.PagesRenderMatchTheirJsonAndShowMarkupAsText PROPERTIES
                     LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 900
                     ENVIRONMENT "NADIR_BIN=$<TARGET_FILE:nadir>;NADIR_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
