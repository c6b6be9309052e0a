# nadir::stl — Signal Temporal Logic: parser, robustness, incremental monitor. C++ standard library
# only (no numerical library).
file(GLOB NADIR_STL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(nadir_stl ${NADIR_STL_SOURCES})
add_library(nadir::stl ALIAS nadir_stl)
target_include_directories(nadir_stl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(nadir_stl PUBLIC nadir::core)  # the error type; core is standard C++ only

# The preset spec files are compiled in (a generated header of raw string literals), so an
# installed binary never needs the source tree. `uk` first: it is the default.
set(NADIR_STL_PRESETS uk uk-paper gb-sqss ce nordic ie nem ercot)
set(_spec_files "")
foreach(_p IN LISTS NADIR_STL_PRESETS)
  list(APPEND _spec_files ${CMAKE_SOURCE_DIR}/specs/${_p}.stl)
endforeach()
set(_presets_header ${CMAKE_CURRENT_BINARY_DIR}/generated/nadir_stl_presets.hpp)
string(REPLACE ";" "\\;" _names_arg "${NADIR_STL_PRESETS}")
add_custom_command(
  OUTPUT ${_presets_header}
  COMMAND ${CMAKE_COMMAND} -DOUT=${_presets_header} -DNAMES=${_names_arg}
          -DDIR=${CMAKE_SOURCE_DIR}/specs -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_specs.cmake
  DEPENDS ${_spec_files} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_specs.cmake
  COMMENT "Embedding STL presets: ${NADIR_STL_PRESETS}"
  VERBATIM)
target_sources(nadir_stl PRIVATE ${_presets_header})
target_include_directories(nadir_stl PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

# Exact agreement between the offline evaluator and the vectorised monitor needs the same rounding
# in both: never contract a*b+c into an FMA in one place and not the other.
target_compile_options(nadir_stl PRIVATE -ffp-contract=off)
