// The whole-frame face search on BlazeFace: where its two models look, and how a candidate becomes
// a face. Both `facetrack detect` and the camera participant use it through the detector registry.
//
// Inputs:  BGR frames of any size (px).
// Outputs: faces (px, with landmarks), each verified: found again on an upright crop of its own,
//          with landmarks that form a face.
//
// Passes, each in the models' own input sizes (128 front, 256 back):
// - the whole frame, front model and back model (the back one finds faces down to about 10 px of
//   its input, the front one only above about 30);
// - tiles: when the whole frame would shrink a face of min_face px below about 12 px of the back
//   model's input (a 40 px face in a 1920 px photo is 5 px there, and its box is coarse), the
//   frame is also searched in square tiles that take min_face to 16 px, overlapping by a quarter,
//   then in tiles twice as large, and so on up to the frame (a face a tile's edge cuts lies whole
//   in a tile of the next level);
// - rolled: when no upright pass finds a face, the whole frame turned by ±roll_search, for heads
//   rolled beyond what the models take (about 30°).
// A second look refines each candidate: a square crop of 2.2 times its box, turned by the roll its
// landmarks show, so the face is upright and about 58 px tall (42 wide) in the 128 px input.
// The box reported is that crop's (a whole-frame box of a small face is off by up to 1.7 times).
// Then the evidence: the mean score of that look and three more (closer, wider, the back model).
// A candidate with too little evidence, or whose landmarks do not form a face, is dropped; one in
// between is kept only if OpenCV's Haar cascade finds it too. (On the dev set, every non-face's
// mean was under 0.7, and most small real faces' over it.)
//
// The tracker takes the cheap part now and one second look on the next frame (coarse() and
// confirm()), so that no frame runs the network more than once in tracking. After a refused pick
// its cheap part uses both models (`thorough`): the front one may see only what was refused.
#pragma once

#include <memory>
#include <vector>

#include "facetrack/camera_face_detector/blazeface.h"
#include "facetrack/runtime/config_schema.h"

namespace facetrack::camera_face_detector {

struct SearchConfig {
  double min_face = 32.0;     // px: the smallest face a whole-frame search must find
  double roll_search = 35.0;  // deg: the turn of the rolled passes; 0: none
  // Evidence, the mean score of the second looks: a face at one_view_score (the tracker's one
  // look) or views_score (the whole search's four); down to min_score if the Haar cascade agrees.
  double one_view_score = 0.75;
  double views_score = 0.7;
  double min_score = 0.55;
  int max_candidates = 12;  // second looks per frame at most, best scores first
};

inline void declare(config::Fields& f, SearchConfig& c) {
  f.field("min_face", c.min_face, "px", config::in_range(8.0, 400.0),
          "the smallest face a whole-frame search must find (a large frame is also searched in tiles)");
  f.field("roll_search", c.roll_search, "deg", config::in_range(0.0, 60.0),
          "frames with no upright face are searched again turned by this much each way (0: never)");
  f.field("one_view_score", c.one_view_score, "", config::in_range(0.0, 1.0),
          "a new track's one second look believes a face from this score");
  f.field("views_score", c.views_score, "", config::in_range(0.0, 1.0),
          "the whole search's four second looks believe a face from this mean score");
  f.field("min_score", c.min_score, "", config::in_range(0.0, 1.0),
          "from this score up to those, a face only if the Haar cascade agrees");
  f.field("max_candidates", c.max_candidates, "", config::in_range(1, 100), "second looks per frame at most");
}

class FaceSearch : public FaceDetector {
 public:
  // `back` may be null (the front model alone).
  FaceSearch(std::unique_ptr<BlazeFaceDetector> front, std::unique_ptr<BlazeFaceDetector> back,
             const SearchConfig& config);
  void detect(const cv::Mat& image, std::vector<FaceBox>& faces) override;
  // The tracker's whole-frame pass: the front model, the back one where it finds no face (or
  // `thorough`ly: always), and tiles on a large frame; candidates whose landmarks form a face,
  // not yet looked at again.
  void coarse(const cv::Mat& image, std::vector<FaceBox>& faces, bool thorough) override;
  // The second look at `candidate`, one network call: true, with the refined face, when it is a
  // face. (detect() takes a second one where the first still shows a rolled face.)
  bool confirm(const cv::Mat& image, const FaceBox& candidate, FaceBox& face) override;
  std::string name() const override { return "blazeface"; }
  BlazeFaceDetector& front() { return *front_; }

 private:
  bool look_again(const cv::Mat& image, const FaceBox& candidate, FaceBox& face, int looks);
  // The best face `model` finds in the middle of a crop of `span` times `around`, turned by
  // `roll`: in frame px and in the crop's px. False when there is none.
  bool best_in_view(BlazeFaceDetector& model, const cv::Mat& image, const FaceBox& around, double span, double roll,
                    FaceBox& face, FaceBox& in_crop);
  bool cascade_agrees(const cv::Mat& image, const FaceBox& face, double roll);
  void upright_passes(const cv::Mat& image, bool both_models);
  void rolled_passes(const cv::Mat& image);
  // Runs `model` on `image` warped by the affine `to_frame` (input px -> frame px) and adds what
  // it finds, in frame px, to found_.
  void run_mapped(BlazeFaceDetector& model, const cv::Mat& image, const cv::Matx23d& to_frame);

  std::unique_ptr<BlazeFaceDetector> front_, back_;
  SearchConfig config_;
  cv::CascadeClassifier cascade_;
  cv::Mat warped_, shrunk_, grey_;
  std::vector<FaceBox> found_, scratch_, merged_;
};

// The affine map of a square crop of `side` px (input px) onto the frame: centred at (cx, cy),
// `span` frame px across, turned by `roll` rad.
cv::Matx23d crop_to_frame(double cx, double cy, double span, double roll, int side);
// `f` (in the crop) mapped by `to_frame`: the centre and landmarks moved, the size scaled; the box
// stays upright (a rolled face's box is its own, not the crop's).
FaceBox map_face(const FaceBox& f, const cv::Matx23d& to_frame);

}  // namespace facetrack::camera_face_detector
