add_library(facetrack_model src/geometry.cpp src/image_model.cpp)
target_include_directories(facetrack_model PUBLIC include)
target_link_libraries(facetrack_model PUBLIC Eigen3::Eigen)
target_link_libraries(facetrack_model PRIVATE facetrack_warnings)
