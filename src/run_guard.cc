// The commands' exit codes (commands.h runCommand): one place for the rule every command follows.
#include <spdlog/spdlog.h>

#include <stdexcept>

#include "commands.h"
#include "seaice/model/scene/scene.h"

namespace seaice::cli {

int runCommand(const std::string& name, const std::function<void()>& work) {
  try {
    work();
    return 0;
  } catch (const SceneError& e) {
    spdlog::error("scene refused: {}", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    spdlog::error("{}: {}", name, e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("{} failed: {}", name, e.what());
    return 1;
  }
}

}  // namespace seaice::cli
