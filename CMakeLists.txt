cmake_minimum_required(VERSION 3.18)
project(cavein LANGUAGES CXX)

# The lammps wheel's own CMake package config is broken (its prefix resolves to
# site-packages), so the header folders are asked from the build Python without
# importing lammps (importing it would need libmpi on the loader path).
find_package(Python REQUIRED COMPONENTS Interpreter)
execute_process(
  COMMAND "${Python_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/plugin/find_headers.py"
  OUTPUT_VARIABLE CAVEIN_HEADER_DIRS
  RESULT_VARIABLE CAVEIN_HEADER_RC
  OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT CAVEIN_HEADER_RC EQUAL 0)
  message(FATAL_ERROR "could not locate the LAMMPS and MPI headers: ${CAVEIN_HEADER_DIRS}")
endif()
message(STATUS "LAMMPS/MPI headers: ${CAVEIN_HEADER_DIRS}")

add_subdirectory(plugin)

# The decks travel inside the package so that an installed cavein finds them.
install(DIRECTORY lammps_inputs/ DESTINATION cavein/coupling/lammps_inputs)
