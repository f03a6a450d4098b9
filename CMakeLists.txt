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
# The package's version (src/finite_time_ctrl/_version.py), for the C++
# library's CMake package.
file(STRINGS src/finite_time_ctrl/_version.py FTC_VERSION_LINE
     REGEX "^__version__")
string(REGEX MATCH "[0-9]+(\\.[0-9]+)*" FTC_VERSION "${FTC_VERSION_LINE}")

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

  # The engine's stages, laws, dynamics and loops, compiled once into
  # libfinite_time_ctrl: the Python module links it, and so does a C++
  # program through the public header include/finite_time_ctrl/ and the
  # CMake package installed beside it (finite_time_ctrl.cmake_dir).
  add_library(
    ftc_engine SHARED
    src/engine/actuators.cpp
    src/engine/control_loop.cpp
    src/engine/dissipation.cpp
    src/engine/disturbances.cpp
    src/engine/dynamics.cpp
    src/engine/estimators.cpp
    src/engine/exponential.cpp
    src/engine/kernels.cpp
    src/engine/laws.cpp
    src/engine/loop.cpp
    src/engine/member.cpp
    src/engine/parameters.cpp
    src/engine/rollout.cpp
    src/engine/sampled.cpp
    src/engine/sensors.cpp)
  # No -march=native, here or in a program built against the library: it
  # must keep the wheel's baseline x86-64 flags, or Eigen's alignment
  # differs from libpinocchio's.
  target_include_directories(
    ftc_engine
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
           $<INSTALL_INTERFACE:finite_time_ctrl/include>
    PRIVATE src/engine)
  target_link_libraries(ftc_engine PUBLIC pinocchio::pinocchio_default
                        PRIVATE ${CMAKE_DL_LIBS})
  set_target_properties(
    ftc_engine
    PROPERTIES OUTPUT_NAME finite_time_ctrl
               EXPORT_NAME control_loop
               POSITION_INDEPENDENT_CODE ON
               # libpinocchio and Boost from the runtime environment's pin
               # wheel (site-packages/cmeel.prefix/lib), never the build's.
               INSTALL_RPATH "$ORIGIN/../../cmeel.prefix/lib"
               BUILD_WITH_INSTALL_RPATH ON)

  nanobind_add_module(
    _core NOMINSIZE
    src/engine/module.cpp
    src/engine/compiled.cpp)
  target_compile_definitions(
    _core PRIVATE FTC_PINOCCHIO_VERSION="${FTC_PIN_VERSION}")
  target_link_libraries(
    _core PRIVATE ftc_engine pinocchio::pinocchio_default
                  Boost::${FTC_BOOST_PYTHON} ${CMAKE_DL_LIBS})
  set_target_properties(
    _core PROPERTIES INSTALL_RPATH "$ORIGIN/../lib;$ORIGIN/../../cmeel.prefix/lib"
                     BUILD_WITH_INSTALL_RPATH ON)
  install(TARGETS _core LIBRARY DESTINATION finite_time_ctrl/engine)
  install(
    TARGETS ftc_engine
    EXPORT finite_time_ctrl_targets
    LIBRARY DESTINATION finite_time_ctrl/lib)
  install(DIRECTORY include/finite_time_ctrl
          DESTINATION finite_time_ctrl/include)
  install(
    EXPORT finite_time_ctrl_targets
    NAMESPACE finite_time_ctrl::
    FILE finite_time_ctrlTargets.cmake
    DESTINATION finite_time_ctrl/lib/cmake/finite_time_ctrl)
  include(CMakePackageConfigHelpers)
  configure_file(cmake/finite_time_ctrlConfig.cmake.in
                 finite_time_ctrlConfig.cmake @ONLY)
  write_basic_package_version_file(
    finite_time_ctrlConfigVersion.cmake
    VERSION ${FTC_VERSION}
    COMPATIBILITY ExactVersion)
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/finite_time_ctrlConfig.cmake"
                "${CMAKE_CURRENT_BINARY_DIR}/finite_time_ctrlConfigVersion.cmake"
          DESTINATION finite_time_ctrl/lib/cmake/finite_time_ctrl)
  set(FTC_ENGINE_BUILT True)
else()
  message(WARNING "finite_time_ctrl: the compiled engine is skipped: ${FTC_ENGINE_REASON}")
  set(FTC_ENGINE_BUILT False)
endif()

configure_file(src/engine/_build_info.py.in _build_info.py @ONLY)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/_build_info.py"
        DESTINATION finite_time_ctrl/engine)
