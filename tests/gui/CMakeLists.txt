find_package(Qt5 5.15 REQUIRED COMPONENTS Test)

# QTest GUI tests: one executable each, run on the offscreen platform with the source tree's
# resources, labelled "gui" (ctest -L gui).
function(hm_add_gui_test name)
    add_executable(${name} ${ARGN})
    set_target_properties(${name} PROPERTIES AUTOMOC ON)
    target_link_libraries(${name} PRIVATE hm::widgets Qt5::Test hm_warnings)
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES LABELS gui
        ENVIRONMENT "QT_QPA_PLATFORM=offscreen;HMANAGER_RESOURCES=${HM_RESOURCE_DIR}")
endfunction()

hm_add_gui_test(test_lut_slice_view test_lut_slice_view.cpp)
hm_add_gui_test(test_profile_editor test_profile_editor.cpp)

# The whole window against a freshly started hm-robot-sim, and the hmanager executable's
# --screenshot.
hm_add_gui_test(test_workbench test_workbench.cpp)
target_compile_definitions(test_workbench PRIVATE HM_ROBOT_SIM="$<TARGET_FILE:hm-robot-sim>"
    HM_CLI="$<TARGET_FILE:hmanager-cli>" HM_GUI="$<TARGET_FILE:hmanager>")
add_dependencies(test_workbench hm-robot-sim hmanager-cli hmanager)
set_tests_properties(test_workbench PROPERTIES TIMEOUT 600)

# The calibration wizard: quick cases (refit of a set against the CLI, cancel, push and rollback
# against the test sshd) and, as its own slow test, the live calibration of hm-robot-sim.
hm_add_gui_test(test_wizard test_wizard.cpp)
target_compile_definitions(test_wizard PRIVATE HM_ROBOT_SIM="$<TARGET_FILE:hm-robot-sim>"
    HM_CLI="$<TARGET_FILE:hmanager-cli>")
add_dependencies(test_wizard hm-robot-sim hmanager-cli)
set_tests_properties(test_wizard PROPERTIES TIMEOUT 900 FIXTURES_REQUIRED sshd
    ENVIRONMENT "QT_QPA_PLATFORM=offscreen;HMANAGER_RESOURCES=${HM_RESOURCE_DIR};HM_TEST_SSHD_DIR=${CMAKE_BINARY_DIR}/tests/net/sshd")
add_test(NAME test_wizard_e2e COMMAND test_wizard aLiveCalibrationMeetsTheTruthAndThePushedConfigurationIsLoaded)
set_tests_properties(test_wizard_e2e PROPERTIES LABELS "gui;slow" TIMEOUT 1200 FIXTURES_REQUIRED sshd
    ENVIRONMENT "QT_QPA_PLATFORM=offscreen;HMANAGER_RESOURCES=${HM_RESOURCE_DIR};HM_TEST_SSHD_DIR=${CMAKE_BINARY_DIR}/tests/net/sshd;HM_TEST_WIZARD_E2E=1;QTEST_FUNCTION_TIMEOUT=1150000")
