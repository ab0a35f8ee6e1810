# Repairs the include paths that the ROS 2 PyPI wheels bake into their exported CMake targets.
#
# Every `<pkg>::<pkg>__rosidl_generator_py` target exported by the wheels (std_msgs, builtin_interfaces,
# ...) carries INTERFACE_INCLUDE_DIRECTORIES of the machine the wheels were built on:
#   /opt/python/cp311-cp311/include/python3.11
#   /opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include
# An interface package that depends on std_msgs links its own __rosidl_generator_py library to that
# target, and CMake refuses to generate ("Imported target ... includes non-existent path").
#
# Use: cmake ... -DCMAKE_PROJECT_INCLUDE=<this file> -DPython3_EXECUTABLE=<venv>/bin/python3
# (done by tools/build_interfaces.sh). The package's own CMakeLists.txt is not touched, so it builds
# unchanged with colcon in a real ROS 2 install, where this file is simply not used.
#
# How: CMAKE_PROJECT_INCLUDE runs right after project(), before any find_package(), so the fix is
# deferred to the end of the top-level directory. By then every find_package() has created its imported
# targets, and include directories are only checked later, at generate time. The deferred call walks the
# IMPORTED_TARGETS of every directory and replaces each include entry that does not exist with the real
# Python include dir (sysconfig.get_paths()['include']) or numpy.get_include(). Entries that exist, and
# generator expressions, are left alone; a missing entry that is neither is reported and kept, so a
# genuinely broken install still fails loudly.

include_guard(GLOBAL)

if(Python3_EXECUTABLE)
  set(_rwif_python "${Python3_EXECUTABLE}")
else()
  find_program(_rwif_python NAMES python3 python REQUIRED)
endif()

execute_process(
  COMMAND "${_rwif_python}" -c
    "import sysconfig, numpy; print(sysconfig.get_paths()['include']); print(numpy.get_include())"
  OUTPUT_VARIABLE _rwif_out
  ERROR_VARIABLE _rwif_err
  RESULT_VARIABLE _rwif_rc
  OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT _rwif_rc EQUAL 0)
  message(FATAL_ERROR "rosidl_wheel_include_fix: '${_rwif_python}' cannot report its Python and numpy "
    "include dirs: ${_rwif_err}")
endif()
string(REPLACE "\n" ";" _rwif_out "${_rwif_out}")
list(GET _rwif_out 0 RWIF_PYTHON_INCLUDE_DIR)
list(GET _rwif_out 1 RWIF_NUMPY_INCLUDE_DIR)
foreach(_rwif_dir IN ITEMS "${RWIF_PYTHON_INCLUDE_DIR}" "${RWIF_NUMPY_INCLUDE_DIR}")
  if(NOT IS_DIRECTORY "${_rwif_dir}")
    message(FATAL_ERROR "rosidl_wheel_include_fix: include dir '${_rwif_dir}' reported by "
      "'${_rwif_python}' does not exist (Python headers not installed?)")
  endif()
endforeach()
unset(_rwif_out)
unset(_rwif_err)
unset(_rwif_rc)

# Rewrite the missing include entries of the imported targets of directory `dir` and its subdirectories.
function(_rwif_fix_directory dir)
  get_property(_targets DIRECTORY "${dir}" PROPERTY IMPORTED_TARGETS)
  foreach(_target IN LISTS _targets)
    get_target_property(_includes "${_target}" INTERFACE_INCLUDE_DIRECTORIES)
    if(NOT _includes)
      continue()
    endif()
    set(_fixed "")
    set(_changed FALSE)
    foreach(_inc IN LISTS _includes)
      if(_inc MATCHES "\\$<" OR EXISTS "${_inc}")
        list(APPEND _fixed "${_inc}")
      elseif(_inc MATCHES "numpy")
        list(APPEND _fixed "${RWIF_NUMPY_INCLUDE_DIR}")
        set(_changed TRUE)
      elseif(_inc MATCHES "/include/python[0-9.]+m?/?$")
        list(APPEND _fixed "${RWIF_PYTHON_INCLUDE_DIR}")
        set(_changed TRUE)
      else()
        message(WARNING "rosidl_wheel_include_fix: ${_target} includes non-existent '${_inc}', "
          "which is neither a Python nor a numpy include dir; left as is")
        list(APPEND _fixed "${_inc}")
      endif()
    endforeach()
    if(_changed)
      list(REMOVE_DUPLICATES _fixed)
      set_target_properties("${_target}" PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_fixed}")
      set_property(GLOBAL APPEND PROPERTY RWIF_FIXED_TARGETS "${_target}")
    endif()
  endforeach()
  get_property(_subdirs DIRECTORY "${dir}" PROPERTY SUBDIRECTORIES)
  foreach(_subdir IN LISTS _subdirs)
    _rwif_fix_directory("${_subdir}")
  endforeach()
endfunction()

function(_rwif_fix_all)
  _rwif_fix_directory("${CMAKE_SOURCE_DIR}")
  get_property(_fixed GLOBAL PROPERTY RWIF_FIXED_TARGETS)
  list(LENGTH _fixed _count)
  message(STATUS "rosidl_wheel_include_fix: include dirs of ${_count} imported targets set to "
    "${RWIF_PYTHON_INCLUDE_DIR} and ${RWIF_NUMPY_INCLUDE_DIR}")
endfunction()

cmake_language(DEFER DIRECTORY "${CMAKE_SOURCE_DIR}" CALL _rwif_fix_all)
