cmake_minimum_required(VERSION 3.25)
project(rsp VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(RSP_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(RSP_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(RSP_TSAN "Build with -fsanitize=thread (make test-tsan)" OFF)
option(RSP_WERROR "Treat warnings as errors" ON)

add_compile_options(-Wall -Wextra)
if(RSP_WERROR)
  add_compile_options(-Werror)
endif()
# M_PI, clock_gettime, mmap under -std=c11.
add_compile_definitions(_DEFAULT_SOURCE _POSIX_C_SOURCE=200809L)
if(RSP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(RSP_TSAN)
  if(RSP_SANITIZE)
    message(FATAL_ERROR "RSP_TSAN and RSP_SANITIZE cannot be combined")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
  # ThreadSanitizer does not model standalone fences, and GCC says so
  # (-Wtsan) at every atomic_thread_fence. The seqlock in rspd_exec.c keeps
  # its fences for the hardware; TSan judges it by its atomics alone.
  if(CMAKE_C_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-tsan)
  endif()
endif()

# --- dependencies (Debian 12 packages; see docs/dependencies.md) ---------------
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(GLU REQUIRED IMPORTED_TARGET glu)
find_package(PNG REQUIRED)
# OMPL 1.5 (Debian libompl-dev): the RRT baseline of the crawl
# (core/src/crawl/swing_rrt.cpp). Its config gives variables, no target, and
# its OMPL_LIBRARIES names Boost's development symlinks, which libompl-dev
# does not install: libompl.so alone is linked (it needs Boost's runtime).
find_package(ompl REQUIRED)
find_library(RSP_OMPL_LIBRARY ompl HINTS ${OMPL_LIBRARY_DIR} REQUIRED)
add_library(rsp_ompl INTERFACE)
target_include_directories(rsp_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
target_link_libraries(rsp_ompl INTERFACE ${RSP_OMPL_LIBRARY})
# MuJoCo 2.2 (Debian libmujoco-dev): the physics of rsp-sim-robot. Found by
# hand: the package's mujocoConfig.cmake lists /usr/include/libqhull_r, which
# only libqhull-dev provides, and CMake refuses the imported target without it
# (docs/dependencies.md); the C API needs neither qhull nor its headers.
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
find_library(MUJOCO_LIBRARY mujoco REQUIRED)
add_library(rsp_mujoco INTERFACE)
target_include_directories(rsp_mujoco INTERFACE ${MUJOCO_INCLUDE_DIR})
target_link_libraries(rsp_mujoco INTERFACE ${MUJOCO_LIBRARY})
find_program(LCM_GEN lcm-gen REQUIRED)
# SuiteSparse 5.12 ships neither a CMake config nor a .pc file.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(SuiteSparse::CHOLMOD INTERFACE IMPORTED)
target_include_directories(SuiteSparse::CHOLMOD INTERFACE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(SuiteSparse::CHOLMOD INTERFACE ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})

include(GNUInstallDirs)
set(RSP_INSTALL_TABLES_DIR ${CMAKE_INSTALL_DATADIR}/rsp/tables)
enable_testing()

add_subdirectory(lcmtypes)
add_subdirectory(core)
add_subdirectory(daemon)
add_subdirectory(tools)
add_subdirectory(test)
add_subdirectory(bench)

# --- installation (`cmake --install`, and the .deb of `cpack -G DEB`) ---------
# The tools and rspd in bin/, the C headers and rsp_core (static and shared),
# the LCM types (C, Python, the .lcm files), an exported CMake package
# (find_package(rsp)), rsp.pc, the docs, the table format, the daemon's
# systemd unit and example config. Tables are generated (`make tables`) and
# go to share/rsp/tables, where installed tools look for them.
include(CMakePackageConfigHelpers)
install(DIRECTORY core/include/rsp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS rsp_core rsp_core_shared rsp_lcmtypes EXPORT rspTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT rspTargets NAMESPACE rsp:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rsp)
configure_package_config_file(core/package/rspConfig.cmake.in ${PROJECT_BINARY_DIR}/rspConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rsp
                              PATH_VARS RSP_INSTALL_TABLES_DIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/rspConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/rspConfig.cmake ${PROJECT_BINARY_DIR}/rspConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rsp)
# rsp.pc finds the prefix from its own directory, however deep the libdir
# (lib, or lib/x86_64-linux-gnu for a /usr install), so it relocates.
file(RELATIVE_PATH RSP_PC_TO_PREFIX ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
string(REGEX REPLACE "/$" "" RSP_PC_TO_PREFIX "${RSP_PC_TO_PREFIX}")
configure_file(core/package/rsp.pc.in ${PROJECT_BINARY_DIR}/rsp.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/rsp.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
install(FILES README.md tables/FORMAT.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY DESTINATION ${RSP_INSTALL_TABLES_DIR})

set(CPACK_PACKAGE_NAME rsp)
set(CPACK_PACKAGE_CONTACT "rsp maintainers <rsp@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "RoboSimian fast-walking planner: rspd, tools and the rsp_core library")
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "liblcm1, coinor-libipopt1v5, libcholmod3, libosmesa6, libglu1-mesa, libpng16-16, gnuplot-nox, libmujoco2.2.2, libompl16")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_GENERATOR DEB)
include(CPack)
