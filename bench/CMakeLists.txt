file(GLOB RSP_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.c)
foreach(src ${RSP_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  # the test support library gives benchmarks the same small fixtures (e.g.
  # the gait's reduced IK table) as the tests
  target_link_libraries(${name} PRIVATE rsp_core rsp_test_support m)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/test)
endforeach()
