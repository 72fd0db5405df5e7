# rspd: the onboard daemon (README "The daemon"). Threads: LCM (main), setpoint
# loop, snapshots; the planner is a process of its own, rspd-plan, so that a
# crash in planning cannot end the setpoint stream, and so is the snapshots'
# renderer, rspd-render, so that OSMesa and LLVM are never mapped into rspd.
find_package(Threads REQUIRED)
# Its modules (everything but main) as a library, which the daemon and its
# unit test link alike.
file(GLOB RSPD_MODULES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rspd_*.c)
list(REMOVE_ITEM RSPD_MODULES ${CMAKE_CURRENT_SOURCE_DIR}/rspd_main.c ${CMAKE_CURRENT_SOURCE_DIR}/rspd_render_main.c
     ${CMAKE_CURRENT_SOURCE_DIR}/rspd_plan_main.c)
add_library(rspd_modules STATIC ${RSPD_MODULES})
target_include_directories(rspd_modules PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rspd_modules PUBLIC rsp_support rsp_core rsp_lcmtypes Threads::Threads m)
add_executable(rspd rspd_main.c)
target_link_libraries(rspd PRIVATE rspd_modules)
# rspd finds rspd-render in its own directory: built and installed together.
add_executable(rspd-render rspd_render_main.c)
target_include_directories(rspd-render PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rspd-render PRIVATE rsp_render rsp_core)
# rspd-plan: the planner in a process of its own (rspd_planproc.h), found
# next to rspd like the renderer.
add_executable(rspd-plan rspd_plan_main.c)
target_link_libraries(rspd-plan PRIVATE rspd_modules)
add_dependencies(rspd rspd-render rspd-plan)
install(TARGETS rspd rspd-render rspd-plan RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The unit and the example config name absolute paths, so they are written
# at install time, for the prefix of that install (`cmake --install --prefix`).
install(CODE "
  set(RSP_BINDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}\")
  set(RSP_TABLESDIR \"\${CMAKE_INSTALL_PREFIX}/${RSP_INSTALL_TABLES_DIR}\")
  if(CMAKE_INSTALL_PREFIX STREQUAL \"/usr\")
    set(RSP_SYSCONFDIR /etc)
  else()
    set(RSP_SYSCONFDIR \"\${CMAKE_INSTALL_PREFIX}/etc\")
  endif()
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/rspd.service ${CMAKE_CURRENT_BINARY_DIR}/installed/rspd.service @ONLY)
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/rspd.conf.example ${CMAKE_CURRENT_BINARY_DIR}/installed/rspd.conf.example
                 @ONLY)
  file(INSTALL DESTINATION \"\${CMAKE_INSTALL_PREFIX}/lib/systemd/system\" TYPE FILE
       FILES ${CMAKE_CURRENT_BINARY_DIR}/installed/rspd.service)
  file(INSTALL DESTINATION \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DOCDIR}/examples\" TYPE FILE
       FILES ${CMAKE_CURRENT_BINARY_DIR}/installed/rspd.conf.example)
")

# test_rspd: the daemon's modules that need no running threads (request
# contract, options, shape cache, status and its JSON log), as a unit test
# like test/test_*.c.
add_executable(test_rspd test_rspd.c)
target_link_libraries(test_rspd PRIVATE rspd_modules)
add_test(NAME test_rspd COMMAND test_rspd)
set_tests_properties(test_rspd PROPERTIES LABELS unit TIMEOUT 60)
# test_rspd_exec: the setpoint thread itself (memq://), its staged start.
add_executable(test_rspd_exec test_rspd_exec.c)
target_link_libraries(test_rspd_exec PRIVATE rspd_modules)
add_test(NAME test_rspd_exec COMMAND test_rspd_exec)
set_tests_properties(test_rspd_exec PROPERTIES LABELS "unit;threads" TIMEOUT 60)

# test_rspd_stops: the braking stops of a two-at-a-time plan, checked by the
# tests' own 1 ms check (test/support).
add_executable(test_rspd_stops test_rspd_stops.c)
target_link_libraries(test_rspd_stops PRIVATE rspd_modules rsp_test_support)
target_include_directories(test_rspd_stops PRIVATE ${PROJECT_SOURCE_DIR}/test)
add_test(NAME test_rspd_stops COMMAND test_rspd_stops)
set_tests_properties(test_rspd_stops PROPERTIES LABELS unit TIMEOUT 300)

# test_rspd_planproc: rspd's side of the planner process against a fake
# rspd-plan (test_fake_planner.c) that sends bad records and crashes; both
# built into a directory of their own, where rspd_planproc finds the fake.
add_executable(test_rspd_planproc test_rspd_planproc.c)
target_link_libraries(test_rspd_planproc PRIVATE rspd_modules)
add_executable(test_fake_planner test_fake_planner.c)
target_include_directories(test_fake_planner PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_fake_planner PRIVATE rspd_modules)
set_target_properties(test_rspd_planproc test_fake_planner PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                      ${CMAKE_CURRENT_BINARY_DIR}/fakeplan)
set_target_properties(test_fake_planner PROPERTIES OUTPUT_NAME rspd-plan)
add_dependencies(test_rspd_planproc test_fake_planner)
add_test(NAME test_rspd_planproc COMMAND test_rspd_planproc)
set_tests_properties(test_rspd_planproc PROPERTIES LABELS "unit;threads" TIMEOUT 120)

# test_rspd_threads: the planner, setpoint and snapshot threads together on
# memq://, with the loopback tests' small tables (`make test-tsan` runs it
# under ThreadSanitizer).
add_executable(test_rspd_threads test_rspd_threads.c)
target_link_libraries(test_rspd_threads PRIVATE rspd_modules)
add_test(NAME test_rspd_threads COMMAND test_rspd_threads ${PROJECT_BINARY_DIR}/test-tables/loopback)
set_tests_properties(test_rspd_threads PROPERTIES LABELS "unit;threads" TIMEOUT 900 FIXTURES_REQUIRED loopback_tables)
