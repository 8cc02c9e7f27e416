find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per area; each test case is registered with CTest on its own.
function(hm_add_test name)
    cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
    add_executable(${name} ${ARG_SOURCES})
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} hm_warnings GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE
        HM_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/core/data"
        HM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
        PROPERTIES ENVIRONMENT "QT_QPA_PLATFORM=offscreen;HMANAGER_RESOURCES=${HM_RESOURCE_DIR}")
endfunction()

hm_add_test(test_core_geometry
    SOURCES core/test_camera_model.cpp core/test_nao_head.cpp core/test_field_model.cpp
    LIBS hm::core)
hm_add_test(test_core_formats
    SOURCES core/test_imageset.cpp core/test_yuyv.cpp core/test_sim_truth.cpp core/test_robot_config.cpp
    LIBS hm::core)
hm_add_test(test_core_renderer
    SOURCES core/test_renderer.cpp core/test_simulation.cpp
    LIBS hm::core)
# One process for the whole suite: its cases share one rendered robot (a minute of rendering).
add_executable(test_core_extrinsic core/test_extrinsic.cpp)
target_link_libraries(test_core_extrinsic PRIVATE hm::core hm_warnings GTest::gtest_main)
target_compile_definitions(test_core_extrinsic PRIVATE HM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_test(NAME test_core_extrinsic COMMAND test_core_extrinsic)
set_tests_properties(test_core_extrinsic PROPERTIES TIMEOUT 900 LABELS slow
    ENVIRONMENT "HMANAGER_RESOURCES=${HM_RESOURCE_DIR}")
hm_add_test(test_core_offset
    SOURCES core/test_camera_offset.cpp
    LIBS hm::core)
hm_add_test(test_core_colour
    SOURCES core/test_lut.cpp core/test_segmentation.cpp core/test_lut_seed.cpp core/test_landmarks.cpp
        core/test_landmark_profiles_edit.cpp
    LIBS hm::core)

hm_add_test(test_core_refit
    SOURCES core/test_refit.cpp
    LIBS hm::core)

hm_add_test(test_core_intrinsic
    SOURCES core/test_intrinsic.cpp core/test_lens_uncertainty.cpp
    LIBS hm::core)

add_test(NAME core_has_no_qt
    COMMAND ${CMAKE_COMMAND} -DCORE_DIR=${CMAKE_SOURCE_DIR}/core
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_core_has_no_qt.cmake)

add_subdirectory(cli)
add_subdirectory(net)

if(HM_BUILD_BENCHMARKS)
    add_subdirectory(bench)
endif()

if(HM_BUILD_GUI)
    add_subdirectory(gui)
endif()
add_subdirectory(agent)
