# ftc::ControlLoop's refusals and one torque, checked by
# tests/unit/test_cpp_control_loop_api.py against the Python package.
cmake_minimum_required(VERSION 3.22)
project(ftc_cpp_api LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
find_package(finite_time_ctrl CONFIG REQUIRED)
find_package(pinocchio CONFIG REQUIRED)
add_executable(api_checks main.cpp)
target_link_libraries(api_checks PRIVATE finite_time_ctrl::control_loop
                                         pinocchio::pinocchio_parsers)
