# Device emulators on pseudo-terminals: tests, and `facetrack emulate` for users without a robot.
add_library(facetrack_emulators src/pty.cpp src/create2_emulator.cpp src/dynamixel_emulator.cpp)
target_include_directories(facetrack_emulators PUBLIC include)
target_link_libraries(facetrack_emulators PUBLIC facetrack::base_tilt_driver_core Threads::Threads util)
target_link_libraries(facetrack_emulators PRIVATE facetrack_warnings)
