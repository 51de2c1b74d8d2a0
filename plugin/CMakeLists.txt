# cavein's LAMMPS plugin: one shared object holding every cavein style.
add_library(caveinplugin MODULE
  caveinplugin.cpp
  fix_darcy_drag.cpp
  pair_linear_contactbond.cpp
  fix_contact_history.cpp
  fix_bond_contacts.cpp
  fix_evaporate_gate.cpp
  fix_sector_loads.cpp
  fix_near_wall.cpp
  fix_tunnel_wall.cpp
  fix_plane_wall.cpp
  wall_law.cpp
  disk_cell_overlap.cpp)

target_include_directories(caveinplugin PRIVATE ${CAVEIN_HEADER_DIRS})
# The wheel is built with 32-bit tags and 64-bit bigints.
target_compile_definitions(caveinplugin PRIVATE LAMMPS_SMALLBIG)
target_compile_features(caveinplugin PRIVATE cxx_std_17)
# LAMMPS opens plugins RTLD_GLOBAL: hidden symbols keep our classes from clashing with
# another plugin's, and only lammpsplugin_init plus the Python entry points are exported.
set_target_properties(caveinplugin PROPERTIES
  PREFIX ""
  OUTPUT_NAME "caveinplugin"
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
# Symbols of liblammps and libmpi resolve when LAMMPS loads the plugin: no link against them.
if(NOT APPLE)
  target_link_options(caveinplugin PRIVATE "-Wl,--allow-shlib-undefined")
endif()

install(TARGETS caveinplugin LIBRARY DESTINATION cavein/coupling/_plugin)
