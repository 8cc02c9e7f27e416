# The command line as a user types it: every command's --help, bad input, simulate -> info.
find_program(XMLLINT xmllint)
add_test(NAME cli_simulate_info
    COMMAND ${CMAKE_COMMAND}
        -DCLI=$<TARGET_FILE:hmanager-cli>
        -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_work
        -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
        -DXMLLINT=${XMLLINT}
        -P ${CMAKE_CURRENT_SOURCE_DIR}/simulate_info.cmake)
set_tests_properties(cli_simulate_info PROPERTIES
    ENVIRONMENT "HMANAGER_RESOURCES=${HM_RESOURCE_DIR}" TIMEOUT 600)

# advise: searched and given placements, their ranking and pitch ranges, bad input.
add_test(NAME cli_advise
    COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:hmanager-cli>
        -P ${CMAKE_CURRENT_SOURCE_DIR}/advise.cmake)
set_tests_properties(cli_advise PROPERTIES
    ENVIRONMENT "HMANAGER_RESOURCES=${HM_RESOURCE_DIR}" TIMEOUT 120)

# segment --profiles: landmark verdicts in the overlay and the JSON, bad profile files.
add_test(NAME cli_segment_landmarks
    COMMAND ${CMAKE_COMMAND}
        -DCLI=$<TARGET_FILE:hmanager-cli>
        -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_segment_work
        -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
        -P ${CMAKE_CURRENT_SOURCE_DIR}/segment_landmarks.cmake)
set_tests_properties(cli_segment_landmarks PROPERTIES
    ENVIRONMENT "HMANAGER_RESOURCES=${HM_RESOURCE_DIR}" TIMEOUT 300)

add_test(NAME cli_fit_intrinsic
    COMMAND ${CMAKE_COMMAND}
        -DCLI=$<TARGET_FILE:hmanager-cli>
        -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_fit_intrinsic_work
        -P ${CMAKE_CURRENT_SOURCE_DIR}/fit_intrinsic.cmake)
set_tests_properties(cli_fit_intrinsic PROPERTIES
    ENVIRONMENT "HMANAGER_RESOURCES=${HM_RESOURCE_DIR}" TIMEOUT 300)

# hmanager's --screenshot against hm-robot-sim and a saved set: tests/gui/test_workbench.

# refit over a batch with a broken set, reproducibility, --against, history.
add_test(NAME cli_refit
    COMMAND ${CMAKE_COMMAND}
        -DCLI=$<TARGET_FILE:hmanager-cli>
        -DWORK=${CMAKE_CURRENT_BINARY_DIR}/refit_work
        -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
        -DXMLLINT=${XMLLINT}
        -P ${CMAKE_CURRENT_SOURCE_DIR}/refit.cmake)
set_tests_properties(cli_refit PROPERTIES
    ENVIRONMENT "HMANAGER_RESOURCES=${HM_RESOURCE_DIR}" TIMEOUT 900)
