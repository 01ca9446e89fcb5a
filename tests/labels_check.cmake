# Lists tests by label and checks that a test with two labels is selected
# by each, and not by a label it lacks. Run by ctest_labels_select_by_each.
function(list_tests label out)
  execute_process(COMMAND ${CTEST} --test-dir ${BUILD_DIR} -N -L ${label}
                  OUTPUT_VARIABLE listing RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "ctest -N -L ${label} failed (${rc})")
  endif()
  set(${out} "${listing}" PARENT_SCOPE)
endfunction()

function(expect label test present)
  list_tests(${label} listing)
  string(FIND "${listing}" "${test}" at)
  if(present AND at EQUAL -1)
    message(FATAL_ERROR "-L ${label} does not select ${test}:\n${listing}")
  elseif(NOT present AND NOT at EQUAL -1)
    message(FATAL_ERROR "-L ${label} selects ${test}, which lacks it")
  endif()
endfunction()

set(install_test InstallTest.FindPackageConsumerBuildsAndTalksToTheDaemon)
expect(install ${install_test} TRUE)
expect(integration ${install_test} TRUE)
expect(unit ${install_test} FALSE)
expect(robot RobotSpoolTest.RoundTripsEveryField TRUE)
expect(unit RobotSpoolTest.RoundTripsEveryField TRUE)
expect(integration RobotSpoolTest.RoundTripsEveryField FALSE)
message(STATUS "labels: every test selected by each of its labels")
