# The static person seen through a camera with 100 ms from capture to delivery. The controller
# evaluates the model with the pose at each frame's capture time
# (--set components.tracking_controller.interpolate_capture_time=false to compare).
extends: ../sim.yaml
robot: latency
duration: 30.0
components:
  camera_face_detector:
    delay: 0.1              # s
