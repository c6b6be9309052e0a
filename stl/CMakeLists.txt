# nadir::stl — Signal Temporal Logic: parser, robustness, incremental monitor. No numerical library.
file(GLOB NADIR_STL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(nadir_stl ${NADIR_STL_SOURCES})
add_library(nadir::stl ALIAS nadir_stl)
target_include_directories(nadir_stl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The preset spec files are compiled in, so an installed binary never needs the source tree.
target_compile_definitions(nadir_stl PRIVATE NADIR_SPECS_DIR="${CMAKE_SOURCE_DIR}/specs")
