find_package(Qt5 5.15 REQUIRED COMPONENTS Core)

# hmanager-cli: the headless tool. Links core (and net for the robot commands), never widgets.
add_executable(hmanager-cli
    cli/main.cpp
    cli/cli_common.cpp
    cli/cmd_advise.cpp
    cli/cmd_calibrate.cpp
    cli/cmd_evaluate.cpp
    cli/cmd_fit.cpp
    cli/cmd_fit_extrinsic.cpp
    cli/cmd_fit_intrinsic.cpp
    cli/cmd_history.cpp
    cli/cmd_refit.cpp
    cli/cmd_info.cpp
    cli/cmd_pull.cpp
    cli/cmd_push.cpp
    cli/cmd_rollback.cpp
    cli/deploy_options.cpp
    cli/cmd_lut.cpp
    cli/cmd_segment.cpp
    cli/cmd_simulate.cpp
)
target_link_libraries(hmanager-cli PRIVATE hm::core hm::net Qt5::Core hm_warnings)
target_compile_definitions(hmanager-cli PRIVATE HM_VERSION="${PROJECT_VERSION}")

# hm-robot-sim: the simulated robot. Links core and net, never widgets.
add_executable(hm-robot-sim robot-sim/main.cpp)
target_link_libraries(hm-robot-sim PRIVATE hm::core hm::net Qt5::Core hm_warnings)
target_compile_definitions(hm-robot-sim PRIVATE HM_VERSION="${PROJECT_VERSION}")

if(HM_BUILD_GUI)
    find_package(Qt5 5.15 REQUIRED COMPONENTS Widgets)
    add_executable(hmanager hmanager/main.cpp)
    target_link_libraries(hmanager PRIVATE hm::widgets Qt5::Widgets hm_warnings)
    target_compile_definitions(hmanager PRIVATE HM_VERSION="${PROJECT_VERSION}")
endif()

# hm-agent: the robot side (docs/agent.md). Links only hm_agent_core (no Qt, no OpenCV) and is
# linked fully statically so that one file runs on the robot whatever libraries it carries. The
# sanitizers need their shared runtimes, so a sanitized build links it dynamically.
add_executable(hm-agent agent/main.cpp)
target_link_libraries(hm-agent PRIVATE hm::agent_core hm_warnings)
target_compile_definitions(hm-agent PRIVATE HM_VERSION="${PROJECT_VERSION}")
if(NOT HM_SANITIZE)
    target_link_options(hm-agent PRIVATE -static)
endif()
