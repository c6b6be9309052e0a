# nadir::sim — network model, power flow, Lur'e form, scenarios, Euler and CVODE simulation.
file(GLOB NADIR_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(nadir_sim ${NADIR_SIM_SOURCES})
add_library(nadir::sim ALIAS nadir_sim)
target_include_directories(nadir_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(nadir_sim
  PUBLIC Eigen3::Eigen TBB::tbb nlohmann_json::nlohmann_json
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunlinsoldense_shared
          SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsolband_shared
          SUNDIALS::sunmatrixband_shared spdlog::spdlog)
target_compile_definitions(nadir_sim PRIVATE NADIR_CASES_DIR="${CMAKE_SOURCE_DIR}/cases")
