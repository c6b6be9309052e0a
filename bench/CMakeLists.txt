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
# bench_cvode_segments calls SUNDIALS itself (CVODE with KLU or dense LU, variant settings).
target_link_libraries(bench_cvode_segments PRIVATE SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
                      SUNDIALS::sunlinsoldense_shared SUNDIALS::sunmatrixdense_shared
                      SUNDIALS::sunlinsolklu_shared SUNDIALS::sunmatrixsparse_shared)
