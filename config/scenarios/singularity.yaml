# Drives the tilt toward the singular surface (9). The surface f_y = (y_i + S d_x) tan φ is only
# reachable at moderate tilts for a camera far from its tilt axis, so this robot carries its camera
# on a 0.5 m arm, and a person climbs stairs in front of it and comes back down. SI falls under
# si_threshold on the way up (PID_FALLBACK) and recovers on the way down (TRACKING).
extends: ../sim.yaml
robot: singular
duration: 40.0
geometry:
  tilt_axis_height: 1.0
  camera_offset: 0.5          # m, δy
components:
  camera_face_detector:
    person:
      motion: waypoints
      waypoints:              # [t s, x m, y m, z m]
        - [0.0, 0.0, 1.6, 1.5]
        - [5.0, 0.0, 1.6, 1.5]
        - [15.0, 0.0, 3.2, 1.5]
        - [20.0, 0.0, 3.2, 1.5]
        - [30.0, 0.0, 1.6, 1.5]
  tracking_controller:
    si_threshold: 150.0
    si_hysteresis: 40.0
