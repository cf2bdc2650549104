# ARREST TrackBot controller for the mbed LPC1768 (mbed OS 6, mbed-tools + CMake + Ninja).
#
#   mbed-tools configure -m LPC1768 -t GCC_ARM -p <this dir> --mbed-os-path <MBED_PATH> -o <build>
#   cmake -S <this dir> -B <build> -G Ninja -DMBED_PATH=<MBED_PATH> \
#         [-DFETCHCONTENT_SOURCE_DIR_GREENTEA-CLIENT=<greentea-client checkout>]
#   cmake --build <build>
#
# MBED_PATH: an mbed-os checkout kept outside this repository (see ../README.md).
# libarrest's sources come from the repository's arrest.mk (its per-layer lists: core, cane,
# cast, firmware; never src/host/); the committed gain table of the prototype design
# (src/cast/gains_prototype.h, dt = 4 s: the only design the decision cycle accepts) is compiled
# in, so the build runs no host program.
#
# Options:
#   ARREST_PATTERN_HEADER  a header with a measured antenna pattern (arrest_pattern_angle_deg[],
#                          arrest_pattern_gain_db[]) to compile in instead of the model pattern

cmake_minimum_required(VERSION 3.19.0)

set(MBED_PATH "" CACHE PATH "mbed-os checkout (outside the repository)")
if(NOT MBED_PATH OR NOT EXISTS "${MBED_PATH}/tools/cmake/app.cmake")
    message(FATAL_ERROR "Set MBED_PATH to an mbed-os checkout (-DMBED_PATH=/path/to/mbed-os); "
                        "'${MBED_PATH}' has no tools/cmake/app.cmake")
endif()
# mbed-tools configure -o <build dir> writes mbed_config.cmake into the build directory
set(MBED_CONFIG_PATH ${CMAKE_CURRENT_BINARY_DIR} CACHE INTERNAL "")
if(NOT EXISTS "${MBED_CONFIG_PATH}/mbed_config.cmake")
    message(FATAL_ERROR "No ${MBED_CONFIG_PATH}/mbed_config.cmake: run first\n"
                        "  mbed-tools configure -m LPC1768 -t GCC_ARM"
                        " -p ${CMAKE_CURRENT_SOURCE_DIR}"
                        " --mbed-os-path ${MBED_PATH} -o ${CMAKE_CURRENT_BINARY_DIR}")
endif()

set(ARREST_PATTERN_HEADER "" CACHE FILEPATH "measured antenna pattern header (empty: model)")

set(APP_TARGET arrest-controller)

include(${MBED_PATH}/tools/cmake/app.cmake)

project(${APP_TARGET})

# mbed-os lives outside this source tree: give its build directory explicitly
add_subdirectory(${MBED_PATH} ${CMAKE_CURRENT_BINARY_DIR}/mbed-os)

# ---------------------------------------------------------------- libarrest

get_filename_component(ARREST_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../../.." ABSOLUTE)
find_program(ARREST_MAKE NAMES make gmake REQUIRED)

# The source list: arrest.mk's ARREST_SRC (core + cane + cast + firmware), printed by its
# arrest-print-src target.
execute_process(
    COMMAND ${ARREST_MAKE} -s --no-print-directory -f ${ARREST_ROOT}/arrest.mk arrest-print-src
    WORKING_DIRECTORY ${ARREST_ROOT}
    OUTPUT_VARIABLE ARREST_SRC_LIST
    RESULT_VARIABLE ARREST_SRC_RC
    OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT ARREST_SRC_RC EQUAL 0 OR ARREST_SRC_LIST STREQUAL "")
    message(FATAL_ERROR "could not read ARREST_SRC from ${ARREST_ROOT}/arrest.mk")
endif()
separate_arguments(ARREST_SRC UNIX_COMMAND "${ARREST_SRC_LIST}")
# re-read the list whenever arrest.mk changes
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${ARREST_ROOT}/arrest.mk)

# ---------------------------------------------------------------- the application

# The library's C sources are compiled as part of the executable: mbed-os is an INTERFACE
# library whose sources and CPU flags reach every target that links it, so a separate static
# library would compile mbed-os a second time.
add_executable(${APP_TARGET} main.cpp controller.c ${ARREST_SRC})
target_include_directories(${APP_TARGET} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${ARREST_ROOT}/include)
target_compile_definitions(${APP_TARGET} PRIVATE ARREST_GAINS_PROTOTYPE)
if(ARREST_PATTERN_HEADER)
    target_compile_definitions(${APP_TARGET}
        PRIVATE ARREST_CONTROLLER_PATTERN_HEADER="${ARREST_PATTERN_HEADER}")
endif()
target_link_libraries(${APP_TARGET} mbed-os mbed-events)

mbed_set_post_build(${APP_TARGET})

option(VERBOSE_BUILD "Have a verbose build process")
if(VERBOSE_BUILD)
    set(CMAKE_VERBOSE_MAKEFILE ON)
endif()
