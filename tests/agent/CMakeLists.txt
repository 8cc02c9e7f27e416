# hm-agent, the robot side: its protocol codec cross-checked with hm::net's, LoLA against a fake
# LoLA peer, V4L2 capture against a fake device.
hm_add_test(test_agent_protocol SOURCES test_agent_protocol.cpp LIBS hm::agent_core hm::net)
hm_add_test(test_agent_lola SOURCES test_agent_lola.cpp LIBS hm::agent_core)
hm_add_test(test_agent_v4l2 SOURCES test_agent_v4l2.cpp LIBS hm::agent_core)

# hm-agent is one static executable: no program interpreter, no shared library needed.
if(NOT HM_SANITIZE)
    add_test(NAME agent_is_static
        COMMAND sh -c "! readelf -lW \"$1\" | grep -q INTERP && ! readelf -dW \"$1\" | grep -q NEEDED" sh
            $<TARGET_FILE:hm-agent>)
endif()

# Camera heights against core's nominal geometry; the configuration folder and SHA-256 against
# core's digest.
hm_add_test(test_agent_kinematics SOURCES test_agent_kinematics.cpp LIBS hm::agent_core hm::core)
hm_add_test(test_agent_config SOURCES test_agent_config.cpp LIBS hm::agent_core hm::core)
# The protocol server in-process with fake cameras and head, over a real loopback socket.
hm_add_test(test_agent_server SOURCES test_agent_server.cpp LIBS hm::agent_core)
# End to end in one process: the server over the fake LoLA and rendered fake V4L2 cameras,
# spoken to by hmanager's RobotClient.
hm_add_test(test_agent_e2e SOURCES test_agent_e2e.cpp LIBS hm::agent_core hm::net hm::core)
# A short calibration (pitch sweep and offset) by CalibrationSession against the in-process agent.
add_executable(test_agent_calibration test_agent_calibration.cpp)
target_link_libraries(test_agent_calibration PRIVATE hm::agent_core hm::net hm::core hm_warnings GTest::gtest_main)
target_compile_definitions(test_agent_calibration PRIVATE HM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_test(NAME test_agent_calibration COMMAND test_agent_calibration)
set_tests_properties(test_agent_calibration PROPERTIES TIMEOUT 600 LABELS slow
    ENVIRONMENT "QT_QPA_PLATFORM=offscreen;HMANAGER_RESOURCES=${HM_RESOURCE_DIR}")
