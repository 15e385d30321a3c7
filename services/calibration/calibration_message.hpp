#pragma once
// Conversion between the calibration file (common/calibration) and the `calibration` topic's
// message (msg::Calibration). tonus-calibration publishes ToMessage(); the stiffness service
// rebuilds the estimator's model with FromMessage().
//
// What travels: the arm (lengths, masses, COMs), Kbar_J (7x7 row-major), c1, c2, p0, the label
// (truncated to 127 characters), a version counter and the stamp. What does NOT travel (the
// message has no field for it): `source`, `trials`, `fit` (informational only: the estimator
// does not use them) and the stiffness endpoint (palm / wrist). The endpoint matters to the
// numbers, so ToMessage refuses a wrist-endpoint calibration instead of silently publishing it
// as palm; FromMessage always gives the palm endpoint (the file format's default, spec §2.1).

#include <cstdint>
#include <string>

#include "calibration/calibration_file.hpp"
#include "messages/messages.hpp"

namespace tonus::calibration {

// msg::Calibration from a loaded file. stamp_ns = source_stamp_ns = stamp_ns (when the
// calibration was produced/loaded: no sensor sample behind it). version: the publisher's counter
// (starts at 1, +1 on every new calibration). Throws CalibrationError when the file cannot be
// represented: endpoint = wrist (no message field), or a model that fails IsValid.
msg::Calibration ToMessage(const CalibrationFile& calibration, int64_t stamp_ns,
                           uint32_t version = 1);

// CalibrationFile from a received message: model.arm, model.kbar_j, model.size_index and label
// exactly as sent (bit-identical doubles); endpoint palm, other ProposedModelOptions at their
// defaults (as LoadCalibration gives them); source, trials, fit_yaml empty.
// Does not validate: call result.model.IsValid(&why) before using it (a peer may send anything).
CalibrationFile FromMessage(const msg::Calibration& message);

}  // namespace tonus::calibration
