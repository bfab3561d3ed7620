// Writes a test video for bench/cpu: INPUT's frames resized to WIDTHxHEIGHT, looped until FRAMES
// frames, MJPG in an .avi at FPS.
// usage: facetrack_bench_video INPUT OUTPUT WIDTH HEIGHT FPS FRAMES
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>

int main(int argc, char** argv) {
  if (argc != 7) {
    std::fprintf(stderr, "usage: %s INPUT OUTPUT WIDTH HEIGHT FPS FRAMES\n", argv[0]);
    return 2;
  }
  try {
    const cv::Size size(std::stoi(argv[3]), std::stoi(argv[4]));
    const double fps = std::stod(argv[5]);
    const long frames = std::stol(argv[6]);
    cv::VideoCapture in(argv[1]);
    if (!in.isOpened()) throw std::runtime_error(std::string(argv[1]) + ": cannot open as video");
    cv::VideoWriter out(argv[2], cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, size);
    if (!out.isOpened()) throw std::runtime_error(std::string(argv[2]) + ": cannot write");
    cv::Mat frame, resized;
    for (long n = 0; n < frames;) {
      if (!in.read(frame) || frame.empty()) {
        if (n == 0) throw std::runtime_error(std::string(argv[1]) + ": no frame");
        // Loop: from the start again (reopened: not every backend seeks).
        in.open(argv[1]);
        if (!in.read(frame) || frame.empty()) throw std::runtime_error(std::string(argv[1]) + ": cannot loop");
      }
      cv::resize(frame, resized, size);
      out.write(resized);
      ++n;
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "facetrack_bench_video: %s\n", e.what());
    return 1;
  }
}
