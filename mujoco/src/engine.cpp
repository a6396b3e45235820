#include <slipstep/mujoco/engine.hpp>

#include <mujoco/mujoco.h>

#include <cstring>
#include <memory>
#include <mutex>
#include <stdexcept>

namespace slipstep::mujoco {

std::string engineVersion() { return mj_versionString(); }

namespace {
// MuJoCo's default warning handler prints and appends to MUJOCO_LOG.TXT in the working
// directory. The plant reads the warnings MuJoCo counts in mjData (an unstable step is a fault
// of the run, with its time), so the text is not needed and no file is written.
void quietWarning(const char*) {}
}  // namespace

Engine::Engine(const std::string& mjcf) {
  static std::once_flag quiet;
  std::call_once(quiet, [] { mju_user_warning = quietWarning; });
  // The document as the one file of a virtual file system, so nothing touches the disk.
  static constexpr const char* kName = "slipstep.xml";
  const auto vfs = std::make_unique<mjVFS>();  // 2 MB of names: not on a worker's stack
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), kName, static_cast<int>(mjcf.size())) != 0)
    throw std::runtime_error("mujoco: cannot hold the MJCF in MuJoCo's virtual file system");
  const int slot = mj_findFileVFS(vfs.get(), kName);
  std::memcpy(vfs->filedata[slot], mjcf.data(), mjcf.size());
  char error[1000] = "";
  m_ = mj_loadXML(kName, vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (!m_) throw std::runtime_error(std::string("mujoco: ") + error);
  d_ = mj_makeData(m_);
  if (!d_) {
    mj_deleteModel(m_);
    throw std::runtime_error("mujoco: cannot allocate mjData");
  }
}

Engine::~Engine() {
  mj_deleteData(d_);
  mj_deleteModel(m_);
}

}  // namespace slipstep::mujoco
