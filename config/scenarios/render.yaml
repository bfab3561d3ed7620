# Image in the loop: every frame is rendered from the simulated poses (a stadium photo, and the
# astronaut's face as a billboard F wide at the head), and the real detector and tracker
# (BlazeFace) find the face in it. The photos and the model come from scripts/fetch-data
# ($FACETRACK_DATA). Try --set components.camera_face_detector.person.motion=circle.
extends: ../sim.yaml
robot: render
duration: 30.0
components:
  camera_face_detector:
    source: render
    detector:
      kind: blazeface
    render:
      background: messi5.jpg
      background_crop: [[0, 230, 200, 112]]   # px [x, y, w, h]: grass and boards, no faces
      facing: camera          # camera: the person looks at the robot | heading: turns away walking
      face: astronaut.png
      face_box_left_top_width: [178, 68, 94]  # px: the face in astronaut.png, labelled by hand
      face_box_height: 114
  quantizer_robust_law:
    mode: robust
