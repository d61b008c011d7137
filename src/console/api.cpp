// The console's request checks (console/api.hpp): every body is parsed here, and nothing that
// fails here reaches the store or the runtime.
#include "cablekit/console/api.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>

namespace cablekit {
namespace {

using nlohmann::json;

constexpr int kMaxDepth = 32;  // nesting of arrays and objects a body may have

/// Deepest nesting of arrays and objects in JSON text (strings skipped).
int depthOf(std::string_view body) {
  int depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (const char c : body) {
    if (in_string) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

/// The body as a JSON object; ApiError 400 naming the parse error otherwise.
json parseObject(std::string_view body) {
  if (depthOf(body) > kMaxDepth)
    throw ApiError(400, fmt::format("the body nests arrays and objects deeper than {}", kMaxDepth));
  json j = json::parse(body.begin(), body.end(), nullptr, false);
  if (j.is_discarded())
    throw ApiError(400,
                   "the body is not valid JSON (expected an object such as {\"name\":\"Ann\"})");
  if (!j.is_object())
    throw ApiError(400, fmt::format("the body must be a JSON object, got {}", j.type_name()));
  return j;
}

/// A string field; std::nullopt when absent and optional.
std::optional<std::string> text(const json& j, const char* key, bool required, size_t max = 100) {
  const auto it = j.find(key);
  if (it == j.end()) {
    if (required) throw ApiError(400, fmt::format("\"{}\" is missing (expected a string)", key));
    return std::nullopt;
  }
  if (!it->is_string())
    throw ApiError(400, fmt::format("\"{}\" must be a string, got {}", key, it->type_name()));
  const std::string s = it->get<std::string>();
  if (s.size() > max)
    throw ApiError(400,
                   fmt::format("\"{}\" is {} characters long (at most {})", key, s.size(), max));
  for (const unsigned char c : s)
    if (c < 0x20 || c == 0x7f)
      throw ApiError(400, fmt::format("\"{}\" contains a control character", key));
  return s;
}

/// A finite number field within [lo, hi]; std::nullopt when absent.
std::optional<double> number(const json& j, const char* key, double lo, double hi) {
  const auto it = j.find(key);
  if (it == j.end()) return std::nullopt;
  if (!it->is_number())
    throw ApiError(400, fmt::format("\"{}\" must be a number, got {}", key, it->type_name()));
  const double v = it->get<double>();
  if (!std::isfinite(v) || v < lo || v > hi)
    throw ApiError(
        400, fmt::format("\"{}\" is {}: expected a number from {} to {}", key, it->dump(), lo, hi));
  return v;
}

/// A positive integer id field.
long idField(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end()) throw ApiError(400, fmt::format("\"{}\" is missing (expected an id)", key));
  if (!it->is_number_integer() || it->get<long long>() <= 0 ||
      it->get<long long>() > 9'000'000'000'000'000'000LL)
    throw ApiError(400, fmt::format("\"{}\" must be a positive whole number (an id), got {}", key,
                                    it->dump()));
  return static_cast<long>(it->get<long long>());
}

/// A name made of lower-case letters, digits and underscores (exercise, controller).
void checkName(const std::string& s, const char* key) {
  if (s.empty()) throw ApiError(400, fmt::format("\"{}\" is empty", key));
  for (const char c : s)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_'))
      throw ApiError(
          400,
          fmt::format("\"{}\" is '{}': a name has lower-case letters, digits and _ only", key, s));
}

}  // namespace

const char* toString(ConsoleRole r) {
  return r == ConsoleRole::Therapist ? "therapist" : "patient";
}

std::optional<DeviceEvent> parseHostEvent(std::string_view name) {
  // The host commands are the events before the runtime's own (state_machine.hpp).
  for (int k = 0; k <= static_cast<int>(DeviceEvent::Start); ++k) {
    const auto e = static_cast<DeviceEvent>(k);
    if (name == toString(e)) return e;
  }
  return std::nullopt;
}

ConsoleCommand parseConsoleCommand(std::string_view body, ConsoleRole role) {
  const json j = parseObject(body);
  ConsoleCommand c;
  c.cmd = *text(j, "cmd", true, 32);
  if (c.cmd == "exercise") {
    c.event = DeviceEvent::StartTask;
    if (auto n = text(j, "name", false)) checkName(*n, "name"), c.exercise = *n;
    if (auto n = text(j, "controller", false)) checkName(*n, "controller"), c.controller = *n;
  } else if (const auto e = parseHostEvent(c.cmd)) {
    c.event = *e;
  } else {
    throw ApiError(400, fmt::format("\"cmd\" is '{}': expected enable, calibration_ok, released, "
                                    "exercise, start_task, task_reached, end_therapy, pause, "
                                    "resume, stop, estop, reset or start",
                                    c.cmd));
  }
  for (const auto& [key, value] : j.items())
    if (key != "cmd" && !(c.cmd == "exercise" && (key == "name" || key == "controller")))
      throw ApiError(400, fmt::format("\"{}\": unknown field for command '{}'", key, c.cmd));
  if (role == ConsoleRole::Patient && c.event != DeviceEvent::Stop &&
      c.event != DeviceEvent::EmergencyStop)
    throw ApiError(403,
                   fmt::format("the patient view may send only stop and estop, not '{}'", c.cmd));
  return c;
}

std::string parsePatientRequest(std::string_view body) {
  const json j = parseObject(body);
  std::string name = *text(j, "name", true);
  if (name.find_first_not_of(' ') == std::string::npos)
    throw ApiError(400, "\"name\" is empty (expected the patient's name)");
  return name;
}

Prescription parsePrescriptionRequest(std::string_view body) {
  const json j = parseObject(body);
  Prescription p;
  p.patient = idField(j, "patient");
  p.exercise = *text(j, "exercise", true);
  checkName(p.exercise, "exercise");
  p.controller = *text(j, "controller", true);
  checkName(p.controller, "controller");
  if (auto s = text(j, "mode", false)) p.mode = *s;
  if (auto s = text(j, "workspace", false, 500)) p.workspace = *s;
  if (auto v = number(j, "assist_level", 0.0, 1.0)) p.assist_level = *v;
  if (auto v = number(j, "duration", 0.0, 86400.0)) p.duration = *v;
  if (auto v = number(j, "sample_rate", 1e-3, 1e6)) p.sample_rate = *v;
  if (j.contains("repetitions")) {
    const json& r = j["repetitions"];
    if (!r.is_number_integer() || r.get<long long>() < 1 || r.get<long long>() > 1000)
      throw ApiError(
          400,
          fmt::format("\"repetitions\" is {}: expected a whole number from 1 to 1000", r.dump()));
    p.repetitions = static_cast<int>(r.get<long long>());
  }
  static const char* kKnown[] = {"patient",  "exercise",    "controller",
                                 "mode",     "workspace",   "assist_level",
                                 "duration", "sample_rate", "repetitions"};
  for (const auto& [key, value] : j.items())
    if (std::find(std::begin(kKnown), std::end(kKnown), key) == std::end(kKnown))
      throw ApiError(400, fmt::format("\"{}\": unknown field of a prescription (patient, exercise, "
                                      "controller, mode, assist_level, workspace, repetitions, "
                                      "duration, sample_rate)",
                                      key));
  return p;
}

long parseSessionRequest(std::string_view body) {
  const json j = parseObject(body);
  for (const auto& [key, value] : j.items())
    if (key != "prescription")
      throw ApiError(400,
                     fmt::format("\"{}\": unknown field (a session takes \"prescription\")", key));
  return idField(j, "prescription");
}

long parseId(std::string_view s, std::string_view what) {
  long v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size() || v <= 0)
    throw ApiError(
        400, fmt::format("{} '{}' is not an id (a positive whole number)", what, s.substr(0, 40)));
  return v;
}

bool tokensEqual(std::string_view a, std::string_view b) noexcept {
  const size_t n = std::max(a.size(), b.size());
  unsigned diff = a.size() == b.size() ? 0u : 1u;
  for (size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff |= static_cast<unsigned>(x ^ y);
  }
  return diff == 0;
}

}  // namespace cablekit
