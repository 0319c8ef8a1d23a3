find_package(GTest REQUIRED)
file(GLOB INTRUDE_TEST_SOURCES CONFIGURE_DEPENDS *.cpp)
add_executable(intrude_tests ${INTRUDE_TEST_SOURCES} ${INTRUDE_ALLOCATION_SOURCE})
target_compile_options(intrude_tests PRIVATE ${INTRUDE_WARNINGS})
target_compile_definitions(intrude_tests PRIVATE
  INTRUDE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  INTRUDE_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
  INTRUDE_EXECUTABLE="$<TARGET_FILE:intrude>")
target_link_libraries(intrude_tests PRIVATE intrude_lib GTest::gtest GTest::gtest_main)
add_dependencies(intrude_tests intrude)
include(GoogleTest)
# ctest runs tests side by side on 2 cores: threads that sleep instead of spinning keep the
# multi-threaded tests from starving each other.
gtest_discover_tests(intrude_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ENVIRONMENT OMP_WAIT_POLICY=passive)
# The report's plotting, on a synthetic analysis folder (needs python3-matplotlib).
add_test(NAME report_figures COMMAND sh ${PROJECT_SOURCE_DIR}/report/test_report.sh)
# The layers the build enforces (CMakeLists.txt): an include that points up a layer does not
# compile against that layer's include folder; the same file with an allowed include does.
foreach(check io_includes_protocol:io:TRUE io_includes_io:io:FALSE neighbor_includes_geometry:neighbor:TRUE)
  string(REPLACE ":" ";" parts ${check})
  list(GET parts 0 name)
  list(GET parts 1 layer)
  list(GET parts 2 must_fail)
  add_test(NAME layer_edge_${name}
           COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 -fsyntax-only -I${CMAKE_BINARY_DIR}/layer_include/${layer}
                   -I/usr/include ${CMAKE_CURRENT_SOURCE_DIR}/layers/${name}.cpp)
  set_tests_properties(layer_edge_${name} PROPERTIES WILL_FAIL ${must_fail})
endforeach()
# VTK's own reader on a small run's snapshots (Debian python3-vtk9, scripts/setup installs it).
add_test(NAME vtk_reader COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/vtk/test_vtk_reader.py $<TARGET_FILE:intrude>
                                 ${CMAKE_CURRENT_SOURCE_DIR}/data/tiny_run.toml ${CMAKE_BINARY_DIR}/vtk_reader_test)
# The report in headless Chromium (Debian chromium, playwright-core from npm: scripts/setup).
add_test(NAME report_browser COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/browser/test_report_browser.sh $<TARGET_FILE:intrude>
                                     ${CMAKE_CURRENT_SOURCE_DIR}/data/tiny_run.toml ${CMAKE_BINARY_DIR}/report_browser_test)
# scripts/campaign end to end on the tiny scenario, in a temporary root (tests/campaign/).
add_test(NAME campaign_script COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/campaign/test_campaign.sh $<TARGET_FILE:intrude> ${PROJECT_SOURCE_DIR})
