# nadir::engine — risk bounds, per-scenario thresholds, falsification-driven bisection.
file(GLOB NADIR_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(nadir_engine ${NADIR_ENGINE_SOURCES})
# Unity builds (NADIR_UNITY_BUILD, top-level CMakeLists.txt): these files define file-local
# helpers under a name another file of this library also uses (num, fmt, kNaN, ...), so each is
# compiled on its own.
set_source_files_properties(src/falsifier.cpp src/grid.cpp src/signal.cpp
  PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
add_library(nadir::engine ALIAS nadir_engine)
target_include_directories(nadir_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(nadir_engine PUBLIC nadir::core nadir::stl nadir::sim TBB::tbb PRIVATE spdlog::spdlog)
