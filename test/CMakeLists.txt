# Unit tests: every test_*.c (or .cpp) in a folder named after the unit it
# tests (core/src's model, ik, tables, crawl, two_at_a_time, time_scaling;
# the renderer; the LCM types; the fake robot's judge) is one executable and one ctest test
# labelled "unit" (the set CI reruns under ASan+UBSan).
set(RSP_TEST_UNITS model ik tables crawl two_at_a_time time_scaling render lcmtypes physics robot)
set(RSP_UNIT_TESTS)
foreach(u ${RSP_TEST_UNITS})
  file(GLOB unit_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${u}/test_*.c
       ${CMAKE_CURRENT_SOURCE_DIR}/${u}/test_*.cpp)
  list(APPEND RSP_UNIT_TESTS ${unit_tests})
endforeach()
# Test-only helpers (e.g. the independent numeric IK reference) shared by tests.
file(GLOB RSP_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.c
     ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
if(RSP_TEST_SUPPORT)
  add_library(rsp_test_support STATIC ${RSP_TEST_SUPPORT})
  target_link_libraries(rsp_test_support PUBLIC rsp_core m)
  target_include_directories(rsp_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
endif()
foreach(src ${RSP_UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE rsp_core rsp_lcmtypes m)
  if(TARGET rsp_test_support)
    target_link_libraries(${name} PRIVATE rsp_test_support)
  endif()
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS unit TIMEOUT 900
                       ENVIRONMENT "RSP_SOURCE_DIR=${PROJECT_SOURCE_DIR};RSP_BINARY_DIR=${PROJECT_BINARY_DIR}")
endforeach()
if(TARGET rsp_render)
  target_link_libraries(test_snapshot PRIVATE rsp_render)
endif()

# CLI-level tests (shell scripts driving the tools), label "cli".
file(GLOB RSP_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(script ${RSP_CLI_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME cli_${name} COMMAND bash ${script} ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli_${name} PROPERTIES LABELS cli TIMEOUT 600)
endforeach()

# libFuzzer targets (test/fuzz/, `make fuzz`, docs/testing.md): built only
# with RSP_FUZZ=ON and clang, never part of ctest. The daemon's modules they
# fuzz are compiled into them, so the fuzzer's coverage reaches those too.
if(RSP_FUZZ)
  set(RSP_FUZZ_TARGETS)
  function(rsp_fuzz_target name)
    add_executable(${name} fuzz/${name}.c ${ARGN})
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/daemon ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
    target_link_libraries(${name} PRIVATE rsp_support rsp_core rsp_lcmtypes m)
    set(RSP_FUZZ_TARGETS ${RSP_FUZZ_TARGETS} ${name} PARENT_SCOPE)
  endfunction()
  set(D ${PROJECT_SOURCE_DIR}/daemon)
  rsp_fuzz_target(fuzz_table_loader)
  rsp_fuzz_target(fuzz_ik_table)
  rsp_fuzz_target(fuzz_vi_table)
  rsp_fuzz_target(fuzz_request ${D}/rspd_request.c ${D}/rspd_guard.c ${D}/rspd_tables.c)
  rsp_fuzz_target(fuzz_robot_state ${D}/rspd_guard.c)
  rsp_fuzz_target(fuzz_config ${D}/rspd_config.c)
  add_custom_target(fuzz_all DEPENDS ${RSP_FUZZ_TARGETS})
endif()

# Loopback tests (label "loopback"): rspd, rsp-fake-robot and rsp-send as
# separate processes, each scenario (test/loopback/test_*.sh) in a private
# network namespace of its own (in_netns.sh + test/lcm_netns_run.sh), so
# LCM's udpm never reaches the host's network and scenarios cannot hear each
# other under ctest -j. Readiness by heartbeat, never by sleep. The fixture
# test builds their small table directory once.
add_executable(rsp_test_send_raw loopback/send_raw.c)
target_link_libraries(rsp_test_send_raw PRIVATE rsp_lcmtypes)
add_executable(rsp_test_send_flood loopback/send_flood.c)
target_link_libraries(rsp_test_send_flood PRIVATE rsp_lcmtypes)
add_executable(rsp_test_send_state loopback/send_state.c)
target_link_libraries(rsp_test_send_state PRIVATE rsp_core rsp_lcmtypes m)
add_executable(rsp_test_send_fragments loopback/send_fragments.c)
add_test(NAME loopback_tables COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/loopback/make_tables.sh ${PROJECT_BINARY_DIR})
set_tests_properties(loopback_tables PROPERTIES FIXTURES_SETUP loopback_tables LABELS loopback TIMEOUT 300)
# Every scenario LABEL/test_NAME.sh becomes test LABEL_NAME, run alone: each
# runs a 500 Hz daemon and a robot on the wall clock, and on a 2-core
# container under a CPU quota even a SCHED_FIFO loop is throttled for 10-20 ms
# when other tests saturate both cores (measured: missed deadlines that the
# fake robot rightly counts as setpoint gaps).
function(rsp_netns_scenarios label)
  file(GLOB scripts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${label}/test_*.sh)
  foreach(script ${scripts})
    get_filename_component(name ${script} NAME_WE)
    string(REGEX REPLACE "^test_" "" name ${name})
    add_test(NAME ${label}_${name}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/loopback/in_netns.sh ${PROJECT_SOURCE_DIR} ${script}
                     ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
    set_tests_properties(${label}_${name} PROPERTIES FIXTURES_REQUIRED loopback_tables LABELS ${label} TIMEOUT 400
                         RUN_SERIAL TRUE)
  endforeach()
endfunction()
rsp_netns_scenarios(loopback)
# Physics tests (label "physics"): the same loop with rsp-sim-robot (MuJoCo)
# in place of the fake robot, and trajectory replays without LCM
# (test/physics/test_*.sh).
rsp_netns_scenarios(physics)
# The simulated robot's pieces (tools/rsp-sim-robot) under test with MuJoCo.
target_sources(test_sim_model PRIVATE ${PROJECT_SOURCE_DIR}/tools/rsp-sim-robot/sim.c
               ${PROJECT_SOURCE_DIR}/tools/rsp-sim-robot/physics_monitor.c)
target_include_directories(test_sim_model PRIVATE ${PROJECT_SOURCE_DIR}/tools/rsp-sim-robot
                           ${PROJECT_SOURCE_DIR}/core/support)
target_link_libraries(test_sim_model PRIVATE rsp_mujoco rsp_support)
# The fake robot's judge of the setpoint stream (tools/rsp-fake-robot).
target_sources(test_robot_monitor PRIVATE ${PROJECT_SOURCE_DIR}/tools/rsp-fake-robot/monitor.c)
target_include_directories(test_robot_monitor PRIVATE ${PROJECT_SOURCE_DIR}/tools/rsp-fake-robot)
target_link_libraries(test_robot_monitor PRIVATE rsp_support)
# White-box: the time scaling's point-mass sums against central differences.
target_include_directories(test_point_sums PRIVATE ${PROJECT_SOURCE_DIR}/core/src/time_scaling
                           ${PROJECT_SOURCE_DIR}/core/src/model)
# Installation: `cmake --install` into a temporary prefix and a project outside
# rsp built against it (find_package and pkg-config), label "install".
add_test(NAME install_consumer COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install.sh ${PROJECT_BINARY_DIR}
         ${PROJECT_SOURCE_DIR})
set_tests_properties(install_consumer PROPERTIES LABELS install TIMEOUT 600)
