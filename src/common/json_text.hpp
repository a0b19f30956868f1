#pragma once
// JSON as text for every output (summary.json, ensemble.json, --json): bytes
// that are not UTF-8 (a record's metadata, a config's file name) are written
// as U+FFFD instead of stopping the output with an exception.
#include <string>

#include <nlohmann/json.hpp>

namespace pfw {

inline std::string json_text(const nlohmann::json& j, int indent = 2) {
  return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace pfw
