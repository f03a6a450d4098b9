# The build of finite_time_ctrl's wheel (scikit-build-core runs it):
# the bundled URDFs, and the compiled rollout engine
# (finite_time_ctrl.engine._core) against the C++ library of the exact
# `pin` wheel the build environment holds, which pyproject.toml pins to
# the runtime's version.
#
# The engine is required wherever a C++ compiler is found. Without one
# (or with FTC_BUILD_ENGINE=0 in the environment) the wheel is pure
# Python, and finite_time_ctrl.engine says once, on first use, why it
# runs on NumPy alone.
cmake_minimum_required(VERSION 3.30)
project(finite_time_ctrl LANGUAGES NONE)

install(
  DIRECTORY robots/
  DESTINATION finite_time_ctrl/robots
  FILES_MATCHING
  PATTERN "*.urdf")

set(FTC_ENGINE_REASON "")
if(DEFINED ENV{FTC_BUILD_ENGINE} AND "$ENV{FTC_BUILD_ENGINE}" STREQUAL "0")
  set(FTC_ENGINE_REASON "it was not built: FTC_BUILD_ENGINE=0 was set when the package was installed")
else()
  include(CheckLanguage)
  check_language(CXX)
  if(NOT CMAKE_CXX_COMPILER)
    set(FTC_ENGINE_REASON "it was not built: no C++ compiler was found when the package was installed (install g++ and reinstall)")
  endif()
endif()

find_package(Python 3.10 REQUIRED COMPONENTS Interpreter)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -c "import importlib.metadata as m; print(m.version('pin'))"
  OUTPUT_VARIABLE FTC_PIN_VERSION
  OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)

if(FTC_ENGINE_REASON STREQUAL "")
  enable_language(CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  find_package(Python 3.10 REQUIRED COMPONENTS Interpreter Development.Module)
  # The pin wheel installs Pinocchio, Boost and their CMake configs under
  # site-packages/cmeel.prefix; cmeel-eigen and cmeel-urdfdom-headers add
  # the headers it does not carry.
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -m cmeel cmake
    OUTPUT_VARIABLE FTC_CMEEL_PREFIX
    ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
  list(PREPEND CMAKE_PREFIX_PATH "${FTC_CMEEL_PREFIX}")
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
    OUTPUT_VARIABLE nanobind_ROOT
    OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
  find_package(nanobind CONFIG REQUIRED)
  find_package(pinocchio ${FTC_PIN_VERSION} EXACT CONFIG REQUIRED)
  set(FTC_BOOST_PYTHON "python${Python_VERSION_MAJOR}${Python_VERSION_MINOR}")
  find_package(Boost CONFIG REQUIRED COMPONENTS ${FTC_BOOST_PYTHON})

  nanobind_add_module(
    _core NOMINSIZE
    src/engine/module.cpp
    src/engine/actuators.cpp
    src/engine/compiled.cpp
    src/engine/dissipation.cpp
    src/engine/disturbances.cpp
    src/engine/dynamics.cpp
    src/engine/estimators.cpp
    src/engine/exponential.cpp
    src/engine/kernels.cpp
    src/engine/laws.cpp
    src/engine/parameters.cpp
    src/engine/rollout.cpp
    src/engine/sampled.cpp
    src/engine/sensors.cpp)
  # No -march=native: the extension must keep the wheel's baseline x86-64
  # flags, or Eigen's alignment differs from libpinocchio's.
  target_compile_definitions(
    _core PRIVATE FTC_PINOCCHIO_VERSION="${FTC_PIN_VERSION}")
  target_link_libraries(
    _core PRIVATE pinocchio::pinocchio_default Boost::${FTC_BOOST_PYTHON}
                  ${CMAKE_DL_LIBS})
  # Resolve libpinocchio and Boost from the runtime environment's pin
  # wheel (site-packages/cmeel.prefix/lib), never from the build's.
  set_target_properties(
    _core PROPERTIES INSTALL_RPATH "$ORIGIN/../../cmeel.prefix/lib"
                     BUILD_WITH_INSTALL_RPATH ON)
  install(TARGETS _core LIBRARY DESTINATION finite_time_ctrl/engine)
  set(FTC_ENGINE_BUILT True)
else()
  message(WARNING "finite_time_ctrl: the compiled engine is skipped: ${FTC_ENGINE_REASON}")
  set(FTC_ENGINE_BUILT False)
endif()

configure_file(src/engine/_build_info.py.in _build_info.py @ONLY)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/_build_info.py"
        DESTINATION finite_time_ctrl/engine)
