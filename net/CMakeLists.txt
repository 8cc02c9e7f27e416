find_package(Qt5 5.15 REQUIRED COMPONENTS Core Network)

# hm_net: the robot protocol (codec, client, server) and SSH deployment.
add_library(hm_net STATIC
    src/frame_codec.cpp
)
add_library(hm::net ALIAS hm_net)
target_include_directories(hm_net PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(hm_net PUBLIC cxx_std_17)
target_link_libraries(hm_net PUBLIC hm::core Qt5::Core Qt5::Network PRIVATE hm_warnings)
