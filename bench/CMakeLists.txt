# soilprobe-bench: every hot loop measured with Google Benchmark. Each module adds its
# benchmarks as bench/bench_<module>.cpp; the glob picks them up at configure time.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
# bench_fem.cpp needs the deal.II FE demo (soilprobe_fem), built only with SOILPROBE_WITH_DEALII.
if(NOT TARGET soilprobe_fem)
  list(FILTER bench_sources EXCLUDE REGEX "/bench_fem\\.cpp$")
endif()
add_executable(soilprobe-bench ${bench_sources})
if(TARGET soilprobe_fem)
  target_link_libraries(soilprobe-bench PRIVATE soilprobe_fem)
endif()
target_link_libraries(soilprobe-bench PRIVATE benchmark::benchmark_main soilprobe_common
                      soilprobe_dem soilprobe_constitutive soilprobe_calibration)
soilprobe_target_defaults(soilprobe-bench)
soilprobe_lto_link(soilprobe-bench)
# bench_driver.cpp loads build/lib/libsoilprobe_umat.so at run time.
if(TARGET soilprobe_umat)
  add_dependencies(soilprobe-bench soilprobe_umat)
endif()
