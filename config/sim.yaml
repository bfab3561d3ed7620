# facetrack deployment: the simulated robot. One file runs composed (facetrack run), one component
# per process (facetrack run --only NAME), or launched (facetrack launch). Units are SI unless a
# comment says px. Table I of the paper gives the defaults marked (Table I).

robot: sim_robot            # names every topic: facetrack/sim_robot/...
domain: 0                   # DDS domain id, 0..232
dds:
  profile: fastdds_loopback.xml   # relative to this file; loopback only
  participant_profile: facetrack
  discovery_wait: 0.5       # s listened to discovery before starting: a robot name another
                            # deployment on this domain publishes already is refused (exit 2)
  command_deadline: 0.5     # s, real time: a command topic quiet this long is reported by both ends
  liveliness_lease: 1.0     # s, real time: a command writer silent this long is reported lost
  shared_memory: true       # false: UDP only, so a packet capture (tshark) sees every sample
  interfaces: ""            # space-separated IPv4 addresses for the UDP transports ("": the profile's)
  secure: off               # DDS Security: on | strict (a key others can read is refused) | off
  keystore: ""              # relative to this file: what `facetrack keystore` made (secure on)
clock: lockstep             # lockstep (deterministic, faster than real time) | realtime
duration: 30.0              # s of run time
run_root: runs              # run folders go under here (relative to the working directory)
stall_timeout: 10.0         # s of wall time a lockstep component waits for input before failing

camera:                     # the one camera, shared by the detector and the controller
  width: 320                # px
  height: 240               # px
  fx: 294.0                 # px (Table I)
  fy: 312.0                 # px (Table I)
  cx: 160.0                 # px, principal point column
  cy: 120.0                 # px, principal point row
  face_width: 0.15          # m, F: the user's face width (Table I)
  calibration: ""           # an OpenCV calibration file (camera_matrix, image_width/height): it then
                            # sets fx, fy, cx, cy, width and height, which must be unset (null)

geometry:
  wheel_base: 0.40          # m, D (Table I)
  tilt_axis_height: 1.40    # m above the floor
  camera_offset: 0.05       # m, δy: tilt axis to optical centre along the camera's up axis
                            # (not in Table I; measure it on your robot)

