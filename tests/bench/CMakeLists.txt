find_package(benchmark REQUIRED)

add_executable(bench_renderer bench_renderer.cpp)
target_link_libraries(bench_renderer PRIVATE hm::core benchmark::benchmark hm_warnings)
target_compile_definitions(bench_renderer PRIVATE HM_SOURCE_RESOURCE_DIR="${HM_RESOURCE_DIR}")

add_executable(bench_intrinsic bench_intrinsic.cpp)
target_link_libraries(bench_intrinsic PRIVATE hm::core benchmark::benchmark hm_warnings)
target_compile_definitions(bench_intrinsic PRIVATE HM_SOURCE_RESOURCE_DIR="${HM_RESOURCE_DIR}")

add_executable(bench_colour bench_colour.cpp)
target_link_libraries(bench_colour PRIVATE hm::core benchmark::benchmark hm_warnings)
target_compile_definitions(bench_colour PRIVATE HM_SOURCE_RESOURCE_DIR="${HM_RESOURCE_DIR}")

# Robot link: image streaming from hm-robot-sim over loopback beside raw loopback TCP. A plain
# executable (it needs the Qt event loop and percentiles, not Google Benchmark's repetition model).
add_executable(bench_robot_link bench_robot_link.cpp)
target_link_libraries(bench_robot_link PRIVATE hm::net hm_warnings)
target_compile_definitions(bench_robot_link PRIVATE HM_ROBOT_SIM="$<TARGET_FILE:hm-robot-sim>")
add_dependencies(bench_robot_link hm-robot-sim)

add_executable(bench_extrinsic bench_extrinsic.cpp)
target_link_libraries(bench_extrinsic PRIVATE hm::core benchmark::benchmark hm_warnings)
target_compile_definitions(bench_extrinsic PRIVATE HM_SOURCE_RESOURCE_DIR="${HM_RESOURCE_DIR}")

add_executable(bench_refit bench_refit.cpp)
target_link_libraries(bench_refit PRIVATE hm::core benchmark::benchmark hm_warnings)
target_compile_definitions(bench_refit PRIVATE HM_SOURCE_RESOURCE_DIR="${HM_RESOURCE_DIR}")

# The workbench: click to repainted segmentation in the real window (offscreen platform), on an
# image set written by hmanager-cli simulate.
if(HM_BUILD_GUI)
    find_package(Qt5 5.15 REQUIRED COMPONENTS Test)
    add_executable(bench_gui_click bench_gui_click.cpp)
    target_link_libraries(bench_gui_click PRIVATE hm::widgets Qt5::Test benchmark::benchmark hm_warnings)
    target_compile_definitions(bench_gui_click PRIVATE HM_SOURCE_RESOURCE_DIR="${HM_RESOURCE_DIR}"
        HM_CLI="$<TARGET_FILE:hmanager-cli>")
    add_dependencies(bench_gui_click hmanager-cli)
endif()
