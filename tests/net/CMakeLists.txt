# Robot link: protocol (fuzz-ish), client and simulated robot (in-process and the hm-robot-sim
# executable), SSH deployment against a real sshd.
hm_add_test(test_net_protocol SOURCES test_protocol.cpp LIBS hm::net)

hm_add_test(test_net_link SOURCES test_link.cpp LIBS hm::net)
target_compile_definitions(test_net_link PRIVATE HM_ROBOT_SIM="$<TARGET_FILE:hm-robot-sim>")
add_dependencies(test_net_link hm-robot-sim)

# A throw-away OpenSSH sshd on 127.0.0.1 with its own keys, around the deployment tests.
set(HM_SSHD_DIR ${CMAKE_CURRENT_BINARY_DIR}/sshd)
add_test(NAME sshd_start COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sshd_fixture.sh start ${HM_SSHD_DIR})
add_test(NAME sshd_stop COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sshd_fixture.sh stop ${HM_SSHD_DIR})
set_tests_properties(sshd_start PROPERTIES FIXTURES_SETUP sshd)
set_tests_properties(sshd_stop PROPERTIES FIXTURES_CLEANUP sshd)

add_executable(test_net_ssh test_ssh_deploy.cpp)
target_link_libraries(test_net_ssh PRIVATE hm::net hm_warnings GTest::gtest_main)
target_compile_definitions(test_net_ssh PRIVATE HM_CLI="$<TARGET_FILE:hmanager-cli>")
add_dependencies(test_net_ssh hmanager-cli)
gtest_discover_tests(test_net_ssh DISCOVERY_TIMEOUT 60
    PROPERTIES FIXTURES_REQUIRED sshd ENVIRONMENT "HM_TEST_SSHD_DIR=${HM_SSHD_DIR}" TIMEOUT 120)

# End to end: calibrate a simulated robot over the protocol, push the result over SSH, check the
# simulator reloaded it and the fit matches its truth (about 1-2 minutes of rendering).
add_executable(test_net_calibrate_e2e test_calibrate_e2e.cpp)
target_link_libraries(test_net_calibrate_e2e PRIVATE hm::net hm_warnings GTest::gtest_main)
target_compile_definitions(test_net_calibrate_e2e PRIVATE HM_CLI="$<TARGET_FILE:hmanager-cli>"
    HM_ROBOT_SIM="$<TARGET_FILE:hm-robot-sim>")
add_dependencies(test_net_calibrate_e2e hmanager-cli hm-robot-sim)
add_test(NAME test_net_calibrate_e2e COMMAND test_net_calibrate_e2e)
set_tests_properties(test_net_calibrate_e2e PROPERTIES FIXTURES_REQUIRED sshd RUN_SERIAL TRUE LABELS slow
    TIMEOUT 1200 ENVIRONMENT "HM_TEST_SSHD_DIR=${HM_SSHD_DIR};HMANAGER_RESOURCES=${HM_RESOURCE_DIR}")
