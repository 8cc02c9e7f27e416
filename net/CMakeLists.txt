find_package(Qt5 5.15 REQUIRED COMPONENTS Core Network)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(libssh CONFIG REQUIRED)
find_package(Threads REQUIRED)

# hm_net: the robot protocol (codec, messages, client, simulated robot server) and SSH deployment.
add_library(hm_net STATIC
    src/frame_codec.cpp
    src/messages.cpp
    src/config_watcher.cpp
    src/sim_robot.cpp
    src/robot_server.cpp
    src/robot_client.cpp
    src/ssh_deploy.cpp
    src/link_camera_head.cpp
    src/calibration_session.cpp
    include/hm/net/config_watcher.h
    include/hm/net/sim_robot.h
    include/hm/net/robot_server.h
    include/hm/net/robot_client.h
    include/hm/net/link_camera_head.h
    include/hm/net/calibration_session.h
)
add_library(hm::net ALIAS hm_net)
set_target_properties(hm_net PROPERTIES AUTOMOC ON)
target_include_directories(hm_net PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(hm_net PUBLIC cxx_std_17)
# libssh's CMake target (Debian's libssh-dev) is named plain `ssh`; it stays PRIVATE: no libssh type
# appears in our headers.
target_link_libraries(hm_net
    PUBLIC hm::core Qt5::Core Qt5::Network opencv_core
    PRIVATE hm_warnings opencv_imgcodecs ssh Threads::Threads)

# The simulator parses the configuration it serves with the configuration module once core has
# it (RobotConfig::parse); until then it checks the bytes are XML and reports their digest.
get_target_property(_hm_core_sources hm_core SOURCES)
if("src/robot_config.cpp" IN_LIST _hm_core_sources)
    target_compile_definitions(hm_net PRIVATE HM_HAVE_ROBOT_CONFIG)
endif()

# The robot side (hm-agent): Qt-free, its own targets.
add_subdirectory(agent)
