find_package(benchmark REQUIRED)
add_executable(facetrack_bench bench_steps.cpp)
target_link_libraries(facetrack_bench PRIVATE facetrack_tracking_controller_core facetrack_quantizer_core benchmark::benchmark)
target_link_libraries(facetrack_bench PRIVATE facetrack_warnings)

add_executable(facetrack_bench_detectors bench_detectors.cpp)
target_link_libraries(facetrack_bench_detectors PRIVATE facetrack::camera_core)
target_link_libraries(facetrack_bench_detectors PRIVATE facetrack_warnings)

# bench/cpu's 640x480 test video, made from a fetched clip.
find_package(OpenCV REQUIRED COMPONENTS core imgproc videoio)
add_executable(facetrack_bench_video make_video.cpp)
target_link_libraries(facetrack_bench_video PRIVATE ${OpenCV_LIBS} facetrack_warnings)

# Rendered variants of the detection dev set (large and dim frames, turned heads) for
# bench/detect_quality.py.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_executable(facetrack_bench_devset_variants devset_variants.cpp)
target_link_libraries(facetrack_bench_devset_variants PRIVATE ${OpenCV_LIBS} yaml-cpp facetrack_warnings)
