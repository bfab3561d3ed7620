# The person walks the circle (19) with law (11) fed the online estimate of V_h (the paper's
# future work). Compare with --set components.tracking_controller.velocity_source=zero or truth.
extends: ../sim.yaml
robot: walking
duration: 72.0
components:
  camera_face_detector:
    person:
      motion: circle
  tracking_controller:
    velocity_source: estimate
