cmake_minimum_required(VERSION 3.18)
project(dexter_interfaces)

# Works in two settings:
#  * colcon on a real ROS 2 Jazzy install (nothing special happens below);
#  * plain CMake against a Python venv that holds the ROS 2 Jazzy PyPI wheels:
#      cmake -S dexter_interfaces -B build/dexter_interfaces \
#        -DCMAKE_PREFIX_PATH=$PWD/.venv -DCMAKE_INSTALL_PREFIX=$PWD/.venv \
#        -DPython3_EXECUTABLE=$PWD/.venv/bin/python
#      cmake --build build/dexter_interfaces -j2 && cmake --install build/dexter_interfaces

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(trajectory_msgs REQUIRED)
find_package(action_msgs REQUIRED)

# Every msg/*.msg, srv/*.srv and action/*.action file (re-globbed at build time when one is added or removed).
file(GLOB msg_files RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/msg/*.msg")
file(GLOB srv_files RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/srv/*.srv")
file(GLOB action_files RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/action/*.action")
list(SORT msg_files)
list(SORT srv_files)
list(SORT action_files)

rosidl_generate_interfaces(${PROJECT_NAME}
  ${msg_files}
  ${srv_files}
  ${action_files}
  DEPENDENCIES builtin_interfaces geometry_msgs trajectory_msgs action_msgs
)

# The PyPI wheels' CMake exports (e.g. <pkg>__rosidl_generator_py) carry the include
# directories of the machine that built them (/opt/python/cp311-cp311/include/python3.11 and
# .../site-packages/numpy/_core/include). CMake refuses imported targets with non-existent
# include paths at generate time, so replace every such entry by this Python's own
# directories. On a real ROS install (colcon) every path exists and nothing is changed.
option(DEXTER_FIX_IMPORTED_INCLUDES
  "Rewrite non-existent Python/NumPy include dirs of imported targets (ROS PyPI wheels)" ON)
if(DEXTER_FIX_IMPORTED_INCLUDES)
  get_property(_dexter_imported DIRECTORY PROPERTY IMPORTED_TARGETS)
  foreach(_tgt IN LISTS _dexter_imported)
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
      if(NOT Python3_INCLUDE_DIRS OR NOT Python3_NumPy_INCLUDE_DIRS)
        find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
      endif()
      if(_inc MATCHES "numpy")
        list(APPEND _new_incs ${Python3_NumPy_INCLUDE_DIRS})
      elseif(_inc MATCHES "python[0-9]")
        list(APPEND _new_incs ${Python3_INCLUDE_DIRS})
      else()
        message(STATUS "dexter_interfaces: dropping missing include dir ${_inc} of ${_tgt}")
      endif()
      set(_changed TRUE)
    endforeach()
    if(_changed)
      list(REMOVE_DUPLICATES _new_incs)
      set_target_properties(${_tgt} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_new_incs}")
    endif()
  endforeach()
endif()

ament_export_dependencies(rosidl_default_runtime)
ament_package()
