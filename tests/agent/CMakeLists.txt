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
