# hm_agent_core: the robot side (hm-agent) without Qt or OpenCV, so that hm-agent links as one
# static executable: the robot protocol codec, LoLA (MessagePack) client and body control, V4L2
# capture, the TCP server, camera heights and the configuration folder. Only the standard library, Linux headers and header-only msgpack-cxx.
add_library(hm_agent_core STATIC
    src/protocol.cpp
    src/lola_codec.cpp
    src/posture.cpp
    src/body_controller.cpp
    src/lola_client.cpp
    src/v4l2_camera.cpp
    src/sha256.cpp
    src/xml_scan.cpp
    src/kinematics.cpp
    src/config_folder.cpp
    src/agent_server.cpp
)
add_library(hm::agent_core ALIAS hm_agent_core)
target_include_directories(hm_agent_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
    # Only the header-only, Qt-free hm/core/result.h is used from core.
    ${PROJECT_SOURCE_DIR}/core/include)
target_compile_features(hm_agent_core PUBLIC cxx_std_17)
target_link_libraries(hm_agent_core PRIVATE hm_warnings)

# MessagePack (LoLA) through Debian's header-only msgpack-cxx (libmsgpack-cxx-dev), without Boost.
find_path(HM_MSGPACK_INCLUDE_DIR msgpack.hpp REQUIRED)
find_package(Threads REQUIRED)
target_include_directories(hm_agent_core SYSTEM PUBLIC ${HM_MSGPACK_INCLUDE_DIR})
target_compile_definitions(hm_agent_core PUBLIC MSGPACK_NO_BOOST=1)
target_link_libraries(hm_agent_core PUBLIC Threads::Threads)
