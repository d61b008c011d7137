// The console's requests checked before anything acts on them (docs/console.md "Routes"): the
// JSON bodies of the REST routes and the WebSocket's commands, the roles and their tokens. Each
// parser takes the body as text and throws ApiError naming the field at fault and what it expects.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "cablekit/device/state_machine.hpp"
#include "cablekit/error.hpp"
#include "cablekit/log/store.hpp"

namespace cablekit {

/// A request refused: its HTTP status (400, 401, 403, 404, 405, 409, 413) and why.
class ApiError : public Error {
 public:
  ApiError(int status, const std::string& what) : Error(what), status_(status) {}
  int status() const noexcept { return status_; }

 private:
  int status_;
};

/// Who a token belongs to: the therapist (everything) or the patient view (watch and stop only).
enum class ConsoleRole { Therapist, Patient };
/// "therapist" or "patient".
const char* toString(ConsoleRole r);

/// The host command of a name ("enable", "calibration_ok", ..., "estop", "start"; the names of
/// cablekit run's scripts); std::nullopt for anything else, the runtime's own events included.
std::optional<DeviceEvent> parseHostEvent(std::string_view name);

/// A command for the runtime: a host command, or "exercise" (a start_task of a whole exercise).
struct ConsoleCommand {
  std::string cmd;                          ///< As sent ("enable", "exercise", ...).
  DeviceEvent event = DeviceEvent::Enable;  ///< The state-machine event it carries.
  std::string exercise;    ///< "exercise": its built-in name; empty: the prescription's.
  std::string controller;  ///< "exercise": its controller; empty: the prescription's.
};

/// `{"cmd":NAME}` or `{"cmd":"exercise","name":...,"controller":...}`; the patient view may send
/// only stop and estop (ApiError 403 otherwise).
ConsoleCommand parseConsoleCommand(std::string_view body, ConsoleRole role);
/// `{"name":...}` of POST /api/patients: a name of 1 to 100 characters, no control characters.
std::string parsePatientRequest(std::string_view body);
/// POST /api/prescriptions: patient (id), exercise and controller (names), and optionally mode,
/// assist_level (0 to 1), workspace, repetitions (1 to 1000), duration (s, >= 0) and sample_rate
/// (Hz, > 0). Whether the names exist on this robot is checked by the server.
Prescription parsePrescriptionRequest(std::string_view body);
/// `{"prescription":ID}` of POST /api/sessions.
long parseSessionRequest(std::string_view body);
/// A positive id in a path or query ("12"); ApiError 400 naming `what` otherwise.
long parseId(std::string_view text, std::string_view what);
/// True when a equals b, in a time that depends on their lengths only.
bool tokensEqual(std::string_view a, std::string_view b) noexcept;

}  // namespace cablekit
