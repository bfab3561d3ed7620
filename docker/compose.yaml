# The multi-process deployment: one container per component, one config.
# Fast DDS shared memory between containers needs a shared IPC namespace (ipc: host); host
# networking keeps the loopback-only profile working. Build from the repository root:
#   docker compose -f docker/compose.yaml up --build
x-component: &component
  build:
    context: ..
    dockerfile: docker/Dockerfile
  image: facetrack:latest
  network_mode: host
  ipc: host
  volumes:
    - ../runs:/opt/facetrack/runs

services:
  base_tilt_driver:
    <<: *component
    command: ["run", "config/sim.yaml", "--only", "base_tilt_driver", "--run-dir", "runs/compose"]
  quantizer_robust_law:
    <<: *component
    command: ["run", "config/sim.yaml", "--only", "quantizer_robust_law", "--run-dir", "runs/compose"]
  tracking_controller:
    <<: *component
    command: ["run", "config/sim.yaml", "--only", "tracking_controller", "--run-dir", "runs/compose"]
  camera_face_detector:
    <<: *component
    command: ["run", "config/sim.yaml", "--only", "camera_face_detector", "--run-dir", "runs/compose"]
