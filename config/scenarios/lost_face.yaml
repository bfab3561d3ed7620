# The static person is hidden for 0.5 s at t = 3 s: the controller coasts (HOLD) and reacquires.
# With a longer occlusion (--set components.camera_face_detector.occlusion_duration=20) it
# searches, then stops.
extends: ../sim.yaml
robot: lost_face
duration: 30.0
components:
  camera_face_detector:
    occlusion_start: 3.0    # s
    occlusion_duration: 0.5 # s
