find_package(Qt5 5.15 REQUIRED COMPONENTS Core Gui Widgets)

# hm_widgets: views, editors and the QObject documents the GUI is built from.
add_library(hm_widgets STATIC
    src/image_view.cpp
    src/main_window.cpp
    src/mat_image.cpp
    src/sim_camera_source.cpp
    include/hm/widgets/image_view.h
    include/hm/widgets/main_window.h
    include/hm/widgets/sim_camera_source.h
)
add_library(hm::widgets ALIAS hm_widgets)
set_target_properties(hm_widgets PROPERTIES AUTOMOC ON)
target_include_directories(hm_widgets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(hm_widgets PUBLIC cxx_std_17)
target_link_libraries(hm_widgets PUBLIC hm::core hm::net Qt5::Widgets PRIVATE hm_warnings)
