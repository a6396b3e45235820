#pragma once
/// \file
/// MuJoCo itself: a compiled model and its data, built from MJCF text. The MuJoCo headers stay
/// in this module's sources and tests; users of the module see only these opaque handles.

#include <string>

struct mjModel_;
struct mjData_;

namespace slipstep::mujoco {

/// MuJoCo's version, as the library reports it ("2.2.2").
[[nodiscard]] std::string engineVersion();

/// A compiled MuJoCo model and one mjData. Built from MJCF text through MuJoCo's virtual file
/// system (no file is written). Throws std::runtime_error("mujoco: " + MuJoCo's message) when
/// MuJoCo refuses the document.
class Engine {
 public:
  explicit Engine(const std::string& mjcf);
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  [[nodiscard]] mjModel_* model() const { return m_; }
  [[nodiscard]] mjData_* data() const { return d_; }

 private:
  mjModel_* m_ = nullptr;
  mjData_* d_ = nullptr;
};

}  // namespace slipstep::mujoco
