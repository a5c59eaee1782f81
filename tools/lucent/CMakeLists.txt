# The `lucent` command-line tool: one binary, one file per subcommand.
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
file(GLOB LUCENT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(lucent_cli ${LUCENT_CLI_SOURCES})
set_target_properties(lucent_cli PROPERTIES OUTPUT_NAME lucent RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}
                      INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
target_include_directories(lucent_cli PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(lucent_cli PRIVATE lucent_internal CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
target_compile_options(lucent_cli PRIVATE ${LUCENT_WARNINGS})
install(TARGETS lucent_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The host peak loop must compile a*b+c to FMA instructions (ISO C++ mode turns contraction off).
set_source_files_properties(host_peak.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=fast")
