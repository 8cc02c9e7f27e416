# hm_core: geometry, camera and field models, vision, fits, formats, renderer.
# It must never see Qt: this file does not find Qt, so no Qt include path reaches these sources,
# and tests/check_core_has_no_qt.cmake fails the test run if a Qt header is named here.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(tinyxml2 CONFIG REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto) # SHA-256 of image sets (hardware-accelerated)

add_library(hm_core STATIC
    src/allocator.cpp
    src/atomic_file.cpp
    src/blobs.cpp
    src/camera_model.cpp
    src/colour_statistics.cpp
    src/config_compare.cpp
    src/config_history.cpp
    src/intrinsic_plot.cpp
    src/parallel.cpp
    src/plot_axes.cpp
    src/refit.cpp
    src/refit_report.cpp
    src/chessboard_render.cpp
    src/corner_detector.cpp
    src/skeleton_junctions.cpp
    src/colour_classes.cpp
    src/lut.cpp
    src/lut_commands.cpp
    src/lut_seed.cpp
    src/segmentation.cpp
    src/camera_offset.cpp
    src/distance_eval.cpp
    src/extrinsic_calibration.cpp
    src/extrinsic_fit.cpp
    src/field_model.cpp
    src/landmark_profiles.cpp
    src/landmarks.cpp
    src/line_scan.cpp
    src/pitch_profile.cpp
    src/profile_plot.cpp
    src/simulated_camera_head.cpp
    src/head_aiming.cpp
    src/imageset.cpp
    src/nao_head.cpp
    src/opencv_export.cpp
    src/radial_fit.cpp
    src/radial_sweep.cpp
    src/renderer.cpp
    src/robot_config.cpp
    src/sim_truth.cpp
    src/simulation.cpp
    src/capture_plan.cpp
    src/sweep_advice.cpp
    src/yuyv.cpp
)
add_library(hm::core ALIAS hm_core)
target_include_directories(hm_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(hm_core PUBLIC cxx_std_17)
target_compile_definitions(hm_core PRIVATE HM_SOURCE_RESOURCE_DIR="${HM_RESOURCE_DIR}"
    HM_VERSION="${PROJECT_VERSION}")
target_link_libraries(hm_core
    PUBLIC Eigen3::Eigen opencv_core opencv_imgproc Threads::Threads
    PRIVATE hm_warnings tinyxml2::tinyxml2 opencv_imgcodecs opencv_calib3d OpenSSL::Crypto)
