find_package(GTest REQUIRED)
include(GoogleTest)

add_library(pdw_test_support STATIC support/gcode_model.cpp)
target_include_directories(pdw_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pdw_test_support PUBLIC pdw_core)
target_compile_definitions(pdw_test_support PUBLIC
  PDWCAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PDWCAM_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")

function(pdwcam_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE pdw_job pdw_batch pdw_gcode pdw_design pdw_core pdw_test_support
                                        GTest::gtest_main)
  pdwcam_target_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

pdwcam_test(test_core core/test_text.cpp core/test_atomic_file.cpp)
pdwcam_test(test_design design/test_design_json.cpp design/test_spline.cpp
            design/test_crossings.cpp design/test_connections.cpp)
pdwcam_test(test_gcode presets/test_presets.cpp gcode/test_toolpath.cpp gcode/test_examples.cpp
            gcode/test_golden.cpp gcode/test_estimate.cpp gcode/test_lint.cpp gcode/test_limits.cpp)

pdwcam_test(test_batch batch/test_batch.cpp)
pdwcam_test(test_report report/test_report.cpp)
target_link_libraries(test_report PRIVATE pdw_report)

# Command-line tests: exit codes, messages, output files, every example.
add_test(NAME install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/install_test.sh
                              ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_tests.sh $<TARGET_FILE:pdwcam>
                                ${PROJECT_SOURCE_DIR})
# The HTML report in headless Chromium: no console errors, both 3D views drawn, the slider and a
# crossing click work; screenshots in build/.../report-screenshots (label "browser").
add_test(NAME report.browser
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser/run.sh $<TARGET_FILE:pdwcam>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/report-screenshots)
set_tests_properties(report.browser PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 300)
file(GLOB PDWCAM_EXAMPLES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/*.json)
foreach(ex ${PDWCAM_EXAMPLES})
  get_filename_component(exname ${ex} NAME_WE)
  add_test(NAME example.${exname}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/compile_example.sh $<TARGET_FILE:pdwcam>
                   ${ex})
endforeach()

# The JSON Schema accepts every example and rejects typical mistakes (Debian's python3 with
# python3-jsonschema, not whatever python3 is first on PATH).
find_program(PDWCAM_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(PDWCAM_SYSTEM_PYTHON)
  # Every --json output of every example against docs/schemas/output-*.schema.json.
  add_test(NAME schema.outputs
           COMMAND ${PDWCAM_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/schema/validate_outputs.py
                   $<TARGET_FILE:pdwcam> ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/../shared/reference-gcode)
  # Every picture stands on its own: title, scale, nothing outside its frame.
  add_test(NAME svg.layout COMMAND ${PDWCAM_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/svg_layout.py
                                   $<TARGET_FILE:pdwcam> ${PROJECT_SOURCE_DIR})
  add_test(NAME schema COMMAND ${PDWCAM_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/schema/validate.py
                               ${PROJECT_SOURCE_DIR})
endif()

# Simulator tests (physics in the optimised build; the slow ones carry the label "slow").
function(pdwcam_sim_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE pdw_sim pdw_design pdw_core pdw_test_support
                                        GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/sim)
  pdwcam_target_warnings(${name})
  # Physics runs in the optimised build (the test workflow); `ctest -LE physics` skips it.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS physics)
endfunction()
pdwcam_sim_test(test_sim sim/test_energies.cpp sim/test_validation.cpp sim/test_behaviour.cpp
                sim/test_homogenize.cpp sim/test_solver_honesty.cpp sim/test_bloch.cpp
                sim/test_symmetry.cpp)
# Dense reference spectra in the Bloch-wave tests.
target_link_libraries(test_sim PRIVATE Eigen3::Eigen)
# Our supernodal factorisation against CHOLMOD's simplicial one: small matrices, no physics,
# so it runs under the sanitizers as well.
add_executable(test_supernodal sim/test_supernodal.cpp)
target_link_libraries(test_supernodal PRIVATE pdw_sim GTest::gtest_main)
target_include_directories(test_supernodal PRIVATE ${PROJECT_SOURCE_DIR}/src)
pdwcam_target_warnings(test_supernodal)
gtest_discover_tests(test_supernodal DISCOVERY_TIMEOUT 60)
# The paper's figures with the model as `preview` runs it (the job layer's process values).
pdwcam_sim_test(test_paper sim/test_paper.cpp)
target_link_libraries(test_paper PRIVATE pdw_job)

# The speed-accuracy study at its tiny size (docs/speed-accuracy.md cannot rot).
add_executable(test_study study/test_study.cpp)
target_link_libraries(test_study PRIVATE pdw_study GTest::gtest_main)
pdwcam_target_warnings(test_study)
target_compile_definitions(test_study PRIVATE PDWCAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_study DISCOVERY_TIMEOUT 60 PROPERTIES LABELS physics)
add_test(NAME study.cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/study_test.sh
                                $<TARGET_FILE:pdwcam-study> ${PROJECT_SOURCE_DIR})
set_tests_properties(study.cli PROPERTIES LABELS physics)

# `pdwcam inverse`: symmetry classes, class profiles, round trips, shards (physics: it
# homogenises hundreds of cells).
add_executable(test_inverse inverse/test_inverse.cpp)
target_link_libraries(test_inverse PRIVATE pdw_inverse pdw_test_support GTest::gtest_main)
pdwcam_target_warnings(test_inverse)
gtest_discover_tests(test_inverse DISCOVERY_TIMEOUT 60 PROPERTIES LABELS physics)
