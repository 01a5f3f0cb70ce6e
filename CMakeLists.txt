cmake_minimum_required(VERSION 3.25)
project(lfo VERSION 0.2.0
        DESCRIPTION "Low-frequency oscillations of vibrated granular columns: EDMD simulator and continuum models"
        LANGUAGES C CXX)   # C: FindHDF5 and SUNDIALS probe with C

# ---------------------------------------------------------------------------------------------
# Build settings
# ---------------------------------------------------------------------------------------------
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type (Release by default)" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# CI sets CI=true: warnings become errors there.
if("$ENV{CI}" STREQUAL "true")
  set(_lfo_werror_default ON)
else()
  set(_lfo_werror_default OFF)
endif()
option(LFO_WERROR "Treat compiler warnings as errors" ${_lfo_werror_default})
option(LFO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LFO_CHECK_INVARIANTS "Check engine invariants (overlap, box) at every event (slow)" OFF)
option(LFO_BUILD_TESTS "Build the GoogleTest suites" ON)
option(LFO_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(LFO_BUILD_TOOLS "Build lfo-sim and lfo-model" ON)
option(LFO_BUILD_PYTHON "Build the Python module (import lfo) when pybind11 and the Python headers are present" ON)
option(LFO_IPO "Link-time optimisation of the engine and the programs that run it (not with sanitizers)" ON)

# Link-time optimisation lets the event loop inline across the engine's files (src/engine/):
# callgrind 5904 -> 5838 instructions per collision at N = 1000, 6394 -> 6325 at N = 32000, bits
# unchanged (docs/performance.md). The libraries keep fat objects, so that a consumer without LTO
# (tests, find_package(lfo), lfo.pc) links them as before.
include(CheckIPOSupported)
check_ipo_supported(RESULT _lfo_ipo_supported OUTPUT _lfo_ipo_output LANGUAGES CXX)
set(LFO_USE_IPO OFF)
if(LFO_IPO AND _lfo_ipo_supported AND NOT LFO_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(LFO_USE_IPO ON)
endif()
if(LFO_USE_IPO)
  # GCC's linker plugin optimises every link that meets the libraries' LTO sections, and GCC 12
  # then warns falsely on libstdc++'s string copies (char_traits.h memcpy "reading 81 bytes from a
  # region of size 16", "bound … exceeds maximum object size"): quiet at link time only; the
  # compile-time warnings stay on.
  add_link_options(-Wno-stringop-overread -Wno-stringop-overflow)
endif()
# lfo_enable_ipo(TARGET [LIBRARY]): LTO for one target (a library also keeps fat objects).
function(lfo_enable_ipo target)
  if(LFO_USE_IPO)
    set_property(TARGET ${target} PROPERTY INTERPROCEDURAL_OPTIMIZATION ON)
    if(ARGC GREATER 1)
      target_compile_options(${target} PRIVATE -ffat-lto-objects)
    endif()
  endif()
endfunction()

# The version string has one home, project(VERSION): every target that prints or writes it gets it.
add_library(lfo_version INTERFACE)
target_compile_definitions(lfo_version INTERFACE LFO_VERSION="${PROJECT_VERSION}")

add_library(lfo_warnings INTERFACE)
target_compile_options(lfo_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion $<$<BOOL:${LFO_WERROR}>:-Werror>)
if(LFO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---------------------------------------------------------------------------------------------
# Dependencies: all from Debian's packages (.ci/install-deps.sh installs them), none vendored.
# ---------------------------------------------------------------------------------------------
find_package(tomlplusplus 3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 2 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(SUNDIALS 6 REQUIRED)
find_package(GSL 2 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)           # headers only: Boost.Odeint
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET GLOBAL fftw3)   # Debian's FFTW has no CMake config
find_package(Threads REQUIRED)

# ---------------------------------------------------------------------------------------------
# Components
# ---------------------------------------------------------------------------------------------
include(GNUInstallDirs)
add_subdirectory(libbase)
add_subdirectory(libmodel)
add_subdirectory(libsim)
add_subdirectory(librun)
if(LFO_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
set(LFO_PYTHON_BUILT OFF)
if(LFO_BUILD_PYTHON AND NOT LFO_SANITIZE)   # a sanitizer build would need its runtime preloaded into python
  add_subdirectory(python)
endif()
if(LFO_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(LFO_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# ---------------------------------------------------------------------------------------------
# Install: libraries, headers, tools, data and a CMake package (find_package(lfo) -> lfo::model, lfo::sim, lfo::run)
# ---------------------------------------------------------------------------------------------
include(CMakePackageConfigHelpers)
install(TARGETS lfo_base lfo_sim lfo_model lfo_run lfo_warnings EXPORT lfoTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY libbase/include/ libsim/include/ libmodel/include/ librun/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY data/configs DESTINATION ${CMAKE_INSTALL_DATADIR}/lfo)
# For cluster users (docs/sweeps.md): the array job, and the Python readers the docs' snippets use.
install(FILES data/slurm/sweep-array.sbatch DESTINATION ${CMAKE_INSTALL_DATADIR}/lfo/slurm
        PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
install(FILES data/studies/lfo_results.py DESTINATION ${CMAKE_INSTALL_DATADIR}/lfo/python)
install(EXPORT lfoTargets NAMESPACE lfo:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lfo)
configure_package_config_file(cmake/lfoConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/lfoConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lfo)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lfoConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lfoConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/lfoConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lfo)
# pkg-config (lfo.pc): lfo::run, lfo::sim and lfo::model for codes that do not use CMake. lfo's
# libraries are static, so their dependencies are listed in Libs, as -L/-l pairs of the libraries
# this build found (HDF5: Debian ships a serial and an MPI flavour; lfo.pc names the one lfo was
# built with), and Cflags carries HDF5's headers (lfo/base/h5.hpp includes hdf5.h). The prefix is
# the .pc file's own place, so a copied prefix works as well as `cmake --install --prefix P`.
# lfo_pc_libs(OUT LIB...): a library file as "-L<dir> -l<name>", a name or flag as it is.
function(lfo_pc_libs out)
  set(r "")
  foreach(l ${ARGN})
    get_filename_component(n "${l}" NAME)
    if(n MATCHES "^lib(pthread|dl)\\.a$")
      string(APPEND r " -l${CMAKE_MATCH_1}")
    elseif(IS_ABSOLUTE "${l}" AND n MATCHES "^lib(.+)\\.(so|a)(\\.[0-9.]+)?$")
      get_filename_component(d "${l}" DIRECTORY)
      string(APPEND r " -L${d} -l${CMAKE_MATCH_1}")
    elseif(IS_ABSOLUTE "${l}")
      string(APPEND r " ${l}")
    elseif(l MATCHES "^-")
      string(APPEND r " ${l}")
    else()
      string(APPEND r " -l${l}")
    endif()
  endforeach()
  set(${out} "${r}" PARENT_SCOPE)
endfunction()
get_target_property(_lfo_toml_lib tomlplusplus::tomlplusplus IMPORTED_LOCATION)
if(NOT _lfo_toml_lib)
  get_target_property(_lfo_toml_lib tomlplusplus::tomlplusplus IMPORTED_LOCATION_RELEASE)
endif()
set(_lfo_toml "")
if(_lfo_toml_lib)
  set(_lfo_toml ${_lfo_toml_lib})
endif()
lfo_pc_libs(_lfo_pc_deps ${_lfo_toml} ${HDF5_C_LIBRARIES} ${GSL_LIBRARIES} ${FFTW3_LINK_LIBRARIES})
set(_lfo_pc_cflags "")
foreach(_d ${HDF5_C_INCLUDE_DIRS})
  string(APPEND _lfo_pc_cflags " -I${_d}")
endforeach()
# Relative to the .pc file, so that `cmake --install --prefix P` gives a working file anywhere.
file(RELATIVE_PATH _lfo_pc_up /_p/${CMAKE_INSTALL_LIBDIR}/pkgconfig /_p)
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/lfo.pc CONTENT
"prefix=\${pcfiledir}/${_lfo_pc_up}
libdir=\${prefix}/${CMAKE_INSTALL_LIBDIR}
includedir=\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}

Name: lfo
Description: ${PROJECT_DESCRIPTION} (lfo::run studies, lfo::sim the simulator, lfo::model models and spectra)
Version: ${PROJECT_VERSION}
Cflags: -I\${includedir}${_lfo_pc_cflags} -std=c++20 -pthread
Libs: -L\${libdir} -llfo_run -llfo_sim -llfo_model -llfo_base $<TARGET_LINKER_FILE:SUNDIALS::cvode_shared> $<TARGET_LINKER_FILE:SUNDIALS::kinsol_shared> $<TARGET_LINKER_FILE:SUNDIALS::nvecserial_shared>${_lfo_pc_deps} -pthread
")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lfo.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