components:
  camera_face_detector:
    source: sim             # sim: ideal pinhole projection of the simulated person | render: real
                            # photos drawn from the simulated poses | camera: a V4L2 webcam |
                            # video, image: files
    input: ""               # camera: device index or path ("" = "0") | video, image: the file(s)
    view: false             # a window with the overlay (needs a display; same as --view)
    record_video: ""        # write the overlay to this .avi (same as --record-video FILE)
    rate: 30.0              # Hz; also the lockstep step
    image_rate: 10.0        # Hz; camera_image, the frame with its overlay as JPEG (0: off); at most rate
    image_quality: 80       # camera_image's JPEG quality, 1..100
    pixel_noise: 0.0        # px, standard deviation of Gaussian noise on x_i, y_i, d_x
    seed: 1
    person:
      motion: static        # static | circle (the paper's scenario (19)) | waypoints
      waypoints: []         # waypoints only: rows [t s, x m, y m, z m], times increasing
      start: [0.2, 1.6, 1.5]  # m: x (left), y (height), z (ahead) in the world frame
      speed: 0.1            # m/s, circle only (10 cm/s in (19))
      turn_per_step: 0.0872664626  # rad per step, circle only (5° in (19))
      step_period: 1.0      # s per step of (19), circle only
    delay: 0.0              # s from capture to delivery (lockstep, rounded to whole frames)
    occlusion_start: -1.0   # s; the face is hidden from here for occlusion_duration (< 0: never)
    occlusion_duration: 0.0 # s
    detector:               # for the render, camera, video and image sources
      kind: blazeface       # a registered detector: blazeface | haar | lbp (config show lists them)
      data_dir: null        # models and photos (scripts/fetch-data); null: $FACETRACK_DATA or .cache/data
      model_front: face_detection_front_128x128_barracuda.onnx  # BlazeFace, in data_dir unless absolute
      model_back: face_detection_back_256x256_barracuda.onnx    # whole frames and tiles (better at
                            # small faces); "": the front model alone
      cascade: ""           # haar, lbp: a cascade file instead of the one opencv-data installs
      search:               # blazeface: the whole-frame search (search.h)
        min_face: 32.0      # px: the smallest face to find; a large frame is also searched in tiles
        roll_search: 35.0   # deg: a frame with no upright face is searched again turned each way
        one_view_score: 0.75  # a new track's second look believes a face from this score
        views_score: 0.7    # facetrack detect's four second looks, from this mean score
        min_score: 0.55     # from here up to those, a face only if the Haar cascade agrees
        max_candidates: 12  # second looks per frame at most
      tracker:
        redetect_every: 150 # frames between full-frame searches (5 s at 30 fps)
        flow: true          # optical flow carries the face between detections; false: the
                            # detector searches around it on every frame
        roi_scale: 2.5      # search region around the face, times its box
        stickiness: 0.15    # s a lost person is kept before another face may be picked
        first_pick: confident  # confident | largest | central
        min_confidence: 0.5
        process_noise: 2000.0  # px²/s³: white acceleration of the box filter
        measurement_noise: 2.0 # px per coordinate
        flow_face_width: 40.0  # px: larger faces are tracked on a scaled-down crop
        flow_max_error: 1.0    # px (at flow scale): median forward-backward error allowed
    render:                 # source render only; photos in detector.data_dir unless absolute
      background: messi5.jpg  # any size, resized to the frame
      background_crop: []   # px: one row [[x, y, w, h]] of the photo to use; []: all of it
      face: astronaut.png
      face_box_left_top_width: [178, 68, 94]  # px: the face in the face photo
      face_box_height: 114  # px
      facing: camera        # camera: the person looks at the robot | heading: turns away walking
      companion: ""         # a photo held beside the face (cat.jpg: a distractor); "": none
      companion_width: 0.25 # m
      companion_offset: 0.3 # m from the face's centre to the companion's, to the person's right
      face_hidden_from: -1.0   # s: the face is not drawn from here (< 0: never) ...
      face_hidden_until: -1.0  # s: ... to here; the companion still is
      noise: 0.0            # Gaussian pixel noise, std on the 0-255 scale
      blur: 0.0             # px, Gaussian blur sigma
      brightness: 1.0       # gain on every pixel (0.5: a dim room)

  tracking_controller:
    desired: [0.0, 0.0, 40.0]   # px, X_f = (x̄_i, ȳ_i, d̄_x) (Table I)
    rho: [0.1, 0.25, 0.05]      # (ρ_1, ρ_2, ρ_3) (Table I)
    beta: [4.0, 6.0, 4.0]       # (β_1, β_2, β_3) (Table I); ρβ = (0.4, 1.5, 0.2) 1/s
    velocity_source: zero       # zero: law (22) | estimate: law (11) with the online V_h
                                # estimate | truth: law (11) with the simulator's V_h
    si_threshold: 30.0          # px; below it the PID fallback takes over
    si_hysteresis: 20.0         # px; back to law (11) above si_threshold + si_hysteresis
    interpolate_capture_time: true  # model evaluated with the pose at the frame's capture time
    max_observation_age: 0.5        # s; real time: an observation captured longer ago is refused
    max_observation_lead: 0.1       # s; real time: one stamped further ahead (clock skew) is refused
    max_state_age: 0.25             # s; real time: with no RobotState for this long the pose is unknown:
                                    # zero command at once, DEGRADED, until a fresh one comes
    limits:
      v_max: 0.45               # m/s; at most quantizer wheel_speed_max - wheel_step
      w_max: 1.5                # rad/s
      w_t_max: 0.9              # rad/s; at most quantizer tilt_rate_max - tilt_step
      tilt_min: -0.6            # rad: the tilt mechanism's range; the driver holds it too, for every tilt
      tilt_max: 1.2             # rad
      accel: [1.0, 3.0, 3.0]    # m/s², rad/s², rad/s²: no command changes faster
    pid:                        # gains for (x_e -> w, y_e -> w_t, d_e -> v)
      kp: [0.00136, 0.00481, 0.00556]  # rad/s/px, rad/s/px, m/s/px: (20)'s rates at φ = 0
      ki: [0.0, 0.0, 0.0]       # per px·s
      kd: [0.0, 0.0, 0.0]       # per px/s
      integral_limit: 100.0     # px·s
    lost_face:
      hold_time: 1.0            # s coasting on the model after the face is lost (HOLD)
      search_time: 8.0          # s turning toward where it was last seen (SEARCH), then STOPPED
      search_w: 0.3             # rad/s
      search_w_t: 0.1           # rad/s
      search_deadband: 10.0     # px: SEARCH turns (tilts) only toward a face expected this far off
                                # centre (its last measurement carried on at its image velocity);
                                # a face lost near the centre is waited for
    estimator:                  # constant-velocity Kalman filter on the head's world position
      process_noise: 0.002      # m²/s³: a walker at near-constant velocity
      pixel_noise: 0.5          # px, measurement noise of x_i, y_i, d_x
      max_gap: 1.0              # s without a face before the filter restarts

  quantizer_robust_law:
    mode: none                  # none | round | robust: robust is rounding plus the robust law (18);
                                # plain rounding at Table I's steps leaves a steady error
    robust_condition: each_term # each_term: every term of (17) >= 0 | total: the paper's δf < 0 rule
    deadband: 0.0               # px; the robust law rests while every |error| is within it
                                # (0: never rests, and keeps a ±ε limit cycle at rest)
    wheel_step: 0.01            # m/s per step (Table I's ε_l = ε_r = 1 cm/s); a real base sets it
    tilt_step: 0.028            # rad/s per step (Table I's ε_t); a real tilt sets it
    wheel_speed_max: 0.5        # m/s per wheel
    tilt_rate_max: 1.0          # rad/s

  base_tilt_driver:
    base: sim                   # a registered base: sim (integrates the kinematics (1)) | create2
    tilt: sim                   # a registered tilt: sim | dynamixel; each has a section of its own below
    rate: 50.0                  # Hz, RobotState rate in real time
    command_timeout: 0.3        # s without a WheelCommand before the driver stops the robot
    reconnect_period: 0.5       # s between attempts to reopen a device that has gone
    max_wheel_accel: 4.0        # m/s² per wheel: no wheel speeds up faster, whatever it is sent
                                # (slowing down is never limited)
    max_tilt_accel: 10.0        # rad/s²: the tilt speeds up no faster, and brakes into a stop at it
    create2:                    # iRobot Create 2 Open Interface
      port: /dev/ttyUSB0
      baud: 115200
      full_mode: false          # Full disables the robot's own cliff and wheel-drop protection
      effective_steps: false    # ε = 28.5 mm/s (the speed controller's real steps) instead of 1 mm/s
    dynamixel:                  # X-series servo, Protocol 2.0, velocity mode
      port: /dev/ttyUSB1
      baud: 57600
      id: 1
      zero_offset: 3.14159265   # rad: Present Position 2048 is level
      watchdog_ms: 100          # Bus Watchdog: the servo stops by itself this long after the host
    sim:
      pose: [0.0, 0.0, 0.0]     # start z (m), x (m), θ (rad)
      tilt: 0.0                 # rad, start tilt φ

