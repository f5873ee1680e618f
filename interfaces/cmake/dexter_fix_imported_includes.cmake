# dexter_fix_imported_includes(): make the imported targets of the ROS 2 PyPI wheels usable.
#
# Include this file from an interface package's CMakeLists.txt and call the function after
# rosidl_generate_interfaces(). Used by dexter_interfaces and by the interface copies in
# interfaces/ (tf2_msgs, control_msgs).
#
# The wheels' CMake exports (e.g. <pkg>__rosidl_generator_py) carry the include directories of
# the machine that built them (/opt/python/cp311-cp311/include/python3.11 and
# .../site-packages/numpy/_core/include). CMake refuses imported targets with non-existent
# include paths at generate time, so every such entry is replaced by this Python's own
# directories. On a real ROS install (colcon) every path exists and nothing is changed.
#
# The option DEXTER_FIX_IMPORTED_INCLUDES (default ON) turns the rewrite off.

option(DEXTER_FIX_IMPORTED_INCLUDES
  "Rewrite non-existent Python/NumPy include dirs of imported targets (ROS PyPI wheels)" ON)

function(dexter_fix_imported_includes)
  if(NOT DEXTER_FIX_IMPORTED_INCLUDES)
    return()
  endif()
  get_property(_imported DIRECTORY PROPERTY IMPORTED_TARGETS)
  foreach(_tgt IN LISTS _imported)
    get_target_property(_incs ${_tgt} INTERFACE_INCLUDE_DIRECTORIES)
    if(NOT _incs)
      continue()
    endif()
    set(_new_incs "")
    set(_changed FALSE)
    foreach(_inc IN LISTS _incs)
      if(_inc MATCHES "^\\$<" OR EXISTS "${_inc}")
        list(APPEND _new_incs "${_inc}")
        continue()
      endif()
      # Only looked up when a path is missing, so a real ROS install never needs NumPy here.
      if(NOT Python3_INCLUDE_DIRS OR NOT Python3_NumPy_INCLUDE_DIRS)
        find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
      endif()
      if(_inc MATCHES "numpy")
        list(APPEND _new_incs ${Python3_NumPy_INCLUDE_DIRS})
      elseif(_inc MATCHES "python[0-9]")
        list(APPEND _new_incs ${Python3_INCLUDE_DIRS})
      else()
        message(STATUS "${PROJECT_NAME}: dropping missing include dir ${_inc} of ${_tgt}")
      endif()
      set(_changed TRUE)
    endforeach()
    if(_changed)
      list(REMOVE_DUPLICATES _new_incs)
      set_target_properties(${_tgt} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_new_incs}")
    endif()
  endforeach()
endfunction()
