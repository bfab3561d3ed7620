find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio objdetect dnn video highgui)

add_library(facetrack_camera_core src/person.cpp src/source.cpp src/cascade.cpp src/blazeface.cpp src/tracker.cpp src/pipeline.cpp)
target_include_directories(facetrack_camera_core PUBLIC include)
target_include_directories(facetrack_camera_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(facetrack_camera_core PUBLIC facetrack_model opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio opencv_objdetect opencv_dnn opencv_video)
target_compile_options(facetrack_camera_core PRIVATE ${FACETRACK_WARNINGS})

add_library(facetrack_camera_face_detector src/node.cpp)
target_link_libraries(facetrack_camera_face_detector PUBLIC facetrack_camera_core facetrack_runtime opencv_highgui)
target_compile_options(facetrack_camera_face_detector PRIVATE ${FACETRACK_WARNINGS})
