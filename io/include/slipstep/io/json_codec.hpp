#pragma once
/// \file
/// JSON <-> value types for the interface contract (docs/INTERFACE.md).
/// Readers validate at the edge with the field readers of strict_json.hpp: every error is a
/// common::FieldError naming the JSON path and the rule broken.

#include <span>
#include <string_view>
#include <string>

#include <slipstep/dynamics/apex_map.hpp>
#include <slipstep/dynamics/slip_params.hpp>

#include <slipstep/io/json_writer.hpp>
#include <slipstep/io/plain_json.hpp>
#include <slipstep/io/strict_json.hpp>

namespace slipstep::io {

/// Reads a request file: a JSON object, or a common::FieldError naming the file (cannot open,
/// not JSON, not an object).
Json readRequestFile(const std::string& file);

/// The fields a `slip` object may have.
inline constexpr std::string_view kSlipFields[] = {
    "g", "mass", "k_over_m", "l_k0", "l_act0", "actuator", "l_to", "alpha_td", "t_stance"};

/// The contract's `slip` object, strictly: an unknown field is an error. Absent scalars take
/// SlipSpec's defaults; an absent bound takes its physical default (dynamics::physicalDefault),
/// `null` leaves it open, and in a {min, max} object an absent end keeps the default's end and
/// a null end is open. Validation by SlipParams is reported with the same path style.
/// `absent_bounds` says what an absent bound means: its physical default (requests), or open
/// (plan documents: every writer since the defaults writes every bound, so a bound missing from
/// a plan comes from a writer for which absent meant open).
enum class AbsentBound { physical_default, open };
dynamics::SlipParams readSlip(const Json& j, const std::string& path,
                              AbsentBound absent_bounds = AbsentBound::physical_default);
/// Validates a spec as readSlip does, errors anchored at `path`.
dynamics::SlipParams validateSlip(const dynamics::SlipSpec& s, const std::string& path);
/// A sentence for the message of a plan or jump whose SLIP leaves a bound open at either end:
/// which bounds, and what the steps then used (the actuator's extremes and the step at which
/// each occurs, the touch-down angles, stance times and take-off lengths). "" when every bound
/// is closed.
std::string openBoundsNote(const dynamics::SlipParams& p, std::span<const dynamics::Jump> steps);
dynamics::ApexState readApex(const Json& j, const std::string& path);

/// A jump request: slip, apex, alpha_td, foothold_height, optional alpha_to or l_to.
struct JumpRequest {
  dynamics::SlipSpec slip = dynamics::withPhysicalDefaults(dynamics::SlipSpec{});  ///< as "slip": {}
  dynamics::ApexState apex;
  double alpha_td = 0.0;
  double foothold_height = 0.0;
  bool has_alpha_to = false, has_l_to = false;
  double alpha_to = 0.0, l_to = 0.0;
};
/// Reads a request; fields absent from `j` keep the values already in `req`.
void readJumpRequest(const Json& j, JumpRequest& req);
/// What a reader of many jump requests keeps from one to the next: a client usually sends the
/// same `slip` with every jump, and reading, validating and echoing it is half the work of a
/// fast jump. The text of the last `slip` object read, the spec it gave, and the `slip` object
/// of the answer as writeJumpResult writes it (filled by the caller). Text that is the same,
/// byte for byte, reads the same, so reusing it changes no answer.
struct PlainSlipMemo {
  std::string text;
  dynamics::SlipSpec spec;
  std::string answer;  ///< slipToJsonText(spec), or empty until the caller writes it
  bool used = false;   ///< the last request read holds `spec` (it gave a slip)
};

/// The same request read by the plain-JSON scanner (plain_json.hpp) from the object it stands
/// at, without a DOM: the service's fast path. True when the object is plain JSON, the request
/// complete (`apex` and `alpha_td` given) and valid by every rule of readJumpRequest and
/// evaluate (so evaluate will not throw); `req` then holds what readJumpRequest would have
/// read. False on anything unusual or wrong: the caller then asks readJumpRequest, which names
/// the field and the rule. The scanner is left wherever it stopped. With a `memo`, a `slip`
/// equal to the memo's text is not read again, and a new one read and valid replaces it.
bool readPlainJumpRequest(PlainJsonScanner& in, JumpRequest& req, PlainSlipMemo* memo = nullptr);
/// Evaluates the request with the matching apex map.
dynamics::Jump evaluate(const JumpRequest& req);
/// The same with the request's SLIP already built (`p` must be SlipParams(req.slip)).
dynamics::Jump evaluate(const JumpRequest& req, const dynamics::SlipParams& p);

Json toJson(const dynamics::ApexState& a);
Json toJson(const dynamics::SlipParams& p);
/// The contract's plan step object (plus `stance`: the closed-form coefficients).
Json stepToJson(const dynamics::Jump& j);
/// The same object streamed (the service's `jump` hot path, no DOM), left open so that the
/// caller can add members and must close it with w.endObject().
void writeStep(JsonWriter& w, const dynamics::Jump& j);

/// The result of a jump request (CLI `jump`, service `jump`): the step object with "status":
/// "ok" when feasible, {"status", "reason"} otherwise; both echo the `slip` used (every bound,
/// open ends null) and, when a bound is open, a "message" saying so (openBoundsNote).
Json jumpResultToJson(const dynamics::SlipParams& p, const dynamics::Jump& j);
/// The same, streamed into `w` as a closed object. `slip_text`, when given, is the `slip`
/// object already written as slipToJsonText(p.spec()) writes it.
void writeJumpResult(JsonWriter& w, const dynamics::SlipParams& p, const dynamics::Jump& j,
                     std::string_view slip_text = {});
/// The `slip` object of a jump result as text.
std::string slipToJsonText(const dynamics::SlipParams& p);

}  // namespace slipstep::io
