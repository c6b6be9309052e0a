# nadir::sim — network model, power flow, Lur'e form, scenarios, Euler and CVODE simulation.
file(GLOB NADIR_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(nadir_sim ${NADIR_SIM_SOURCES})
# Unity builds (NADIR_UNITY_BUILD, top-level CMakeLists.txt): these files define file-local
# helpers under a name another file of this library also uses (num, fmt, kNaN, ...), so each is
# compiled on its own.
set_source_files_properties(src/exp_euler.cpp src/matpower.cpp src/model.cpp src/network.cpp
  src/powerflow.cpp src/psse_case.cpp src/scenarios.cpp src/scenarios_array.cpp
  src/scenarios_io.cpp src/sidecar.cpp src/step_advice.cpp
  PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
add_library(nadir::sim ALIAS nadir_sim)
target_include_directories(nadir_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(nadir_sim
  PUBLIC nadir::core Eigen3::Eigen TBB::tbb nlohmann_json::nlohmann_json
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunlinsoldense_shared
          SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsolband_shared
          SUNDIALS::sunmatrixband_shared SUNDIALS::sunlinsolklu_shared
          SUNDIALS::sunmatrixsparse_shared spdlog::spdlog)
target_compile_definitions(nadir_sim PRIVATE NADIR_CASES_DIR="${CMAKE_SOURCE_DIR}/cases")
# Built-in cases: cases/*.json embedded as raw string literals (the built-ins never read a file).
# Re-generated at configure time; editing or adding a case file re-runs the configure step.
file(GLOB NADIR_BUILTIN_CASES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cases/*.json)
set(NADIR_BUILTIN_CASES_INC "")
foreach(_case ${NADIR_BUILTIN_CASES})
  get_filename_component(_case_name ${_case} NAME_WE)
  file(READ ${_case} _case_text)
  string(APPEND NADIR_BUILTIN_CASES_INC "{\"${_case_name}\", R\"nadir_case(${_case_text})nadir_case\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_case})
endforeach()
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/builtin_cases.inc
     CONTENT "${NADIR_BUILTIN_CASES_INC}" @ONLY)
target_include_directories(nadir_sim PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
