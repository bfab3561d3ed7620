#include "facetrack/base_tilt_driver/hardware.h"

#include <cmath>

namespace facetrack::base_tilt_driver {

SimBase::SimBase(double wheel_base, const model::RobotPose& initial) : wheel_base_(wheel_base), pose_(initial) {}

void SimBase::advance_to(std::int64_t now_ns) {
  if (t_ns_ >= 0 && now_ns > t_ns_) {
    const double dt = static_cast<double>(now_ns - t_ns_) * 1e-9;
    const double v = (v_left_ + v_right_) / 2.0;
    const double w = (v_right_ - v_left_) / wheel_base_;
    pose_ = model::integrate(pose_, v, w, 0.0, dt);
  }
  if (now_ns > t_ns_) t_ns_ = now_ns;
}

bool SimBase::read(std::int64_t now_ns, BaseReading& out) {
  advance_to(now_ns);
  out.pose = pose_;
  out.v_left = v_left_;
  out.v_right = v_right_;
  return true;
}

bool SimBase::write(std::int64_t now_ns, double v_left, double v_right) {
  advance_to(now_ns);
  v_left_ = v_left;
  v_right_ = v_right;
  return true;
}

void SimBase::deactivate() { v_left_ = v_right_ = 0.0; }

void SimTilt::advance_to(std::int64_t now_ns) {
  if (t_ns_ >= 0 && now_ns > t_ns_) phi_ += w_t_ * (static_cast<double>(now_ns - t_ns_) * 1e-9);
  if (now_ns > t_ns_) t_ns_ = now_ns;
}

bool SimTilt::read(std::int64_t now_ns, double& phi, double& w_t) {
  advance_to(now_ns);
  phi = phi_;
  w_t = w_t_;
  return true;
}

bool SimTilt::write(std::int64_t now_ns, double w_t, double) {
  advance_to(now_ns);
  w_t_ = w_t;
  return true;
}

void SimTilt::deactivate() { w_t_ = 0.0; }

namespace {

using config::in_range;

class SimBaseOptions : public BackendOptions<BaseBackend> {
 public:
  void declare(config::Fields& f) override { f.field("pose", pose_, "m, m, rad", {}, "start z, x, θ of the sim base"); }
  DeviceLimits limits() const override { return {SimBase::kMaxSpeed, 0.0}; }
  std::unique_ptr<BaseBackend> open(const BackendContext& ctx) const override {
    model::RobotPose p;
    p.z = pose_.x();
    p.x = pose_.y();
    p.theta = pose_.z();
    return std::make_unique<SimBase>(ctx.wheel_base, p);
  }

 private:
  Eigen::Vector3d pose_ = Eigen::Vector3d::Zero();
};

class SimTiltOptions : public BackendOptions<TiltBackend> {
 public:
  void declare(config::Fields& f) override {
    f.field("tilt", tilt_, "rad", in_range(-M_PI / 2, M_PI / 2), "start tilt φ of the sim tilt");
  }
  DeviceLimits limits() const override { return {SimTilt::kMaxRate, 0.0}; }
  std::unique_ptr<TiltBackend> open(const BackendContext&) const override { return std::make_unique<SimTilt>(tilt_); }

 private:
  double tilt_ = 0.0;
};

const BaseRegistry::Registrar sim_base("sim", "integrates the kinematics (1)",
                                       [] { return std::make_shared<SimBaseOptions>(); });
const TiltRegistry::Registrar sim_tilt("sim", "integrates the tilt rate",
                                       [] { return std::make_shared<SimTiltOptions>(); });

}  // namespace

}  // namespace facetrack::base_tilt_driver
