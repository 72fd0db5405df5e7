# One folder per unit, named as in core/src and test/. Every benchmark's
# binary lands flat in build/bench/ so `make bench` runs them in one loop.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
file(GLOB RSP_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/bench_*.c)
foreach(src ${RSP_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  # the test support library gives benchmarks the same small fixtures (e.g.
  # the gait's reduced IK table) as the tests
  target_link_libraries(${name} PRIVATE rsp_core rsp_test_support m)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/test ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()
# The daemon benchmark's client (scripts/bench-daemon.sh runs it with rspd and
# the fake robot in a private network namespace; `make bench` calls the
# script). Not named bench_* so the plain benchmark loop skips it.
add_executable(daemon_bench_client daemon/daemon_bench_client.c)
target_link_libraries(daemon_bench_client PRIVATE rsp_core rsp_lcmtypes m)
