// The JSON form of results (results.hpp).
#include "cablekit_json/results.hpp"

#include <cmath>
#include <numbers>

#include "cablekit/device/state_machine.hpp"

namespace cablekit {

using nlohmann::json;
namespace {

template <class V>
nlohmann::json array(const V& v) {
  nlohmann::json j = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) j.push_back(v[i]);
  return j;
}

}  // namespace

nlohmann::json toJson(const ErrorStatistics& s) {
  return {{"count", s.count},
          {"mean_absolute", s.mean_absolute},
          {"rms", s.rms},
          {"standard_deviation", s.standard_deviation},
          {"max_absolute", s.max_absolute}};
}

nlohmann::json toJson(const TrackingErrors& e) {
  return {{"position", toJson(e.position)}, {"orientation", toJson(e.orientation)}};
}

nlohmann::json poseJson(MotionPattern m, const Pose& p) {
  nlohmann::json j = nlohmann::json::object();
  const auto names = poseCoordinateNames(m);
  for (int k = 0; k < dof(m); ++k) j[names[static_cast<size_t>(k)]] = p[k];
  return j;
}

nlohmann::json toJson(MotionPattern m, const PoseMeasure& p) {
  const Iso9283Result& iso = p.iso;
  const AxisRepeatability& ax = p.axes;
  nlohmann::json j = {{"pose", p.id},
                      {"commanded", poseJson(m, p.commanded)},
                      {"count", iso.count},
                      {"times", p.times},
                      {"barycentre", array(iso.barycentre)},
                      {"accuracy", iso.accuracy},
                      {"accuracy_axes", array(iso.accuracy_axes)},
                      {"mean_distance", iso.mean_distance},
                      {"distance_deviation", iso.distance_deviation},
                      {"repeatability", iso.repeatability},
                      {"axis_repeatability", array(ax.repeatability)},
                      {"axis_mean_deviation", array(ax.mean_deviation)},
                      {"axis_deviation_sd", array(ax.deviation_sd)}};
  if (iso.accuracy_angles.size() > 0) {
    j["accuracy_angles"] = array(iso.accuracy_angles);
    j["repeatability_angles"] = array(iso.repeatability_angles);
  }
  return j;
}

nlohmann::json toJson(MotionPattern m, const std::vector<PoseMeasure>& p) {
  nlohmann::json a = nlohmann::json::array();
  for (const PoseMeasure& x : p) a.push_back(toJson(m, x));
  return a;
}

nlohmann::json toJson(const RobotModel& model, const TensionExtrema& e) {
  return {{"max_tension", e.max},
          {"max_tension_cable", model.numCables() ? model.cable(e.max_cable).name : ""},
          {"min_tension", e.min}};
}

nlohmann::json toJson(const ControllerSpec& spec, const ControllerCounters& c) {
  nlohmann::json j = {{"saturated_cycles", c.saturated}, {"controller_faults", c.faults}};
  if (c.faults > 0) j["first_controller_fault"] = c.first_fault;
  if (spec.type != ControllerType::Joint) {
    j["scaled_cycles"] = c.scaled;
    j["clamped_cycles"] = c.clamped;
    j["exceeded_cycles"] = c.exceeded;
    j["stale_pose_cycles"] = c.stale_pose;
  }
  if (spec.track_blocks) j["block_at_limit_cycles"] = c.block_at_limit;
  return j;
}

nlohmann::json summaryJson(const Session& s, SessionStatus status) {
  const Controller& c = s.controller();
  const SessionCounters& n = s.counters();
  return {{"status", toString(status)},
          {"cycles", n.cycles},
          {"planned_cycles", s.plannedCycles()},
          {"time", s.time()},
          {"limited_cycles", n.limited},
          {"controller_not_ok_cycles", n.controller_not_ok},
          {"controller",
           {{"type", toString(c.spec().type)}, {"counters", toJson(c.spec(), c.counters())}}},
          {"ok", status == SessionStatus::Ok && c.counters().faults == 0}};
}