# The run's clock, disk and supervisor.
start_time: 0               # s since the Unix epoch: real-time runs end at start_time + duration in
                            # every process (0: when each process starts; launch sets it for its own)
record_cap: 1000            # MB a real-time run folder may hold: each CSV rotates at its share and
                            # keeps one older file, <topic>.csv.1 (0: no cap; lockstep never rotates)
launch:                     # the supervisor of facetrack launch
  restart: true             # restart a crashed process (real time only: a lockstep run fails instead)
  restart_delay: 0.1        # s before the first restart, doubled for each further crash in the window
  restart_delay_max: 1.0    # s, the longest backoff
  max_restarts: 5           # within restart_window; one more crash stops the deployment (exit 1)
  restart_window: 60.0      # s
  stop_timeout: 3.0         # s from SIGTERM to SIGKILL when stopping a process
  status_period: 5.0        # s between status lines, one per process (0: none)
  liveness_timeout: 2.0     # s a component's loop may not turn before its process is hung: reported,
                            # killed, restarted (the driver's deadline: its command_timeout + 0.4 s)
  groups: ""                # processes: space-separated groups of comma-separated components, e.g.
                            # "camera_face_detector,tracking_controller quantizer_robust_law,base_tilt_driver"
                            # ("": one process per component)

bridge:                     # facetrack bridge: Foxglove's WebSocket protocol and the live page
  enabled: false            # facetrack launch starts the bridge as its own process
  address: 127.0.0.1        # the interface it listens on; any but loopback needs expose: true
  expose: false             # true: allow another address (anyone who reaches it sees every topic;
                            # docs/deployment.md)
  port: 8765                # TCP port of the WebSocket and the page (0: any free one, printed)
  page: true                # serve the live page at http://ADDRESS:PORT/
  queue: 4                  # messages per subscription a slow client may have waiting; oldest go first
  client_buffer: 1.0        # MB written to a client's socket and not yet sent, before its queues hold
  max_message: 1.0          # MB: a client frame above this disconnects it
  max_clients: 8            # connections at once; one more is refused
  rate: 10.0                # Hz: how often each pipeline topic reaches the bridge (the newest sample,
                            # from a tap in its writer's process, off the control path)
  origins: https://app.foxglove.dev  # web origins that may connect besides the live page
