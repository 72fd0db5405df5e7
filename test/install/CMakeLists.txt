# A project outside rsp that uses the installed package (test/install/install.sh).
cmake_minimum_required(VERSION 3.25)
project(rsp_consumer C)
find_package(rsp 0.1 REQUIRED)
add_executable(consumer_static consumer.c)
target_link_libraries(consumer_static PRIVATE rsp::rsp_core rsp::rsp_lcmtypes)
add_executable(consumer_shared consumer.c)
target_link_libraries(consumer_shared PRIVATE rsp::rsp_core_shared rsp::rsp_lcmtypes)
