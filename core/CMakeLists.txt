# rsp_core: the planning library. Public headers in include/rsp are plain C;
# sources are C11, or C++17 where Eigen/Ipopt are used (no C++ type in the API).
file(GLOB RSP_CORE_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/src/*.c ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(rsp_core STATIC ${RSP_CORE_SOURCES})
target_include_directories(rsp_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(rsp_core PUBLIC Eigen3::Eigen PkgConfig::IPOPT SuiteSparse::CHOLMOD m)
if(RSP_FUZZ)
  target_compile_options(rsp_core PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
endif()
# The IK branch kernel: sqrt must vectorise (no errno) and results must not
# depend on the instruction set its target clone runs on (no contraction).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/ik_branch_eval.c PROPERTIES
                            COMPILE_OPTIONS "-fno-math-errno;-ffp-contract=off")
# The IK root search copies the regular grid's cos/sin tables (384 bytes
# each) per pose: GCC's default inline strategy for that size is rep movsq,
# whose start-up costs ~1 % of an IK solve on Zen 1; vector moves instead.
if(CMAKE_C_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/ik_root_search.c PROPERTIES
                              COMPILE_OPTIONS "-mmemcpy-strategy=vector_loop:1024:noalign,libcall:-1:noalign")
endif()
