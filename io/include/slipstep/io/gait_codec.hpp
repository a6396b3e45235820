#pragma once
/// \file
/// The stored Guo 4-link gaits, `slipstep.gaits/1` (data/gaits/README.md): reading and writing
/// execution::guo4::GaitLibrary, and which library `execute` (CLI and service) gives the executor.
///
/// Document: {"format": "slipstep.gaits/1", "notes": "...", "gaits": [{"key": KEY,
/// "flight": PHASE, "stance": PHASE}, ...]}, PHASE = {"nlopt_result": int, "evaluations": int,
/// "torques": [[...], ...]} (rows = intervals; flight: knee, hip; stance: ankle, knee, hip;
/// N m). KEY is execution::guo4::gaitKey's. An entry without flight and stance is a gait whose
/// boundary optimisation failed. The writer prints every torque with 17 significant digits
/// (a negative zero as -0.0), which reads back to the same double.

#include <memory>
#include <optional>
#include <string>

#include <slipstep/io/model_json.hpp>
#include <slipstep/execution/robots/guo4_gait_library.hpp>

#include <slipstep/io/json_codec.hpp>

namespace slipstep::io {

inline constexpr const char* kGaitLibraryFormat = "slipstep.gaits/1";

/// Reads a `slipstep.gaits/1` document strictly (unknown fields, a repeated key, torques that
/// are not finite numbers or rows of unequal or wrong length are common::FieldError with their
/// path).
execution::guo4::GaitLibrary gaitLibraryFromJson(const Json& j);

/// The document's text (ends with a newline), entries in key order.
std::string gaitLibraryToText(const execution::guo4::GaitLibrary& library);

/// Reads a library file. Errors are common::FieldError(`field`, "FILE: path: rule").
std::shared_ptr<const execution::guo4::GaitLibrary> loadGaitLibrary(const std::string& file, const std::string& field);

/// The library that goes with a model file by convention: `<model dir>/../gaits/<model file
/// stem>.gaits.json` (data/models/guo4.json -> data/gaits/guo4.gaits.json).
std::string conventionalGaitLibraryFile(const std::string& model_file);

/// Which library an execution uses: the conventional file of its model when it exists
/// (`automatic`), a given file, or none.
struct GaitLibraryChoice {
  enum class Mode { automatic, file, none };
  Mode mode = Mode::automatic;
  std::string file;  ///< Mode::file
};

/// The library for executing on \p robot (loaded from \p model_file): null for a model whose
/// executor optimises no gaits (all but the Guo 4-link; an explicit file is then refused) and
/// for Mode::none or an absent conventional file; else the file read (a given file that does
/// not exist, or any file that does not read, is a common::FieldError naming \p field).
std::shared_ptr<const execution::guo4::GaitLibrary> gaitLibraryFor(const multibody::Robot& robot,
                                                               const std::string& model_file,
                                                               const GaitLibraryChoice& choice,
                                                               const std::string& field);

}  // namespace slipstep::io
