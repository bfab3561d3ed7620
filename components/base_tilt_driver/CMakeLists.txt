# The driver's core, its backends, and their emulators. Backends and emulators register themselves
# from their own source file, so these libraries are always linked whole
# (facetrack::base_tilt_driver_core, facetrack::emulators), or the linker drops them. A new backend
# is its own files plus a line in each source list here.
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

# Device emulators on pseudo-terminals: tests, and `facetrack emulate` for users without a robot.
add_library(facetrack_emulators
  emulators/src/emulator.cpp emulators/src/pty.cpp
  emulators/src/create2_emulator.cpp
  emulators/src/dynamixel_emulator.cpp)
target_include_directories(facetrack_emulators PUBLIC emulators/include)
target_link_libraries(facetrack_emulators PUBLIC facetrack::base_tilt_driver_core Threads::Threads util)
target_link_libraries(facetrack_emulators PRIVATE facetrack_warnings)
add_library(facetrack::emulators INTERFACE IMPORTED GLOBAL)
target_link_libraries(facetrack::emulators INTERFACE "$<LINK_LIBRARY:WHOLE_ARCHIVE,facetrack_emulators>")
