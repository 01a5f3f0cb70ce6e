# A consumer that enables only C++ (issue #10): find_package(lfo) must work without C.
cmake_minimum_required(VERSION 3.25)
project(lfo_cxx_only CXX)
find_package(lfo 0.2 REQUIRED)
add_executable(omega0_models ${EXAMPLE_SOURCE})
target_link_libraries(omega0_models PRIVATE lfo::model)
