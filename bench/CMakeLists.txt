# Benchmarks print ratios against a baseline measured in the same run (absolute times drift on shared machines).
# They run the library as focustool does: in a process whose heap is tuned (tools/focustool/tuned_heap.h).
set(FOCUS_BENCH_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Optional extra bench data (shared/)")
file(GLOB FOCUS_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${FOCUS_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE focus focus_tuned_heap benchmark::benchmark)
  target_compile_options(${name} PRIVATE ${FOCUS_WARNINGS})
  target_compile_definitions(${name} PRIVATE FOCUS_BENCH_SAMPLES="${PROJECT_SOURCE_DIR}/samples"
                                             FOCUS_BENCH_SHARED="${FOCUS_BENCH_DATA_DIR}")
endforeach()
# These two name the library's internal transform engine (src/math/fft_float.h).
target_include_directories(fft_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_include_directories(continuous_depth_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
