# Every *.lcm file here is turned into C by lcm-gen at build time; nothing
# generated is kept in git. All types live in the LCM package `rsp`.
file(GLOB RSP_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(GEN ${CMAKE_CURRENT_BINARY_DIR}/c)
set(GEN_SOURCES)
set(GEN_HEADERS)
foreach(f ${RSP_LCM_FILES})
  file(STRINGS ${f} struct_lines REGEX "^[ \t]*struct[ \t]+[A-Za-z0-9_]+")
  foreach(line ${struct_lines})
    string(REGEX REPLACE "^[ \t]*struct[ \t]+([A-Za-z0-9_]+).*" "\\1" t "${line}")
    list(APPEND GEN_SOURCES ${GEN}/rsp_${t}.c)
    list(APPEND GEN_HEADERS ${GEN}/rsp_${t}.h)
  endforeach()
endforeach()
add_custom_command(OUTPUT ${GEN_SOURCES} ${GEN_HEADERS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${GEN}
  COMMAND ${LCM_GEN} -c --c-cpath ${GEN} --c-hpath ${GEN} ${RSP_LCM_FILES}
  DEPENDS ${RSP_LCM_FILES}
  COMMENT "lcm-gen: C for the rsp LCM package")
add_library(rsp_lcmtypes STATIC ${GEN_SOURCES})
set_target_properties(rsp_lcmtypes PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(rsp_lcmtypes PUBLIC $<BUILD_INTERFACE:${GEN}>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/rsp_lcmtypes>)
target_link_libraries(rsp_lcmtypes PUBLIC $<BUILD_INTERFACE:PkgConfig::LCM> $<INSTALL_INTERFACE:rsp::lcm>)
# The decoders are what fuzz_request and fuzz_robot_state fuzz first.
if(RSP_FUZZ)
  target_compile_options(rsp_lcmtypes PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
endif()
# The same types for Python (lcm-gen -p): a package `rsp` for lcm-logplayer
# scripts and analysis.
set(GEN_PY ${CMAKE_CURRENT_BINARY_DIR}/python)
add_custom_command(OUTPUT ${GEN_PY}/rsp/__init__.py
  COMMAND ${CMAKE_COMMAND} -E make_directory ${GEN_PY}
  COMMAND ${LCM_GEN} -p --ppath ${GEN_PY} ${RSP_LCM_FILES}
  DEPENDS ${RSP_LCM_FILES}
  COMMENT "lcm-gen: Python for the rsp LCM package")
add_custom_target(rsp_lcmtypes_python ALL DEPENDS ${GEN_PY}/rsp/__init__.py)
install(FILES ${GEN_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/rsp_lcmtypes)
install(FILES ${RSP_LCM_FILES} DESTINATION ${CMAKE_INSTALL_DATADIR}/rsp/lcmtypes)
# Debian's python3 searches lib/python3/dist-packages, whatever the libdir.
install(DIRECTORY ${GEN_PY}/rsp DESTINATION lib/python3/dist-packages)
# lcm-gen output is not ours to fix; keep -Werror from biting on it.
target_compile_options(rsp_lcmtypes PRIVATE -Wno-unused-parameter)
