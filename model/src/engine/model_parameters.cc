// Model::setPhysicsParameters (model.h): estimable physics parameters changed between steps.
#include <string>

#include "seaice/model/engine/model.h"
#include "seaice/model/scene/estimable_parameters.h"

namespace seaice {

void Model::setPhysicsParameters(const SceneOverrides& values) {
  for (const auto& [key, value] : values) {
    estimableParameter(key);  // throws SceneError naming a key that is not estimable
    if (key.rfind("physics.", 0) != 0) {
      throw SceneError("scene key '" + key +
                       "' is no physics parameter: only physics.* keys change during a run");
    }
  }
  // Everything that can throw happens before the model changes: the new scene, then processes
  // built from it aside.
  Scene changed = withOverrides(scene_, values);
  std::swap(scene_, changed);
  try {
    buildProcesses();
  } catch (...) {
    std::swap(scene_, changed);
    buildProcesses();
    throw;
  }
}

}  // namespace seaice
