# nadir::core — what every library shares: the error type (error.hpp), the one form of an option
# check (require.hpp), numbers as text (format.hpp), the power-law fit of convergence studies
# (fit.hpp). C++ standard library only, so that stl (no numerical library) may link it.
file(GLOB NADIR_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(nadir_core ${NADIR_CORE_SOURCES})
add_library(nadir::core ALIAS nadir_core)
target_include_directories(nadir_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
