# The paper's Fig. 4: the person walks the circle (19); law (11) with the simulator's true V_h;
# no quantization. The errors should follow (20).
extends: ../sim.yaml
robot: fig4
duration: 72.0              # s: one lap of the 72-step circle
components:
  camera_face_detector:
    person:
      motion: circle
  tracking_controller:
    velocity_source: truth
  quantizer_robust_law:
    mode: none
