find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio objdetect dnn video highgui)

# The camera's core. Detectors register themselves from their own source file, so the core is
# always linked whole (facetrack::camera_core), or the linker drops them.
add_library(facetrack_camera_core
  src/person.cpp src/source.cpp src/tracker.cpp src/pipeline.cpp src/detector.cpp src/camera_config.cpp
  src/cascade.cpp src/blazeface.cpp src/search.cpp)
target_include_directories(facetrack_camera_core PUBLIC include)
target_include_directories(facetrack_camera_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(facetrack_camera_core PUBLIC facetrack_model facetrack_config opencv_core opencv_imgproc
  opencv_imgcodecs opencv_videoio opencv_objdetect opencv_dnn opencv_video)
target_link_libraries(facetrack_camera_core PRIVATE facetrack_warnings)
add_library(facetrack::camera_core INTERFACE IMPORTED GLOBAL)
target_link_libraries(facetrack::camera_core INTERFACE "$<LINK_LIBRARY:WHOLE_ARCHIVE,facetrack_camera_core>")

add_library(facetrack_camera_face_detector src/node.cpp src/convert.cpp)
target_link_libraries(facetrack_camera_face_detector PUBLIC facetrack::camera_core facetrack_runtime opencv_highgui)
target_link_libraries(facetrack_camera_face_detector PRIVATE facetrack_warnings)
