# The library's layers, lowest first. Each layer's headers are include/rcac/<layer>/ (core's also
# include/rcac/rcac.hpp) and include only their own layer's and lower layers' headers; each layer's
# CMake target (rcac::<layer>) links the layer below it.
#   core       updaters, regressors, deadzones, normalisations, protections, filters (Eigen only)
#   control    the per-axis loop block, the RCAC augmentation, the supervisor
#   autopilot  the PX4-style cascade, gyro check, mixer, adaptive autopilot (deployable, no heap)
#   sim        plant, sensors, wind, faults, vehicle changes, mission, simulation (host only)
#   analysis   the linearised rate loop and its margins (allocates; host only)
# Only core, control and autopilot are for a flight computer (benchmarks/embedded/ checks them).
set(RCAC_LAYERS core control autopilot sim analysis)

# rcac_stage_layer_includes(<dir> <result_var>)
# Gives every layer an include root of its own, <dir>/<layer>, holding that layer's headers only:
# <dir>/<layer>/rcac/<layer> is a symbolic link to the source folder include/rcac/<layer> (and
# <dir>/core/rcac/rcac.hpp one to include/rcac/rcac.hpp). A target that puts only the roots of its
# own and lower layers on the include path then cannot include a higher layer's header: the
# #include fails with "No such file", in the build tree as in the installed tree (where each layer
# is installed under include/rcac-<layer>/). The links point into the sources, so editing or adding
# a header needs no reconfigure. Sets <result_var> to ON when the links exist, OFF when the file
# system cannot make them (the caller then uses the one source root include/ for every layer).
get_filename_component(RCAC_LAYERS_SOURCE_DIR "${CMAKE_CURRENT_LIST_DIR}/../include/rcac" ABSOLUTE)
function(rcac_stage_layer_includes dir result_var)
  set(src "${RCAC_LAYERS_SOURCE_DIR}")
  set(ok ON)
  set(links)
  foreach(layer IN LISTS RCAC_LAYERS)
    list(APPEND links "${layer}|${dir}/${layer}/rcac/${layer}")
  endforeach()
  list(APPEND links "rcac.hpp|${dir}/core/rcac/rcac.hpp")
  foreach(pair IN LISTS links)
    string(REPLACE "|" ";" pair "${pair}")
    list(GET pair 0 target)
    list(GET pair 1 link)
    get_filename_component(parent "${link}" DIRECTORY)
    file(MAKE_DIRECTORY "${parent}")
    # Made again at every configure, so that the links follow a moved source tree.
    file(REMOVE "${link}")
    file(CREATE_LINK "${src}/${target}" "${link}" RESULT rc SYMBOLIC)
    if(NOT rc EQUAL 0)
      set(ok OFF)
    endif()
  endforeach()
  set(${result_var} ${ok} PARENT_SCOPE)
endfunction()
