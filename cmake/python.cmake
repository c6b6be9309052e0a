# Decides NADIR_PYTHON (build the Python module in python/) and finds what it needs: a Python 3
# interpreter with its development files, pybind11 (CMake config) and numpy.
#
#   NADIR_PYTHON unset (first configure): ON when all of them are found, OFF otherwise (a message
#                says what is missing); the choice is then cached. A build directory configured
#                before the module existed stays without it (OFF, with a message saying how to
#                turn it on), since the module makes every object position-independent.
#   NADIR_PYTHON=ON:  all of them are required (configure fails naming what is missing); what
#                scripts/test.sh passes, so CI can never skip the module and its tests.
#   NADIR_PYTHON=OFF: no module.
#
# Interpreter: Python3_EXECUTABLE when given (`pip install .` passes its own), else Debian's
# /usr/bin/python3, for which Debian's python3-pybind11 and python3-numpy are built. Deliberately
# not the first `python3` on PATH: a pyenv or conda interpreter there has neither.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH
      "Python interpreter the module is built for (default: Debian's /usr/bin/python3)")
endif()

if(DEFINED CACHE{NADIR_PYTHON})
  set(_nadir_python_required ${NADIR_PYTHON})
else()
  set(_nadir_python_required OFF)
endif()

if(NADIR_PYTHON_EXISTING_BUILD)
  message(STATUS "nadir: Python module not built in this existing build directory (configured "
                 "before the module existed); -DNADIR_PYTHON=ON builds it (a full rebuild)")
  option(NADIR_PYTHON "Build the Python module (python/, docs/python.md)" OFF)
elseif(NOT DEFINED CACHE{NADIR_PYTHON} OR NADIR_PYTHON)
  set(_nadir_python_missing "")
  find_package(Python3 3.9 COMPONENTS Interpreter Development.Module)
  if(NOT Python3_FOUND)
    list(APPEND _nadir_python_missing "Python 3 interpreter and headers (Debian: python3-dev)")
  else()
    # pybind11's own search uses the Python found above (its FindPython mode).
    find_package(pybind11 2.10 CONFIG QUIET)
    if(NOT pybind11_FOUND)
      list(APPEND _nadir_python_missing "pybind11 (Debian: pybind11-dev python3-pybind11)")
    endif()
    execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy"
                    RESULT_VARIABLE _nadir_numpy_rc OUTPUT_QUIET ERROR_QUIET)
    if(NOT _nadir_numpy_rc EQUAL 0)
      list(APPEND _nadir_python_missing "numpy for ${Python3_EXECUTABLE} (Debian: python3-numpy)")
    endif()
  endif()
  if(_nadir_python_missing)
    list(JOIN _nadir_python_missing ", " _nadir_missing_text)
    if(_nadir_python_required)
      message(FATAL_ERROR "NADIR_PYTHON=ON but the Python module cannot be built: missing "
                          "${_nadir_missing_text}. Install them with scripts/install-deps.sh, or "
                          "configure with -DNADIR_PYTHON=OFF.")
    endif()
    message(STATUS "nadir: Python module not built (missing ${_nadir_missing_text})")
    set(_nadir_python_default OFF)
  else()
    message(STATUS "nadir: Python module for ${Python3_EXECUTABLE} (Python ${Python3_VERSION}, "
                   "pybind11 ${pybind11_VERSION})")
    set(_nadir_python_default ON)
  endif()
  option(NADIR_PYTHON "Build the Python module (python/, docs/python.md)" ${_nadir_python_default})
endif()
