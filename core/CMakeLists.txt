# rsp_core: the planning library. Public headers in include/rsp are plain C;
# sources are C11, or C++17 where Eigen/Ipopt are used (no C++ type in the API).
# One folder per unit of the paper's method (each with its internal headers):
#   model/          the robot model, its kinematics, collision, true ZMP, support
#   ik/             the geometric IK of the eight families, path IK
#   tables/         the table file format and the IK, VI and shape tables
#   crawl/          the one-at-a-time gait: swings, value iteration, gradient search, polish
#   two_at_a_time/  the two-at-a-time gait: preview control, ZMP reference, timing rules
#   time_scaling/   time-optimal timing under the robot's limits and its 1 ms check
set(RSP_CORE_UNITS model ik tables crawl two_at_a_time time_scaling)
set(RSP_CORE_SOURCES)
set(RSP_CORE_PRIVATE_INCLUDES)
foreach(u ${RSP_CORE_UNITS})
  file(GLOB unit_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${u}/*.c
       ${CMAKE_CURRENT_SOURCE_DIR}/src/${u}/*.cpp)
  list(APPEND RSP_CORE_SOURCES ${unit_sources})
  list(APPEND RSP_CORE_PRIVATE_INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/src/${u})
endforeach()
# One set of position-independent objects makes both the static library
# (what rsp's own programs link) and the shared one (installed next to it).
add_library(rsp_core_objects OBJECT ${RSP_CORE_SOURCES})
set_target_properties(rsp_core_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(rsp_core_objects PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                           PRIVATE ${RSP_CORE_PRIVATE_INCLUDES})
target_link_libraries(rsp_core_objects PUBLIC Eigen3::Eigen PkgConfig::IPOPT SuiteSparse::CHOLMOD PRIVATE rsp_ompl)
if(RSP_FUZZ)
  target_compile_options(rsp_core_objects PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
endif()
foreach(kind STATIC SHARED)
  if(kind STREQUAL "STATIC")
    set(t rsp_core)
  else()
    set(t rsp_core_shared)
  endif()
  add_library(${t} ${kind} $<TARGET_OBJECTS:rsp_core_objects>)
  target_include_directories(${t} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  # Eigen is used inside the library only; the C API needs none of it.
  target_link_libraries(${t} PRIVATE $<BUILD_INTERFACE:Eigen3::Eigen>
                        PUBLIC $<BUILD_INTERFACE:PkgConfig::IPOPT> $<BUILD_INTERFACE:SuiteSparse::CHOLMOD>
                        $<BUILD_INTERFACE:${RSP_OMPL_LIBRARY}>
                        $<INSTALL_INTERFACE:rsp::deps> m)
  set_target_properties(${t} PROPERTIES OUTPUT_NAME rsp_core VERSION ${PROJECT_VERSION}
                        SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR} EXPORT_NAME ${t})
endforeach()
set_target_properties(rsp_core_shared PROPERTIES EXPORT_NAME rsp_core_shared)
# The IK branch kernel: sqrt must vectorise (no errno) and results must not
# depend on the instruction set its target clone runs on (no contraction).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/ik/ik_branch_eval.c PROPERTIES
                            COMPILE_OPTIONS "-fno-math-errno;-ffp-contract=off")
# The IK root search copies the regular grid's cos/sin tables (384 bytes
# each) per pose: GCC's default inline strategy for that size is rep movsq,
# whose start-up costs ~1 % of an IK solve on Zen 1; vector moves instead.
if(CMAKE_C_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/ik/ik_root_search.c PROPERTIES
                              COMPILE_OPTIONS "-mmemcpy-strategy=vector_loop:1024:noalign,libcall:-1:noalign")
endif()

# rsp_support: what the tools and the daemon share besides planning: strict
# command-line parsing, --version and the table directory (cli_args.h), the
# JSON writer with escaping (json_out.h).
add_library(rsp_support STATIC support/cli_args.c support/json_out.c)
target_include_directories(rsp_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(rsp_support PUBLIC rsp_core)
target_compile_definitions(rsp_support PRIVATE RSP_VERSION="${PROJECT_VERSION}" RSP_BINARY_DIR="${PROJECT_BINARY_DIR}"
                           RSP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" RSP_INSTALL_TABLES_DIR="${RSP_INSTALL_TABLES_DIR}")
if(RSP_FUZZ)
  target_compile_options(rsp_support PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
endif()

# rsp_render: off-screen PNG snapshots of the robot (snapshot.h) for rspd's
# logs and rsp-snapshot. OSMesa must come before anything GL on the link line,
# or every gl* call goes to GLVND without a context and the images come out
# black (docs/dependencies.md sec. 4); never add OpenGL::GL here.
add_library(rsp_render STATIC render/snapshot.c)
target_include_directories(rsp_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/render)
target_link_libraries(rsp_render PUBLIC rsp_core PkgConfig::OSMESA PkgConfig::GLU PNG::PNG m)
