# Config reading and schemas: no DDS, so every component's config can be unit-tested alone.
add_library(facetrack_config src/config_reader.cpp src/config_schema.cpp)
target_include_directories(facetrack_config PUBLIC include)
target_link_libraries(facetrack_config PUBLIC yaml-cpp Eigen3::Eigen)
target_link_libraries(facetrack_config PRIVATE facetrack_warnings)

# Run-folder CSV files read back by column name (runner, report, tests): no DDS.
add_library(facetrack_csv src/csv_table.cpp)
target_include_directories(facetrack_csv PUBLIC include)
target_link_libraries(facetrack_csv PRIVATE facetrack_warnings)

# The keystore of a secure deployment: files, making and checking, with OpenSSL; no DDS.
find_package(OpenSSL REQUIRED)
add_library(facetrack_security src/security.cpp)
target_include_directories(facetrack_security PUBLIC include)
target_link_libraries(facetrack_security PRIVATE OpenSSL::Crypto facetrack_warnings)

# The DDS runtime all components share: participant, QoS, topic table, ports, status, recording.
add_library(facetrack_runtime src/dds.cpp src/view_tap.cpp src/discovery.cpp src/topics.cpp src/log.cpp src/recorder.cpp src/component.cpp
            src/heartbeat.cpp)
target_include_directories(facetrack_runtime PUBLIC include)
target_link_libraries(facetrack_runtime PUBLIC facetrack_idl facetrack_config facetrack_security facetrack_csv spdlog::spdlog Threads::Threads)
target_link_libraries(facetrack_runtime PRIVATE facetrack_warnings tinyxml2::tinyxml2)
