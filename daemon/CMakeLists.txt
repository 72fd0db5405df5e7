# rspd: the onboard daemon (README "The daemon"). Threads: LCM (main), planner,
# setpoint loop, snapshots.
find_package(Threads REQUIRED)
file(GLOB RSPD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rspd_*.c)
add_executable(rspd ${RSPD_SOURCES})
target_link_libraries(rspd PRIVATE rsp_render rsp_support rsp_core rsp_lcmtypes Threads::Threads m)
install(TARGETS rspd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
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

# test_rspd: the daemon's parts that need no LCM, tables or threads (request
# contract, options, shape cache), as a unit test like test/test_*.c.
add_executable(test_rspd test_rspd.c rspd_config.c rspd_request.c rspd_shape_cache.c rspd_tables.c)
target_link_libraries(test_rspd PRIVATE rsp_support rsp_core rsp_lcmtypes m)
add_test(NAME test_rspd COMMAND test_rspd)
set_tests_properties(test_rspd PROPERTIES LABELS unit TIMEOUT 60)
