#include "facetrack/runtime/recorder.h"

#include <cinttypes>
#include <stdexcept>

namespace facetrack::runtime {

CsvRecorder::CsvRecorder(const std::string& run_dir, const std::string& topic_file) {
  if (run_dir.empty()) return;
  const std::string path = run_dir + "/" + topic_file + ".csv";
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) throw std::runtime_error(path + ": cannot open for writing");
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 16);
}

CsvRecorder::~CsvRecorder() {
  if (file_ != nullptr) std::fclose(file_);
}

void CsvRecorder::flush() {
  if (file_ != nullptr) std::fflush(file_);
}

void CsvRecorder::header(const char* text) {
  if (header_written_) return;
  std::fputs(text, file_);
  header_written_ = true;
}

#define G "%.17g"

void CsvRecorder::write(const msg::FaceObservation& s) {
  if (file_ == nullptr) return;
  header("stamp_ns,seq,detected,x_i,y_i,d_x,box_left,box_top,box_width,box_height,confidence,"
         "track_id,face_count\n");
  std::fprintf(file_, "%" PRId64 ",%u,%d," G "," G "," G "," G "," G "," G "," G "," G ",%d,%u\n",
               static_cast<std::int64_t>(s.stamp_ns()), s.seq(), s.detected() ? 1 : 0, s.x_i(),
               s.y_i(), s.d_x(), s.box().left(), s.box().top(), s.box().width(), s.box().height(),
               s.confidence(), s.track_id(), s.face_count());
}

void CsvRecorder::write(const msg::TrackingCommand& s) {
  if (file_ == nullptr) return;
  header("stamp_ns,seq,v,w,w_t,x_e,y_e,d_e,b11,b12,b13,b21,b22,b23,b31,b32,b33,si,mode,"
         "v_head_x,v_head_y,v_head_z,v_head_std_x,v_head_std_y,v_head_std_z\n");
  const auto& b = s.b_i();
  const auto& vh = s.v_head();
  const auto& vs = s.v_head_std();
  std::fprintf(file_,
               "%" PRId64 ",%u," G "," G "," G "," G "," G "," G "," G "," G "," G "," G "," G
               "," G "," G "," G "," G "," G ",%d," G "," G "," G "," G "," G "," G "\n",
               static_cast<std::int64_t>(s.stamp_ns()), s.seq(), s.v(), s.w(), s.w_t(), s.x_e(),
               s.y_e(), s.d_e(), b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7], b[8], s.si(),
               static_cast<int>(s.mode()), vh[0], vh[1], vh[2], vs[0], vs[1], vs[2]);
}

void CsvRecorder::write(const msg::WheelCommand& s) {
  if (file_ == nullptr) return;
  header("stamp_ns,seq,v_left,v_right,w_t,left_steps,right_steps,tilt_steps,v_left_ideal,"
         "v_right_ideal,w_t_ideal,delta_f_before,delta_f_after,lyapunov,robust_branches,reason\n");
  std::fprintf(file_,
               "%" PRId64 ",%u," G "," G "," G ",%d,%d,%d," G "," G "," G "," G "," G "," G
               ",%d,%d\n",
               static_cast<std::int64_t>(s.stamp_ns()), s.seq(), s.v_left(), s.v_right(), s.w_t(),
               s.left_steps(), s.right_steps(), s.tilt_steps(), s.v_left_ideal(),
               s.v_right_ideal(), s.w_t_ideal(), s.delta_f_before(), s.delta_f_after(),
               s.lyapunov(), static_cast<int>(s.robust_branches()), static_cast<int>(s.reason()));
}

void CsvRecorder::write(const msg::RobotState& s) {
  if (file_ == nullptr) return;
  header("stamp_ns,seq,z,x,theta,phi,v,w,w_t,v_left,v_right,last_command_seq,status,wheel_step,"
         "tilt_step\n");
  std::fprintf(file_,
               "%" PRId64 ",%u," G "," G "," G "," G "," G "," G "," G "," G "," G ",%u,%d," G "," G "\n",
               static_cast<std::int64_t>(s.stamp_ns()), s.seq(), s.z(), s.x(), s.theta(), s.phi(),
               s.v(), s.w(), s.w_t(), s.v_left(), s.v_right(), s.last_command_seq(),
               static_cast<int>(s.status()), s.wheel_step(), s.tilt_step());
}

void CsvRecorder::write(const msg::PersonState& s) {
  if (file_ == nullptr) return;
  header("stamp_ns,seq,x,y,z,v_x,v_y,v_z,heading\n");
  std::fprintf(file_, "%" PRId64 ",%u," G "," G "," G "," G "," G "," G "," G "\n",
               static_cast<std::int64_t>(s.stamp_ns()), s.seq(), s.x(), s.y(), s.z(), s.v_x(),
               s.v_y(), s.v_z(), s.heading());
}

void CsvRecorder::write(const msg::ComponentStatus& s) {
  if (file_ == nullptr) return;
  header("stamp_ns,name,state,samples_in,samples_out,samples_dropped,warnings,device_errors,"
         "last_error\n");
  std::fprintf(file_, "%" PRId64 ",%s,%d,%" PRIu64 ",%" PRIu64 ",%" PRIu64 ",%" PRIu64 ",%" PRIu64 ",\"%s\"\n",
               static_cast<std::int64_t>(s.stamp_ns()), s.name().c_str(),
               static_cast<int>(s.state()), static_cast<std::uint64_t>(s.samples_in()),
               static_cast<std::uint64_t>(s.samples_out()),
               static_cast<std::uint64_t>(s.samples_dropped()),
               static_cast<std::uint64_t>(s.warnings()), static_cast<std::uint64_t>(s.device_errors()),
               s.last_error().c_str());
  std::fflush(file_);
}

#undef G

}  // namespace facetrack::runtime