nlohmann::json toJson(const RobotModel& model, const RunVerdict& v) {
  const auto names = poseCoordinateNames(model.motion());
  auto list = [&](const std::vector<RunFinding>& fs) {
    nlohmann::json out = nlohmann::json::array();
    for (const RunFinding& f : fs) {
      // The record's t is a sum of periods: to the microsecond, not 17 digits of its rounding.
      nlohmann::json j = {{"kind", toString(f.kind)},
                          {"first_time", std::round(f.first_time * 1e6) / 1e6},
                          {"cycles", f.rows},
                          {"longest", std::round(f.longest * 1e6) / 1e6},
                          {"worst", f.worst}};
      if (f.kind == RunFindingKind::SlackCable || f.kind == RunFindingKind::AboveMaxTension)
        j["cable"] = model.cable(f.index).name;
      if (f.kind == RunFindingKind::OutsideWorkspace)
        j["coordinate"] = names[static_cast<size_t>(f.index)];
      out.push_back(j);
    }
    return out;
  };
  return {{"ok", v.ok()}, {"findings", list(v.findings)}, {"notes", list(v.notes)}};
}

nlohmann::json toJson(const RobotModel& model, const SimulationOptions& o,
                      const SimulationResult& r) {
  nlohmann::json j = {{"robot", r.robot},
                      {"exercise", r.exercise},
                      {"controller", r.controller},
                      {"physics_rate", o.physics_rate},
                      {"control_rate", o.control_rate},
                      {"hand", r.hand},
                      {"plane_tilt", r.plane_tilt},
                      {"cable_damping_time", r.cable_damping_time},
                      {"viscous_friction", r.viscous_friction},
                      {"repeat", o.repeat},
                      {"duration", r.duration},
                      {"simulated_time", r.simulated_time},
                      {"wall_time", r.wall_time},
                      {"real_time_factor", r.wall_time > 0 ? r.simulated_time / r.wall_time : 0.0},
                      {"status", toString(r.status)},
                      {"ok", r.ok},
                      {"verdict", toJson(model, r.verdict)},
                      {"physics_steps", r.physics_steps},
                      {"control_cycles", r.control_cycles},
                      {"tracking", toJson(r.tracking)},
                      {"pose_measures", toJson(model.motion(), r.pose_measures)}};
  j.update(toJson(model, r.tension));
  if (r.block_angle.active)
    j["block_cable_max_angle_deg"] = r.block_angle.max_angle * 180.0 / std::numbers::pi;
  j.update(toJson(r.spec, r.counters));
  for (const ReportEntry& e : r.figures) {
    nlohmann::json* at = &j;
    std::string key = e.key;
    for (size_t dot; (dot = key.find('.')) != std::string::npos; key = key.substr(dot + 1))
      at = &(*at)[key.substr(0, dot)];
    std::visit([&](const auto& v) { (*at)[key] = v; }, e.value);
  }
  return j;
}

json toJson(const SessionInfo& s) {
  return {{"id", s.id},
          {"prescription", s.prescription ? json(s.prescription) : json(nullptr)},
          {"patient", s.patient_name.empty() ? json(nullptr) : json(s.patient_name)},
          {"patient_id", s.patient},
          {"robot", s.robot},
          {"started", s.started},
          {"ended", s.ended.empty() ? json(nullptr) : json(s.ended)},
          {"status", toString(s.status)},
          {"samples", s.samples},
          {"events", s.events}};
}

json toJson(const Prescription& p) {
  return {{"id", p.id},
          {"patient", p.patient},
          {"exercise", p.exercise},
          {"controller", p.controller},
          {"mode", p.mode},
          {"assist_level", p.assist_level},
          {"workspace", p.workspace},
          {"repetitions", p.repetitions},
          {"duration", p.duration},
          {"sample_rate", p.sample_rate}};
}

json toJson(const LogEvent& e) {
  return {{"t", e.time},
          {"kind", toString(e.kind)},
          {"source", std::string(e.sourceText())},
          {"text", std::string(e.message())}};
}

json toJson(const LogSample& s) {
  return {{"t", s.time},
          {"state", toString(static_cast<DeviceState>(s.state))},
          {"pose", array(s.pose)},
          {"reference", array(s.reference)},
          {"tension", array(s.tension)},
          {"tension_cmd", array(s.tension_cmd)},
          {"force", array(s.force)}};
}

json measuresJson(const std::vector<LogMeasure>& measures) {
  json m = json::object();
  for (const LogMeasure& x : measures) m[x.name] = {{"value", x.value}, {"unit", x.unit}};
  return m;
}

}  // namespace cablekit
