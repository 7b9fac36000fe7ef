cmake_minimum_required(VERSION 3.18)
project(legmotion VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(LEGMOTION_BUILD_PYTHON "Build the nanobind extension" ON)
option(LEGMOTION_BUILD_TESTS "Build the C++ tests (GoogleTest)" OFF)
option(LEGMOTION_BUILD_BENCH "Build the C++ benchmarks" OFF)

# Dependencies come from PyPI cmeel wheels (shared/BUILDING.md): put their prefix on the path.
find_package(Python 3.9 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(COMMAND "${Python_EXECUTABLE}" -m cmeel cmake
                OUTPUT_VARIABLE CMEEL_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE cmeel_rc ERROR_QUIET)
if(cmeel_rc EQUAL 0 AND CMEEL_PREFIX)
  list(APPEND CMAKE_PREFIX_PATH "${CMEEL_PREFIX}")
endif()
set(Boost_NO_WARN_NEW_VERSIONS ON)

find_package(Eigen3 REQUIRED)
find_package(pinocchio REQUIRED)
find_package(eiquadprog REQUIRED)
find_package(proxsuite QUIET)

# ---- core library: one .cpp per concept; only src/model/robot_model.cpp and
# src/model/whole_body.cpp include Pinocchio.
file(GLOB_RECURSE LEGMOTION_SOURCES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/src/*.cpp")
add_library(legmotion STATIC ${LEGMOTION_SOURCES})
add_library(legmotion::legmotion ALIAS legmotion)
target_include_directories(legmotion PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(legmotion PUBLIC Eigen3::Eigen PRIVATE pinocchio::pinocchio eiquadprog::eiquadprog)
target_compile_options(legmotion PRIVATE -Wall -Wextra)
# No OpenMP threads in the control cycle (Pinocchio's target brings -fopenmp).
target_compile_definitions(legmotion PUBLIC EIGEN_MPL2_ONLY PRIVATE EIGEN_DONT_PARALLELIZE)

# ---- Python extension
if(LEGMOTION_BUILD_PYTHON)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                  OUTPUT_VARIABLE nanobind_ROOT OUTPUT_STRIP_TRAILING_WHITESPACE)
  find_package(nanobind CONFIG REQUIRED)
  file(GLOB LEGMOTION_BINDINGS CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/python/src/*.cpp")
  nanobind_add_module(_core NB_STATIC ${LEGMOTION_BINDINGS})
  target_link_libraries(_core PRIVATE legmotion)
  # The cmeel libraries live beside the package in site-packages (shared/BUILDING.md).
  set_target_properties(_core PROPERTIES INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib")
  install(TARGETS _core LIBRARY DESTINATION legmotion)
  # Type stubs of the extension (nanobind's stubgen, run on the built module), shipped in the
  # wheel beside it; python/legmotion/py.typed marks the package as typed.
  # cmake/stub_keywords.py then types the keyword constructors (one keyword per settable field).
  nanobind_add_stub(_core_stub MODULE _core OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/_core.pyi"
                    PYTHON_PATH $<TARGET_FILE_DIR:_core> DEPENDS _core)
  set(LEGMOTION_STUB "${CMAKE_CURRENT_BINARY_DIR}/stubs/_core.pyi")
  add_custom_command(OUTPUT "${LEGMOTION_STUB}"
    COMMAND "${CMAKE_COMMAND}" -E make_directory "${CMAKE_CURRENT_BINARY_DIR}/stubs"
    COMMAND "${Python_EXECUTABLE}" "${PROJECT_SOURCE_DIR}/cmake/stub_keywords.py"
            "${CMAKE_CURRENT_BINARY_DIR}/_core.pyi" "${LEGMOTION_STUB}"
    DEPENDS _core_stub "${CMAKE_CURRENT_BINARY_DIR}/_core.pyi" "${PROJECT_SOURCE_DIR}/cmake/stub_keywords.py")
  add_custom_target(_core_stub_keywords ALL DEPENDS "${LEGMOTION_STUB}")
  install(FILES "${LEGMOTION_STUB}" DESTINATION legmotion)
endif()

# ---- tests: every tests/cpp/<area>/test_<stem>.cpp is one executable
if(LEGMOTION_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB_RECURSE LEGMOTION_TESTS CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/tests/cpp/test_*.cpp")
  foreach(test_src ${LEGMOTION_TESTS})
    get_filename_component(test_name ${test_src} NAME_WE)
    add_executable(${test_name} ${test_src})
    target_include_directories(${test_name} PRIVATE "${PROJECT_SOURCE_DIR}/tests/cpp")
    target_link_libraries(${test_name} PRIVATE legmotion eiquadprog::eiquadprog GTest::gtest GTest::gtest_main)
    target_compile_definitions(${test_name} PRIVATE
      LEGMOTION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_test(NAME ${test_name} COMMAND ${test_name})
  endforeach()
endif()

if(LEGMOTION_BUILD_BENCH)
  file(GLOB LEGMOTION_BENCHES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/bench/*.cpp")
  foreach(bench_src ${LEGMOTION_BENCHES})
    get_filename_component(bench_name ${bench_src} NAME_WE)
    add_executable(${bench_name} ${bench_src})
    target_include_directories(${bench_name} PRIVATE "${PROJECT_SOURCE_DIR}/tests/cpp")
    target_compile_definitions(${bench_name} PRIVATE LEGMOTION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_link_libraries(${bench_name} PRIVATE legmotion eiquadprog::eiquadprog)
    if(proxsuite_FOUND)
      target_link_libraries(${bench_name} PRIVATE proxsuite::proxsuite)
      target_compile_definitions(${bench_name} PRIVATE LEGMOTION_HAVE_PROXSUITE)
    endif()
  endforeach()
endif()

# ---- C++ package: find_package(legmotion) gives legmotion::legmotion
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
if(NOT SKBUILD)
  install(TARGETS legmotion EXPORT legmotionTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/legmotion DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT legmotionTargets NAMESPACE legmotion:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/legmotion)
  configure_package_config_file(cmake/legmotionConfig.cmake.in
    "${PROJECT_BINARY_DIR}/legmotionConfig.cmake"
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/legmotion)
  write_basic_package_version_file("${PROJECT_BINARY_DIR}/legmotionConfigVersion.cmake"
    COMPATIBILITY SameMajorVersion)
  install(FILES "${PROJECT_BINARY_DIR}/legmotionConfig.cmake"
                "${PROJECT_BINARY_DIR}/legmotionConfigVersion.cmake"
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/legmotion)
endif()

if(SKBUILD)
  # Bundled robot models travel with the Python package.
  install(DIRECTORY models/ DESTINATION legmotion/models)
endif()
