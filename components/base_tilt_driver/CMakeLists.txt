# The driver's core and its backends. Backends register themselves from their own source file, so
# the core is always linked whole (facetrack::base_tilt_driver_core), or the linker drops them.
add_library(facetrack_base_tilt_driver_core
  src/hardware.cpp src/driver.cpp src/serial.cpp
  src/create2.cpp src/create2_base.cpp
  src/dynamixel.cpp src/dynamixel_tilt.cpp)
target_include_directories(facetrack_base_tilt_driver_core PUBLIC include)
target_link_libraries(facetrack_base_tilt_driver_core PUBLIC facetrack_model facetrack_config)
target_link_libraries(facetrack_base_tilt_driver_core PRIVATE facetrack_warnings)
add_library(facetrack::base_tilt_driver_core INTERFACE IMPORTED GLOBAL)
target_link_libraries(facetrack::base_tilt_driver_core INTERFACE
  "$<LINK_LIBRARY:WHOLE_ARCHIVE,facetrack_base_tilt_driver_core>")

add_library(facetrack_base_tilt_driver src/node.cpp src/convert.cpp)
target_link_libraries(facetrack_base_tilt_driver PUBLIC facetrack::base_tilt_driver_core facetrack_runtime)
target_link_libraries(facetrack_base_tilt_driver PRIVATE facetrack_warnings)
add_subdirectory(emulators)
