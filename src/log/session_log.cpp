// One logged session (docs/log.md "Logging a run").
#include "cablekit/log/session_log.hpp"

namespace cablekit {

SessionLog::SessionLog(const SessionLogSetup& setup)
    : store_(std::make_unique<SqliteStore>(setup.db, StoreOpen::Create)) {
  long prescription = 0;
  if (!setup.patient.empty()) {
    const auto found = store_->findPatient(setup.patient);
    Prescription p = setup.prescription;
    p.patient = found ? found->id : store_->addPatient(setup.patient);
    prescription = store_->addPrescription(p);
  }
  SessionWriterOptions o;
  o.control_rate = setup.control_rate;
  o.sample_rate = setup.prescription.sample_rate;
  session_ = store_->beginSession(prescription, setup.robot);
  writer_ = std::make_unique<SessionWriter>(*store_, session_, o);
}

SessionWriterCounters SessionLog::finish(SessionState status,
                                         const std::vector<LogMeasure>& measures) {
  for (const LogMeasure& m : measures) store_->addMeasure(session_, m);
  writer_->finish(status);
  return writer_->counters();
}

}  // namespace cablekit
