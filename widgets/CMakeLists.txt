find_package(Qt5 5.15 REQUIRED COMPONENTS Core Gui Widgets)

# hm_widgets: views, editors and the QObject documents the GUI is built from.
add_library(hm_widgets STATIC
    src/calibration_runner.cpp
    src/calibration_wizard.cpp
    src/colour_panel.cpp
    src/colour_tools.cpp
    src/frame_processor.cpp
    src/field_view.cpp
    src/frame_recorder.cpp
    src/image_view.cpp
    src/main_window.cpp
    src/mat_image.cpp
    src/robot_panel.cpp
    src/startup.cpp
    src/colour_table_document.cpp
    src/lut_slice_view.cpp
    src/profiles_document.cpp
    src/profile_editor.cpp
    include/hm/widgets/calibration_runner.h
    include/hm/widgets/calibration_wizard.h
    include/hm/widgets/camera_frame.h
    include/hm/widgets/colour_panel.h
    include/hm/widgets/colour_tools.h
    include/hm/widgets/frame_processor.h
    include/hm/widgets/field_view.h
    include/hm/widgets/frame_recorder.h
    include/hm/widgets/image_view.h
    include/hm/widgets/main_window.h
    include/hm/widgets/robot_panel.h
    include/hm/widgets/startup.h
    include/hm/widgets/colour_table_document.h
    include/hm/widgets/lut_slice_view.h
    include/hm/widgets/profiles_document.h
    include/hm/widgets/profile_editor.h
)
add_library(hm::widgets ALIAS hm_widgets)
set_target_properties(hm_widgets PROPERTIES AUTOMOC ON)
target_include_directories(hm_widgets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(hm_widgets PUBLIC cxx_std_17)
target_link_libraries(hm_widgets PUBLIC hm::core hm::net Qt5::Widgets PRIVATE hm_warnings)
target_compile_definitions(hm_widgets PRIVATE HM_VERSION="${PROJECT_VERSION}")
