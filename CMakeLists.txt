cmake_minimum_required(VERSION 3.20)
project(hmanager VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(HM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HM_BUILD_GUI "Build the Qt GUI (hmanager) and the widgets library" ON)
option(HM_BUILD_BENCHMARKS "Build the Google Benchmark executables under tests/bench" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

# Warnings and sanitizers are attached to our own targets through this interface library,
# never through global flags.
add_library(hm_warnings INTERFACE)
target_compile_options(hm_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(HM_SANITIZE)
    target_compile_options(hm_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
    target_link_options(hm_warnings INTERFACE -fsanitize=address,undefined)
endif()

set(HM_RESOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/resources")

enable_testing()

add_subdirectory(core)
add_subdirectory(net)
if(HM_BUILD_GUI)
    add_subdirectory(widgets)
endif()
add_subdirectory(app)
add_subdirectory(tests)
