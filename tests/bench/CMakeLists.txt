find_package(benchmark REQUIRED)

add_executable(bench_renderer bench_renderer.cpp)
target_link_libraries(bench_renderer PRIVATE hm::core benchmark::benchmark hm_warnings)
target_compile_definitions(bench_renderer PRIVATE HM_SOURCE_RESOURCE_DIR="${HM_RESOURCE_DIR}")
