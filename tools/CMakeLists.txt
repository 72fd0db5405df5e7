# Command-line tools: each tools/rsp-NAME/ directory's *.c files form one binary rsp-NAME.
file(GLOB RSP_TOOL_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rsp-*)
add_library(rsp_cli STATIC cli_args.c json_out.c trajectory_csv.c vi_paths.c)
target_include_directories(rsp_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rsp_cli PUBLIC rsp_core)
# --version, and where the tables are: the build tree's own, or share/rsp/tables
# beside an installed program (cli_tables_dir).
target_compile_definitions(rsp_cli PRIVATE RSP_VERSION="${PROJECT_VERSION}" RSP_BINARY_DIR="${PROJECT_BINARY_DIR}"
                           RSP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" RSP_INSTALL_TABLES_DIR="${RSP_INSTALL_TABLES_DIR}")
foreach(dir ${RSP_TOOL_DIRS})
  if(IS_DIRECTORY ${dir})
    get_filename_component(name ${dir} NAME)
    file(GLOB srcs CONFIGURE_DEPENDS ${dir}/*.c ${dir}/*.cpp)
    add_executable(${name} ${srcs})
    target_link_libraries(${name} PRIVATE rsp_cli rsp_core m)
    target_link_libraries(${name} PRIVATE rsp_lcmtypes)
    install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()
