# The Python module `nadir` (docs/python.md): the package python/nadir/*.py over the compiled
# extension nadir._nadir (src/*.cpp, pybind11). Both land in ${CMAKE_BINARY_DIR}/python/nadir, so
# the build tree is importable with PYTHONPATH=build/python; `pip install .` (setup.py) builds
# the same target and puts the same files into the installed package.
file(GLOB NADIR_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no link-time optimisation or stripping, so the extension runs the libraries' code
# exactly as `nadir` does (the same objects); visibility is set below instead.
pybind11_add_module(nadir_python MODULE NO_EXTRAS ${NADIR_PYTHON_SOURCES})
set(NADIR_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/nadir)
set_target_properties(nadir_python PROPERTIES
  OUTPUT_NAME _nadir
  LIBRARY_OUTPUT_DIRECTORY ${NADIR_PYTHON_PACKAGE_DIR}
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(nadir_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(nadir_python PRIVATE nadir::report nadir::engine nadir::sim nadir::stl nadir::plot
                      nadir::core nlohmann_json::nlohmann_json TBB::tbb)
# The static libraries' symbols stay inside the extension (only PyInit__nadir is exported).
target_link_options(nadir_python PRIVATE -Wl,--exclude-libs,ALL)

# The pure-Python part of the package, copied beside the extension at build time.
file(GLOB NADIR_PYTHON_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/nadir/*.py)
set(_copied "")
foreach(_f ${NADIR_PYTHON_FILES})
  get_filename_component(_name ${_f} NAME)
  add_custom_command(OUTPUT ${NADIR_PYTHON_PACKAGE_DIR}/${_name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${_f} ${NADIR_PYTHON_PACKAGE_DIR}/${_name}
                     DEPENDS ${_f} VERBATIM)
  list(APPEND _copied ${NADIR_PYTHON_PACKAGE_DIR}/${_name})
endforeach()
add_custom_target(nadir_python_files ALL DEPENDS ${_copied})
add_dependencies(nadir_python nadir_python_files)

# The pytest suite (python/tests), one CTest test per file, label `unit` (and `python`). It runs
# the interpreter the module was built for, the module from this build tree and the `nadir`
# binary of this build (the CLI–Python agreement tests). A missing pytest is a failing test, never
# a skipped one; python/tests/conftest.py also fails a run in which any test was skipped.
if(NADIR_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest"
                  RESULT_VARIABLE _pytest_rc OUTPUT_QUIET ERROR_QUIET)
  file(GLOB NADIR_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(_t ${NADIR_PYTHON_TESTS})
    get_filename_component(_name ${_t} NAME_WE)
    if(_pytest_rc EQUAL 0)
      add_test(NAME python.${_name}
               COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider -rs ${_t}
               WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    else()
      add_test(NAME python.${_name}
               COMMAND ${CMAKE_COMMAND} -E echo
                       "pytest is missing for ${Python3_EXECUTABLE}: install python3-pytest (scripts/install-deps.sh)")
      set_tests_properties(python.${_name} PROPERTIES WILL_FAIL ON)
    endif()
    set_tests_properties(python.${_name} PROPERTIES LABELS "unit;python" TIMEOUT 300
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;NADIR_BIN=$<TARGET_FILE:nadir>;NADIR_SOURCE_DIR=${CMAKE_SOURCE_DIR};NADIR_BUILD_DIR_FOR_TESTS=${CMAKE_BINARY_DIR}")
  endforeach()
endif()
