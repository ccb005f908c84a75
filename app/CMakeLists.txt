# The command line: one file per subcommand (cmd_*.cpp), shared helpers in common.cpp.
add_executable(pdwcam main.cpp common.cpp cmd_compile.cpp cmd_show.cpp cmd_simulate.cpp
                      cmd_preview.cpp cmd_presets.cpp cmd_lint.cpp cmd_batch.cpp cmd_inverse.cpp
                      cmd_report.cpp help.cpp)
target_link_libraries(pdwcam PRIVATE pdw_report pdw_inverse pdw_job pdw_batch pdw_sim pdw_gcode pdw_design pdw_presets
                                     pdw_core CLI11::CLI11)
pdwcam_target_warnings(pdwcam)
set_target_properties(pdwcam PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# `cmake --install build/release --prefix PREFIX`: the binary, its manual page and shell
# completions (bash and zsh), where distributions look for them.
include(GNUInstallDirs)
set(PDWCAM_MAN_DATE "December 2026")
configure_file(${PROJECT_SOURCE_DIR}/share/man/pdwcam.1.in ${CMAKE_BINARY_DIR}/pdwcam.1 @ONLY)
install(TARGETS pdwcam RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${CMAKE_BINARY_DIR}/pdwcam.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES ${PROJECT_SOURCE_DIR}/share/completions/pdwcam.bash
        DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions RENAME pdwcam)
install(FILES ${PROJECT_SOURCE_DIR}/share/completions/_pdwcam
        DESTINATION ${CMAKE_INSTALL_DATADIR}/zsh/site-functions)

# The JSON Schemas of the design, preset and sweep files and of every --json output, embedded
# for `pdwcam schema`.
file(GLOB PDWCAM_SCHEMA_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/design.schema.json
     ${PROJECT_SOURCE_DIR}/docs/schemas/*.schema.json)
string(REPLACE ";" "|" PDWCAM_SCHEMA_LIST "${PDWCAM_SCHEMA_FILES}")
set(PDWCAM_EMBEDDED_SCHEMAS ${CMAKE_CURRENT_BINARY_DIR}/embedded_schemas.cpp)
add_custom_command(
  OUTPUT ${PDWCAM_EMBEDDED_SCHEMAS}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${PDWCAM_EMBEDDED_SCHEMAS} -DNAMESPACE=pdw::app
          -DHEADER=embedded_schemas.hpp -DFUNCTION=embedded_schema_files
          "-DFILES=${PDWCAM_SCHEMA_LIST}" -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${PDWCAM_SCHEMA_FILES} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the JSON Schemas"
  VERBATIM)
target_sources(pdwcam PRIVATE cmd_schema.cpp ${PDWCAM_EMBEDDED_SCHEMAS})
target_include_directories(pdwcam PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
