// libFuzzer target for the scene-file parser (seaice::parseScene, model/src/scene/scene.cc): TOML
// text plus `--set section.key=value` overrides. The input is split at the first NUL byte: before
// it the TOML text, after it newline-separated overrides. The parser's contract is to refuse bad
// input with seaice::SceneError naming the key; any std::exception with a message is tolerated
// (toml++ or the standard library may throw one), but a crash, a sanitizer report, a leak, a hang
// or an exception that is not a std::exception is a bug (it escapes to libFuzzer, which reports
// it).
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>
#include <string_view>
#include <vector>

#include "seaice/model/scene/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const std::size_t split = input.find('\0');
  const std::string text(input.substr(0, split));
  std::vector<std::string> overrides;
  if (split != std::string_view::npos) {
    std::string_view rest = input.substr(split + 1);
    while (!rest.empty() && overrides.size() < 16) {
      const std::size_t end = rest.find('\n');
      overrides.emplace_back(rest.substr(0, end));
      if (end == std::string_view::npos) break;
      rest.remove_prefix(end + 1);
    }
  }
  try {
    const seaice::Scene scene = seaice::parseScene(text, "fuzz.toml", overrides);
    (void)scene;
  } catch (const seaice::SceneError& e) {
    if (std::string_view(e.what()).empty()) __builtin_trap();  // an error must say what is wrong
  } catch (const std::exception& e) {
    if (std::string_view(e.what()).empty()) __builtin_trap();
  }
  return 0;
}
