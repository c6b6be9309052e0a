# nadir::report — every result as text, JSON and figures: one header per command's Summary
# (include/nadir/report/<command>.hpp), used by the `nadir` commands and, later, by the Python
# module and the HTML study report (html.hpp). Takes engine Summaries (plus the Problem) and returns
# strings and nlohmann::ordered_json values; never writes a file, never prints (it reads input
# files only for the SHA-256 digests of the report's "reproduce" block, with OpenSSL).
file(GLOB NADIR_REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(nadir_report ${NADIR_REPORT_SOURCES})
# Unity builds (NADIR_UNITY_BUILD, top-level CMakeLists.txt): these files define file-local
# helpers under a name another file of this library also uses (num, fmt, kNaN, ...), so each is
# compiled on its own.
set_source_files_properties(src/worst.cpp
  PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
add_library(nadir::report ALIAS nadir_report)
target_include_directories(nadir_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(nadir_report PUBLIC nadir::engine nadir::plot nlohmann_json::nlohmann_json PRIVATE OpenSSL::Crypto)
