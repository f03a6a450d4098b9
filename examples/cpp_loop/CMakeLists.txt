# A 1 kHz FIDC loop in C++ on finite_time_ctrl's library, against a
# simulated plant (Pinocchio's ABA and RK4). Configure with the prefixes
# the Python package gives:
#
#   cmake -S examples/cpp_loop -B build/cpp_loop \
#         -DCMAKE_PREFIX_PATH="$(python -m finite_time_ctrl.cmake_dir)"
#   cmake --build build/cpp_loop
#   build/cpp_loop/cpp_loop robots/paper_2dof.urdf
cmake_minimum_required(VERSION 3.22)
project(cpp_loop LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# The library's package finds the Pinocchio it was built against (the pin
# wheel's); the URDF parser comes with it.
find_package(finite_time_ctrl CONFIG REQUIRED)
find_package(pinocchio CONFIG REQUIRED)

add_executable(cpp_loop main.cpp)
# No -march=native: the program shares Eigen objects with libpinocchio
# and libfinite_time_ctrl, built for the baseline x86-64; their
# alignment must agree.
target_link_libraries(cpp_loop PRIVATE finite_time_ctrl::control_loop
                                       pinocchio::pinocchio_parsers)
# CMake's build RPATH names the directories of both libraries (in the
# Python environment's site-packages): the program runs from its build
# tree without LD_LIBRARY_PATH.
