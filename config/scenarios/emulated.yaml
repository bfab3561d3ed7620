# The hardware path without hardware: the create2 and dynamixel backends against the emulators
# (start them first: facetrack emulate create2 & facetrack emulate dynamixel &). The camera is the
# sim source; the static person; ε comes from the devices (1 mm/s wheels, 0.02398 rad/s tilt).
extends: ../sim.yaml
robot: emulated
clock: realtime
duration: 30.0
geometry:
  wheel_base: 0.235           # m, the Create 2's
components:
  quantizer_robust_law:
    mode: robust
    wheel_step: null          # set by the devices
    tilt_step: null
  base_tilt_driver:
    base: create2
    tilt: dynamixel
    create2:
      port: /tmp/facetrack-create2
    dynamixel:
      port: /tmp/facetrack-dynamixel
