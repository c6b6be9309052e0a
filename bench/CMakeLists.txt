# Benchmarks: bench/bench_*.cpp, each its own Google Benchmark program in build/bin.
file(GLOB _benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${_benches})
  get_filename_component(_name ${src} NAME_WE)
  add_executable(${_name} ${src})
  target_link_libraries(${_name} PRIVATE nadir::engine nadir::sim nadir::stl benchmark::benchmark
                        nlohmann_json::nlohmann_json TBB::tbb)
  # The repository's test data (MATPOWER cases), for the benches of physical cases.
  target_compile_definitions(${_name} PRIVATE NADIR_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data")
endforeach()
