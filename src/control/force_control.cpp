// Torque-mode force control with saturation scaling and gravity compensation (force_control.hpp).
#include "cablekit/control/force_control.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "cablekit/dynamics/platform.hpp"
#include "cablekit/error.hpp"
#include "cablekit/kinematics/elongation.hpp"

namespace cablekit {

const char* toString(SaturationMode m) {
  switch (m) {
    case SaturationMode::None:
      return "none";
    case SaturationMode::Clamp:
      return "clamp";
    case SaturationMode::Scale:
      return "scale";
    case SaturationMode::ScaleAboutBase:
      return "scale_about_base";
  }
  return "unknown";
}

const char* toString(ForceControlStatus s) {
  switch (s) {
    case ForceControlStatus::Ok:
      return "ok";
    case ForceControlStatus::Scaled:
      return "scaled";
    case ForceControlStatus::Clamped:
      return "clamped";
    case ForceControlStatus::Exceeded:
      return "exceeded f_max";
    case ForceControlStatus::Infeasible:
      return "infeasible wrench";
    case ForceControlStatus::KinematicsFailed:
      return "kinematics failed";
    case ForceControlStatus::WrongSize:
      return "wrong size";
    case ForceControlStatus::NonFinite:
      return "non-finite input";
  }
  return "unknown";
}

std::string ForceControlOptions::validate(int n) const {
  std::ostringstream e;
  if (f_min.size() != 0 && f_min.size() != n)
    e << "f_min needs " << n << " entries (or none for the robot's); ";
  if (f_max.size() != 0 && f_max.size() != n)
    e << "f_max needs " << n << " entries (or none for the robot's); ";
  if (f_min.size() == n && (!f_min.allFinite() || (f_min.array() < 0).any()))
    e << "f_min must be finite and >= 0 (N); ";
  if (f_max.size() == n && !f_max.allFinite()) e << "f_max must be finite (N); ";
  if (const std::string t = tension.validate(); !t.empty()) e << "tension: " << t << "; ";
  std::string s = e.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

void gravityCompensation(const RobotModel& model, const Pose& x, double tilt, Wrench& w) noexcept {
  gravityWrench(model, rotationMatrix(model.motion(), x), tiltedGravity(model, tilt), w);
  w = -w;  // the cables hold the weight: F = F_w - F_par (thesis (5.46))
}

bool restTensions(const RobotModel& model, const Pose& x, double tilt, const CableVector& f_lo,
                  const CableVector& f_max, CableVector& f, const BlockVector& s) {
  f = f_lo;
  KinematicsData kin(model);
  const BlockVector blocks = s.size() ? s : model.homeBlocks();
  if (inverseKinematics(model, x, blocks, kin, kStructure) != KinematicsStatus::Ok) return false;
  Wrench w;
  gravityCompensation(model, x, tilt, w);
  MinimumNormResult r;
  minimumNormTensions(kin.A, w, f_lo, f_max, TensionOptions{}, r);
  if (!r.ok()) return false;
  f = r.f;
  return true;
}

Wrench planarForceWrench(MotionPattern m, const Vec2& force) noexcept {
  Wrench w = Wrench::Zero(dof(m));
  w[0] = force.x();
  w[1] = force.y();
  return w;
}

ForceController::ForceController(const RobotModel& model, const DriveMap& drives,
                                 const ForceControlOptions& options)
    : model_(model), drives_(drives), opt_(options), kin_(model) {
  const int n = model.numCables();
  if (const std::string e = opt_.validate(n); !e.empty())
    throw Error("ForceController options for robot '" + model.name() + "': " + e);
  if (drives.size() != n)
    throw Error("ForceController: the drive map has " + std::to_string(drives.size()) +
                " cables, robot '" + model.name() + "' " + std::to_string(n));
  f_min_.resize(n), f_max_.resize(n);
  for (int i = 0; i < n; ++i) {
    f_min_[i] = opt_.f_min.size() ? opt_.f_min[i] : model.cable(i).f_min;
    f_max_[i] = opt_.f_max.size() ? opt_.f_max[i] : model.cable(i).f_max;
    if (!(f_max_[i] > f_min_[i]))
      throw Error("ForceController: cable '" + model.cable(i).name + "' needs f_max > f_min");
  }
  f_open_.setConstant(n, std::numeric_limits<double>::infinity());
  td_.f.setZero(n);
}

void ForceController::commandTorques(const KinematicsData* kin, ForceCommand& out) const noexcept {
  const int n = model_.numCables();
  out.torque.resize(n), out.motor_angle.resize(n);
  for (int i = 0; i < n; ++i) {
    out.torque[i] = drives_.torque(i, out.f[i]);
    out.motor_angle[i] =
        kin ? drives_.motorAngle(i, cableRestLength(model_.cable(i), kin->length[i], out.f[i]))
            : 0.0;  // (5.28)
  }
}

ForceControlStatus ForceController::cycle(const Pose& x, const BlockVector& s, const Wrench& F,
                                          double tilt, ForceCommand& out) noexcept {
  const KinematicsStatus ks = inverseKinematics(model_, x, s, kin_, kStructure);
  if (ks == KinematicsStatus::WrongSize || F.size() != model_.dof()) {
    out = ForceCommand{};
    return ForceControlStatus::WrongSize;
  }
  if (ks != KinematicsStatus::Ok) {
    out.requested.setZero(model_.dof()), out.exerted.setZero(model_.dof());
    out.f = f_min_, out.f_ideal = f_min_, out.scale = 0.0;
    commandTorques(nullptr, out);
    return ks == KinematicsStatus::NonFinite ? ForceControlStatus::NonFinite
                                             : ForceControlStatus::KinematicsFailed;
  }
  return cycle(kin_, x, F, tilt, out);
}

ForceControlStatus ForceController::cycle(const KinematicsData& kin, const Pose& x, const Wrench& F,
                                          double tilt, ForceCommand& out) noexcept {
  const int n = model_.numCables(), d = model_.dof();
  if (x.size() != d || F.size() != d || kin.A.cols() != n || kin.A.rows() != d) {
    out = ForceCommand{};
    return ForceControlStatus::WrongSize;
  }
  out.scale = 1.0;
  if (!x.allFinite() || !F.allFinite() || !std::isfinite(tilt)) {
    out.requested.setZero(d), out.exerted.setZero(d);
    out.f = f_min_, out.f_ideal = f_min_, out.scale = 0.0;
    commandTorques(nullptr, out);
    return ForceControlStatus::NonFinite;
  }
  Wrench base = Wrench::Zero(d);
  if (opt_.gravity_compensation) gravityCompensation(model_, x, tilt, base);
  out.requested = F + base;

  ForceControlStatus status = ForceControlStatus::Ok;
  // (5.43)-(5.44): minimum norm with f >= f_min only; f_max is handled below (5.6.5).
  minimumNormTensions(kin.A, out.requested, f_min_, f_open_, opt_.tension, td_);
  const bool idealOk = td_.ok();
  out.f_ideal = td_.f;
  const bool exceeds = idealOk && (out.f_ideal.array() > f_max_.array()).any();
  CableVector f_base = f_min_;
  bool baseOk = false;
  if (!idealOk || (exceeds && opt_.saturation == SaturationMode::ScaleAboutBase)) {
    minimumNormTensions(kin.A, base, f_min_, f_max_, opt_.tension, td_);
    baseOk = td_.ok();
    if (baseOk) f_base = td_.f;
  }
  if (!idealOk) {
    out.f = f_base;  // hold the weight if possible, else the minimum tensions
    out.f_ideal = f_base;
    out.scale = 0.0;
    status = ForceControlStatus::Infeasible;
  } else if (!exceeds) {
    out.f = out.f_ideal;
  } else {
    switch (opt_.saturation) {
      case SaturationMode::None:
        out.f = out.f_ideal;
        status = ForceControlStatus::Exceeded;
        break;
      case SaturationMode::Clamp:
        out.f = out.f_ideal.cwiseMax(f_min_).cwiseMin(f_max_);
        status = ForceControlStatus::Clamped;
        break;
      case SaturationMode::Scale:
      case SaturationMode::ScaleAboutBase: {
        const bool aboutBase = opt_.saturation == SaturationMode::ScaleAboutBase;
        const SaturationResult r =
            aboutBase ? saturationScaling(out.f_ideal, f_base, f_max_)  // about the base
                      : saturationScaling(out.f_ideal, f_max_);         // thesis 5.6.5
        if (r.valid && (!aboutBase || baseOk)) {
          out.f = r.f;
          out.scale = r.scale;
          status = ForceControlStatus::Scaled;
        } else {
          out.f = out.f_ideal.cwiseMax(f_min_).cwiseMin(f_max_);
          status = ForceControlStatus::Clamped;
        }
        break;
      }
    }
  }
  out.exerted.setZero(d);
  for (int j = 0; j < n; ++j) out.exerted += kin.A.col(j) * out.f[j];  // F = A f (5.39)
  commandTorques(&kin, out);
  return status;
}

}  // namespace cablekit
