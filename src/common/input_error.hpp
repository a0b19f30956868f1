#pragma once
// User-input errors (configs, records, sweep files). Every one names the file,
// the key path or line, the offending value and the rule it broke; the command
// line turns it into exit status 2 (see src/cli/main.cpp).
#include <stdexcept>
#include <string>

namespace pfw {

class InputError : public std::runtime_error {
public:
  // where: a key path ("walls[2].rpm") or a line ("line 17"); value: the
  // offending text as read (empty where there is none, e.g. a missing key).
  InputError(std::string file, std::string where, std::string value, std::string rule)
      : std::runtime_error(format(file, where, value, rule)),
        file_(std::move(file)), where_(std::move(where)),
        value_(std::move(value)), rule_(std::move(rule)) {}

  const std::string& file() const { return file_; }
  const std::string& where() const { return where_; }
  const std::string& value() const { return value_; }
  const std::string& rule() const { return rule_; }

private:
  static std::string format(const std::string& file, const std::string& where,
                            const std::string& value, const std::string& rule) {
    std::string m = file.empty() ? std::string("<input>") : file;
    if (!where.empty()) m += ": " + where;
    if (!value.empty()) m += ": value '" + value + "'";
    m += ": " + rule;
    return m;
  }
  std::string file_, where_, value_, rule_;
};

// Exit statuses of the pfwheel command.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   // internal error or a failed run
inline constexpr int kExitBadInput = 2;  // InputError: bad config, record or flag
inline constexpr int kExitInterrupted = 130;  // stopped by SIGINT/SIGTERM, output kept (128 + SIGINT)

}  // namespace pfw
