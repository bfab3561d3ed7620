# The multi-process deployment: one service per component, all from one image built once, one
# config. Host networking keeps the loopback profile working, and Fast DDS's shared memory between
# containers needs the host's IPC namespace. From the repository root (runs/ first, yours: an
# engine makes a missing one owned by root):
#   mkdir -p runs && FACETRACK_RUN=compose-$(date +%Y%m%d-%H%M%S) FACETRACK_UID=$(id -u) \
#     docker compose -f docker/compose.yaml up --build
# Each up writes runs/$FACETRACK_RUN; the last component to stop writes its summary.json.
# FACETRACK_DOMAIN (default 0) and FACETRACK_ROBOT (default sim_robot) choose the robot;
# FACETRACK_CONFIG (default config/sim.yaml) the config.
x-component: &component
  image: facetrack:${FACETRACK_TAG:-latest}
  network_mode: host
  ipc: host
  user: "${FACETRACK_UID:-1000}"
  volumes:
    - ../runs:/opt/facetrack/runs
  environment:
    FACETRACK_RUN: ${FACETRACK_RUN:?set FACETRACK_RUN to a new run folder name, e.g. compose-$(date +%s)}

services:
  # The one service that builds the image; the others start after it, from the same image.
  base_tilt_driver:
    <<: *component
    build:
      context: ..
      dockerfile: docker/Dockerfile
    command: ["run", "${FACETRACK_CONFIG:-config/sim.yaml}", "--only", "base_tilt_driver",
              "--run-dir", "runs/${FACETRACK_RUN}",
              "--set", "domain=${FACETRACK_DOMAIN:-0}", "--set", "robot=${FACETRACK_ROBOT:-sim_robot}"]
  quantizer_robust_law:
    <<: *component
    depends_on: [base_tilt_driver]
    command: ["run", "${FACETRACK_CONFIG:-config/sim.yaml}", "--only", "quantizer_robust_law",
              "--run-dir", "runs/${FACETRACK_RUN}",
              "--set", "domain=${FACETRACK_DOMAIN:-0}", "--set", "robot=${FACETRACK_ROBOT:-sim_robot}"]
  tracking_controller:
    <<: *component
    depends_on: [base_tilt_driver]
    command: ["run", "${FACETRACK_CONFIG:-config/sim.yaml}", "--only", "tracking_controller",
              "--run-dir", "runs/${FACETRACK_RUN}",
              "--set", "domain=${FACETRACK_DOMAIN:-0}", "--set", "robot=${FACETRACK_ROBOT:-sim_robot}"]
  camera_face_detector:
    <<: *component
    depends_on: [base_tilt_driver]
    command: ["run", "${FACETRACK_CONFIG:-config/sim.yaml}", "--only", "camera_face_detector",
              "--run-dir", "runs/${FACETRACK_RUN}",
              "--set", "domain=${FACETRACK_DOMAIN:-0}", "--set", "robot=${FACETRACK_ROBOT:-sim_robot}"]
