#pragma once
// Loads a scene config (YAML, keys in docs/config_reference.md) into the plain
// structs of src/core/scene_config.hpp. Every user error is a pfw::InputError
// naming the file, the key path (or "line N" for YAML syntax), the value as
// written and the rule it broke; nothing is created on disk.
#include <filesystem>
#include <string>
#include <vector>

#include "core/scene_config.hpp"
#include "wheel/wheel_config.hpp"

namespace pfw::io {

// Reads `file` and applies each `--set key.path=value` override (e.g.
// "walls[0].motion.rpm=44", "gravity_mps2=[0,-1.62,0]") to the YAML tree
// before validation. source_file = file; source_text = the file's text, or,
// with overrides, the effective YAML followed by the original as comments.
SceneConfig load_scene_config(const std::filesystem::path& file,
                              const std::vector<std::string>& set_overrides = {});

// The same from text already in memory (a stored config_text, tests): `file`
// names it in messages and is where relative file paths resolve from.
SceneConfig load_scene_config_text(const std::string& text, const std::filesystem::path& file,
                                   const std::vector<std::string>& set_overrides = {});

// The rolling drop test's config (a document with a top-level `wheel_test`
// section; keys in docs/config_reference.md), with the same error rules.
bool is_wheel_test_config(const std::filesystem::path& file);
wheel::WheelRunConfig load_wheel_config(const std::filesystem::path& file,
                                        const std::vector<std::string>& set_overrides = {});
wheel::WheelRunConfig load_wheel_config_text(const std::string& text, const std::filesystem::path& file,
                                             const std::vector<std::string>& set_overrides = {});

// The key reference (Markdown tables) generated from the schema; the parts of
// docs/config_reference.md between their markers are these texts.
std::string config_reference_markdown();
std::string wheel_config_reference_markdown();

// Enum names as the config spells them.
const char* to_string(WallKind kind);
const char* to_string(FillKind kind);
const char* to_string(NormalDampingModel model);
const char* to_string(RollingModel model);
const char* to_string(wheel::CarcassModel model);
const char* to_string(wheel::LinkLaw law);
const char* to_string(wheel::CarcassSizing sizing);
const char* to_string(wheel::FillPlacement placement);
const char* to_string(wheel::TestMode mode);

}  // namespace pfw::io
